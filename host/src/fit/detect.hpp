// strapcal host — static-interval detection that learns its noise and threshold from the
// session, and the coarse ellipsoid fit that the detector and the pose checks share.
//
// Detector (docs/fit.md, "Static detection"):
//   window      W = max(11, 0.2 s * rate) samples (odd), centred on every sample.
//   noise       per channel, a low quantile (10 %) of the window variances of the whole session
//               (windows every W/2 samples), divided by the same quantile of the white-noise law
//               chi2(W-1)/(W-1) taken at 10 % / (fraction of windows at rest), so no long initial
//               rest is needed; floored at the quantisation variance (1/12 count^2 for counts,
//               step^2/12 with the step measured from the data for physical columns). With an
//               initial rest of >= kNoiseRestS the per-sample noise reported is that rest's
//               (median window variance, corrected for the median's bias) -- `noise_from`.
//   statistics  accelerometer: mean over the axes of window variance / noise variance.
//               gyro: mean over the axes of the window's mean square about the gyro bias (a
//               10 s track of the median rate of the quiet windows) / noise variance: a
//               zero-mean tremor raises it only by its own power, a turn at a steady rate by
//               its rate squared (the variance alone would miss the middle of a steady turn).
//   gate        static where acc <= k and gyro <= kGyroGate (fixed): the gyro gate tolerates a
//               hand's tremor (up to ~30 noise sd) and refuses turns faster than ~30 noise sd.
//   threshold   k is chosen from geometric candidates kCandidates between 1 + 4 sd of the white
//               statistic and kMaxFactor: for each, runs of static samples trimmed by W/2 and
//               lasting >= kMinPoseS give intervals whose mean accelerometer vectors go through
//               coarse_ellipsoid(); a candidate is eligible with >= 9 distinct orientations
//               (bias-removed directions more than 10 deg apart) and >= 10 intervals; its score
//               is the reduced chi of the residuals |M (x - b)| - 1 against the white-noise
//               sigma of each interval's mean (about 1 for consistent poses). The chosen k is
//               the LARGEST eligible k whose score is <= kScoreSlack * the best eligible score:
//               as consistent as the best within a margin, with as many and as long poses as
//               possible (the minimum alone favours the strictest k, which drops tremor poses
//               and, with only 9-10 intervals, fits the noise).
//   initial rest  statics[0] when it starts within 0.5 s + W of the first sample, lasts >=
//               kMinInitialRestS and is still (median gyro window variance / noise within the
//               white-noise threshold: a sensor in the hand is a pose, not a rest); without one the
//               session is still accepted (has_initial_rest false) unless
//               DetectOptions::require_initial_rest.
//   saturation  per triad, an axis whose extreme value lies more than 100 noise sigmas beyond
//               every rest mean and is a rail -- for counts an end of a two's-complement range
//               (2^k - 1 or -2^k, k >= 7) or of an offset-binary range (0 or 2^k - 1) held for
//               >= 2 samples, for physical columns one value held for >= 5 samples.
#pragma once

#include <Eigen/Dense>
#include <cstddef>
#include <string>
#include <vector>

#include "io/session.hpp"

