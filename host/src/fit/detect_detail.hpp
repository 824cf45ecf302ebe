// strapcal host — the detector's internals shared by detect.cpp and detect_refine.cpp (not API).
#pragma once

#include <cstddef>
#include <array>
#include <map>
#include <tuple>
#include <utility>
#include <vector>

#include "fit/detect.hpp"

namespace sc::fit::detect_detail {

// Channel ch of a sample: 0-2 the accelerometer, 3-5 the gyro.
inline double ch_of(const Sample &s, int ch) {
  const double *p = ch < 3 ? s.acc : s.gyr;
  return p[ch % 3];
}

// Quantile p of chi2(nu) / nu (Wilson-Hilferty; within ~1 % for nu >= 10).
double chi2_ratio_quantile(double p, double nu);

// The gate of every sample for any accelerometer factor k (detect_gate.cpp): key[i] is the
// accelerometer statistic where the gyro statistic passes its gate (+inf where it does not, or
// where the statistic is not a number), so that sample i passes at k exactly when key[i] <= k.
// Block minima and maxima let a candidate skip the blocks that pass or fail whole (issue 30: the
// 24 candidates scanned every sample of a 1 kHz hour each).
struct GateKeys {
  static constexpr std::size_t kBlock = 64;
  std::vector<float> key, lo, hi;
  void finish();  // lo and hi from key
};

// The key of a sample from its two statistics and the gyro gate kg.
float gate_key(double sa, double sg, double kg);

// The gate's raw runs at factor k (untrimmed; refine_runs draws their boundaries).
std::vector<Interval> raw_runs(const GateKeys &g, double k);

// Session-wide block sums of the six channels when every value is an integer (counts) and
// every partial sum stays below 2^53 in magnitude: such a sum is exact in any order, so the sum
// of a span taken from two prefixes is the double the span's own loop gives (issue 30: each
// threshold candidate moved the long rests' ends and summed their cores again).
struct ExactSums {
  static constexpr std::size_t kBlock = 64;
  bool ok = false;
  std::vector<std::array<double, 6>> cum;  // cum[b]: sums of [0, b * kBlock)
  explicit ExactSums(const std::vector<Sample> &v);
  // The six channels' sums over [0, i) and over [a, b) (ok only).
  std::array<double, 6> prefix(const std::vector<Sample> &v, std::size_t i) const;
  void sum(const std::vector<Sample> &v, std::size_t a, std::size_t b, double out[6]) const;
};

// The extremes of the six channels (acc then gyro), one pass (a pass over a 1 kHz hour streams
// 218 MB; issue 30).
void extremes(const std::vector<Sample> &v, double mn[6], double mx[6]);

// Samples where an axis of a triad sits at a rail (detect.hpp; detect_rails.cpp). rest_lo/hi:
// the extreme rest means of each axis, sig: its noise sigma, mn/mx: the triad's extremes.
std::vector<unsigned char> rails(const std::vector<Sample> &v, bool gyro, bool lsb,
                                 const double rest_lo[3], const double rest_hi[3],
                                 const double sig[3], const double mn[3], const double mx[3]);

struct RefineSetup {
  std::size_t h = 0;        // half the detector window W
  std::size_t w = 0;        // W
  std::size_t min_len = 0;  // shortest rest kept, samples
  double rate_hz = 0;
  double nv[6] = {0, 0, 0, 0, 0, 0};  // per-sample noise variance, acc then gyro
  double gyr_rest[3] = {0, 0, 0};     // the session's gyro rest rate (Detection::gyr_rest_rate)
  const ExactSums *exact = nullptr;   // optional: the cores' means from its prefixes
};

// What refine_runs found for one raw run and for one rest's stationarity test, kept across the
// threshold candidates of one detection: a run's edges depend only on the run and its
// neighbours' ends, and consecutive candidates share most runs (issue 30).
struct RefineCache {
  struct RunKey {
    std::size_t first, last, prev, next;
    bool operator<(const RunKey &o) const {
      return std::tie(first, last, prev, next) < std::tie(o.first, o.last, o.prev, o.next);
    }
  };
  struct RunEdges {
    int state = 0;  // 0: core too short, 1: turning at a rate other than the rest's, 2: edges
    std::size_t start = 0, end = 0;
  };
  std::map<RunKey, RunEdges> edges;
  std::map<std::pair<std::size_t, std::size_t>, bool> halves;  // [a, b) -> halves_agree
  // Per (start a, block length B): the block means of the six channels from a on, as far as a
  // test of one refine_runs call has needed them. A rest that grows by merging keeps its start,
  // so each merge computes only its new blocks (a 1400 s rest at 1 kHz was summed again for
  // every merge); refine_runs clears them at its start (one vector per distinct start over 24
  // candidates held ~40 MB at 1 kHz; the exact sums make a block cheap to sum again).
  std::map<std::pair<std::size_t, std::size_t>, std::array<std::vector<double>, 6>> blocks;
};

// Boundaries of the gate's raw runs (untrimmed, in order) drawn where the sensor has settled
// (docs/fit.md, "Boundaries"), and each rest's stationarity test; returns the rests that pass,
// in order and disjoint. *n_rejected (optional): runs refused by the stationarity test.
// cache (optional): shared by the calls of one detection (same samples, same RefineSetup).
std::vector<Interval> refine_runs(const std::vector<Sample> &v, const std::vector<Interval> &raw,
                                  const RefineSetup &rs, std::size_t *n_rejected = nullptr,
                                  RefineCache *cache = nullptr);

}  // namespace sc::fit::detect_detail
