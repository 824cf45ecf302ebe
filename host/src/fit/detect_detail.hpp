// strapcal host — the detector's internals shared by detect.cpp and detect_refine.cpp (not API).
#pragma once

#include <cstddef>
#include <vector>

#include "fit/detect.hpp"

namespace sc::fit::detect_detail {

// Quantile p of chi2(nu) / nu (Wilson-Hilferty; within ~1 % for nu >= 10).
double chi2_ratio_quantile(double p, double nu);

struct RefineSetup {
  std::size_t h = 0;        // half the detector window W
  std::size_t w = 0;        // W
  std::size_t min_len = 0;  // shortest rest kept, samples
  double rate_hz = 0;
  double nv[6] = {0, 0, 0, 0, 0, 0};  // per-sample noise variance, acc then gyro
  double gyr_rest[3] = {0, 0, 0};     // the session's gyro rest rate (Detection::gyr_rest_rate)
};

// Boundaries of the gate's raw runs (untrimmed, in order) drawn where the sensor has settled
// (docs/fit.md, "Boundaries"), and each rest's stationarity test; returns the rests that pass,
// in order and disjoint. *n_rejected (optional): runs refused by the stationarity test.
std::vector<Interval> refine_runs(const std::vector<Sample> &v, const std::vector<Interval> &raw,
                                  const RefineSetup &rs, std::size_t *n_rejected = nullptr);

}  // namespace sc::fit::detect_detail
