// strapcal host — the static detector fed sample by sample (the live view of `strapcal record
// --guide`).
//
// LiveDetector keeps the samples pushed so far and re-runs detect_static() (detect.hpp) on all of
// them when asked (update(), typically once per second of stream): the threshold the detector
// chooses depends on the whole session, so a causal shortcut would find other rests than the fit.
// After the last sample, finish() returns exactly detect_static() of the recorded session
// (tests/unit/test_guide.cpp checks the equality on recorded files). Cost: push O(1) amortised;
// update() one detect_static() (tens of ms per 100k samples), meant for a worker thread.
//
// StillnessGate is the causal indicator between two updates: the detector's statistics over the
// last window (its length, noise variances, gyro rest rate and both gates from the latest
// detection), evaluated on demand in O(window).
#pragma once

#include <cstddef>
#include <vector>

#include "fit/detect.hpp"
#include "io/session.hpp"

namespace sc::fit {

class LiveDetector {
 public:
  // proto: units and source of the stream (its samples are ignored).
  explicit LiveDetector(const Session &proto, double update_every_s = 1.0);
  void push(const Sample &x);
  // True when update_every_s of stream time passed since the last update (or none ran yet).
  bool due() const;
  // Runs the detector on everything pushed so far. False (and the previous detection kept) when
  // it cannot run yet: too few samples, or it refused the session.
  bool update();
  bool has_detection() const { return has_; }
  const Detection &detection() const { return det_; }
  const Session &session() const { return s_; }
  // update() on all samples; throws what detect_static throws.
  const Detection &finish();

 private:
  Session s_;
  Detection det_;
  bool has_ = false;
  double every_s_;
  double last_t_s_ = -1e300;
};

enum class Still { Unknown, Still, Moving, TooFast };

struct StillnessNow {
  Still state = Still::Unknown;
  double acc_stat = 0, gyr_stat = 0;  // the detector's statistics (multiples of the noise)
  double acc_gate = 0, gyr_gate = 0;
  double hold_s = 0;       // time still without a break (at evaluation times)
  bool saturated = false;  // a gyro axis at or over the full scale in the window
};

class StillnessGate {
 public:
  // gyr_full_scale: the gyro's range in input units, e.g. 32768 for 16-bit counts (|rate| >= 0.9
  // of it is "too fast"; within 1 of it, at the rail, "saturated").
  explicit StillnessGate(double gyr_full_scale) : fs_(gyr_full_scale) {}
  void set_detection(const Detection &d);
  void push(const Sample &x);
  // Evaluates the last window; call at each refresh (the hold time counts between calls).
  StillnessNow evaluate();

 private:
  double fs_;
  bool ready_ = false;
  std::size_t w_ = 0;
  double acc_var_[3] = {1, 1, 1}, gyr_var_[3] = {1, 1, 1}, rate_[3] = {0, 0, 0};
  double acc_gate_ = 0, gyr_gate_ = 0;
  std::vector<Sample> ring_;
  std::size_t head_ = 0, count_ = 0;
  bool sat_since_eval_ = false;
  bool was_still_ = false;
  double still_since_s_ = 0, last_t_s_ = 0;
};

}  // namespace sc::fit
