// strapcal host — static-interval detection and per-interval sufficient statistics.
//
// Detector (docs/fit.md, "Static detection"): for every sample the variance of each of the six
// channels over a centred window of W = max(11, 0.2 s * rate) samples (odd) is divided by that
// channel's noise variance at the initial rest; the accelerometer statistic is the mean of its
// three ratios, the gyro statistic likewise. A sample is static when both statistics are below
// the threshold factor
//     k = max(2, 1 + 8 * sqrt(2 / (3 (W - 1))))
// i.e. 8 standard deviations of the mean of three chi-square(W-1)/(W-1) variables above their
// mean 1 for white noise, and never below twice the rest variance (room for a hand's tremor).
// The rest noise is the median of the window variances centred in the first 5 s (robust to a
// twitch there), floored at the quantisation variance 1/12 count^2. Runs of static samples of
// at least kMinPoseS form the poses; the first must start within 0.5 s (+ W/2) of the first
// sample and last >= kMinInitialRestS ("initial rest").
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "io/session.hpp"

namespace sc::fit {

constexpr double kMinPoseS = 1.0;
constexpr double kMinInitialRestS = 5.0;
constexpr double kNoiseWindowS = 5.0;
constexpr double kChunkS = 5.0;  // static intervals are cut into chunks of at most this length

struct Interval {
  std::size_t first = 0, last = 0;  // [first, last)
};

struct Detection {
  std::vector<Interval> statics;
  double threshold_factor = 0;
  double window_s = 0;
  std::size_t window = 0;
  double rate_hz = 0;
  double dt_s = 0;                // median time step
  double acc_var[3] = {0, 0, 0};  // per-sample noise variance at rest, in input units^2
  double gyr_var[3] = {0, 0, 0};
  std::vector<unsigned char> gyr_saturated;  // per sample: 1 if a gyro axis sits at a rail
  std::size_t n_saturated = 0;
};

// Detects the static intervals (lsb_*: the triad is in counts, which sets the quantisation
// floor of the noise). Throws sc::Error naming the problem (too few samples, no initial rest).
Detection detect_static(const Session &s);

}  // namespace sc::fit