namespace sc::fit {

constexpr double kMinPoseS = 1.0;
constexpr double kMinInitialRestS = 2.0;
constexpr double kNoiseRestS = 5.0;  // an initial rest this long gives the reported noise
constexpr double kChunkS = 5.0;      // static intervals are cut into chunks of at most this length
constexpr double kNoiseQuantile = 0.10;
constexpr double kGyroGate = 1000.0;
constexpr double kMaxFactor = 300.0;
constexpr int kCandidates = 24;
constexpr double kScoreSlack = 1.5;
constexpr double kScoreOk = 2.0;  // a candidate's score this low is consistent (white noise: 1)
constexpr double kMinDirectionSepDeg = 10.0;
constexpr std::size_t kMinOrientations = 9;

struct Interval {
  std::size_t first = 0, last = 0;  // [first, last)
};

// |m (x - bias)| = 1 for the mean vectors x of the static intervals (input units; m in 1/input
// unit, symmetric positive definite). ok = false when the means do not determine an ellipsoid
// (fewer than 9, or not spread in 3-D).
struct CoarseEllipsoid {
  bool ok = false;
  Eigen::Vector3d bias = Eigen::Vector3d::Zero();
  Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
  double rms_rel = 0;  // weighted rms of r = |m (x - b)| - 1, times sqrt(n / (n - 9)); 0 if n == 9
  std::size_t n = 0;
  // Unit gravity direction of a mean vector (m (x - b) normalised).
  Eigen::Vector3d direction(const Eigen::Vector3d &x) const {
    return (m * (x - bias)).normalized();
  }
};

// Algebraic ellipsoid fit (9 linear terms on centred, scaled points) refined by Gauss-Newton on
// the residuals |m (x - b)| - 1. weights: relative weights of the means (e.g. their sample
// counts); empty = equal.
CoarseEllipsoid coarse_ellipsoid(const std::vector<Eigen::Vector3d> &means,
                                 const std::vector<double> &weights = {});

// Number of directions more than min_sep_deg apart (greedy, in order: a direction counts when
// it is that far from every direction counted before).
std::size_t count_distinct_directions(const std::vector<Eigen::Vector3d> &unit_dirs,
                                      double min_sep_deg = kMinDirectionSepDeg);

struct ThresholdCandidate {
  double factor = 0;  // accelerometer threshold k (the gyro gate is the same for all)
  std::size_t n_intervals = 0;
  std::size_t n_orientations = 0;
  double static_s = 0;  // total length of the intervals
  double score = 0;     // reduced chi of the ellipsoid residuals (white noise: 1); inf: not fitted
  bool eligible = false;
  std::size_t n_rejected = 0;  // runs refused by the stationarity test
};

struct IntervalNoise {
  double acc_var[3] = {0, 0, 0};  // sample variance about the interval's mean, input units^2
  double gyr_var[3] = {0, 0, 0};
};

struct Detection {
  std::vector<Interval> statics;
  double threshold_factor = 0;      // accelerometer gate k (multiple of the noise variance)
  double gyr_threshold_factor = 0;  // gyro gate, same units
  double window_s = 0;
  std::size_t window = 0;
  double rate_hz = 0;
  double dt_s = 0;                // median time step
  double acc_var[3] = {0, 0, 0};  // per-sample noise variance at rest, in input units^2
  double gyr_var[3] = {0, 0, 0};
  std::string noise_from;               // "initial rest" or "quietest windows"
  double gyr_rest_rate[3] = {0, 0, 0};  // median gyro output of the quiet windows (input units)
  bool has_initial_rest = false;
  double initial_rest_s = 0;    // length of statics[0] when it is the initial rest, else 0
  double initial_gyr_stat = 0;  // median gyro window variance / noise over statics[0]
  std::vector<ThresholdCandidate> candidates;
  std::size_t chosen = 0;      // index into candidates
  std::size_t n_rejected = 0;  // the chosen candidate's runs refused by the stationarity test
  std::size_t n_orientations = 0;
  CoarseEllipsoid ellipsoid;                  // of the chosen intervals' accelerometer means
  std::vector<IntervalNoise> interval_noise;  // one per statics entry
  std::vector<unsigned char> gyr_saturated;   // per sample: 1 if a gyro axis sits at a rail
  std::size_t n_saturated = 0;                // gyro
  std::vector<unsigned char> acc_saturated;   // per sample: 1 if an accelerometer axis does
  std::size_t n_acc_saturated = 0;
};

struct DetectOptions {
  // true: throw sc::Error("no initial rest ...") when the session does not start with a rest
  // of >= kMinInitialRestS (the fit's earlier contract; the fit sets it false once it takes
  // the gyro bias from the poses).
  bool require_initial_rest = true;
  double min_pose_s = kMinPoseS;
};

// Detects the static intervals (lsb units: the triad is in counts, which sets the quantisation
// floor of the noise). Throws sc::Error naming the problem (too few samples, time not
// increasing, and with require_initial_rest no initial rest).
Detection detect_static(const Session &s, const DetectOptions &opt = DetectOptions{});

}  // namespace sc::fit
