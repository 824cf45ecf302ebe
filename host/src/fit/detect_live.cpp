// strapcal host — the static detector fed sample by sample (detect_live.hpp).
#include "fit/detect_live.hpp"

#include <algorithm>
#include <cmath>

#include "io/error.hpp"

namespace sc::fit {

LiveDetector::LiveDetector(const Session &proto, double update_every_s) : every_s_(update_every_s) {
  s_.acc_unit = proto.acc_unit;
  s_.gyr_unit = proto.gyr_unit;
  s_.has_temp = proto.has_temp;
  s_.source = proto.source;
  s_.acc_bits = proto.acc_bits;
  s_.gyr_bits = proto.gyr_bits;
}

void LiveDetector::push(const Sample &x) { s_.samples.push_back(x); }

bool LiveDetector::due() const {
  return !s_.samples.empty() && s_.samples.back().t_s - last_t_s_ >= every_s_;
}

bool LiveDetector::update() {
  if (s_.samples.empty()) return false;
  last_t_s_ = s_.samples.back().t_s;
  DetectOptions o;
  o.require_initial_rest = false;
  try {
    det_ = detect_static(s_, o);
    has_ = true;
    return true;
  } catch (const Error &) {
    return false;  // too few samples yet; the next update tries again
  }
}

const Detection &LiveDetector::finish() {
  DetectOptions o;
  o.require_initial_rest = false;
  det_ = detect_static(s_, o);
  has_ = true;
  return det_;
}

void StillnessGate::set_detection(const Detection &d) {
  if (d.window < 3) return;
  if (d.window != w_) {
    w_ = d.window;
    std::vector<Sample> keep;
    for (std::size_t k = 0; k < count_; ++k)
      keep.push_back(ring_[(head_ + ring_.size() - count_ + k) % ring_.size()]);
    ring_.assign(w_, Sample{});
    head_ = count_ = 0;
    for (std::size_t k = keep.size() > w_ ? keep.size() - w_ : 0; k < keep.size(); ++k)
      push(keep[k]);
  }
  for (int i = 0; i < 3; ++i) {
    acc_var_[i] = std::max(d.acc_var[i], 1e-30);
    gyr_var_[i] = std::max(d.gyr_var[i], 1e-30);
    rate_[i] = d.gyr_rest_rate[i];
  }
  acc_gate_ = d.threshold_factor;
  gyr_gate_ = d.gyr_threshold_factor;
  ready_ = true;
}

void StillnessGate::push(const Sample &x) {
  last_t_s_ = x.t_s;
  for (int i = 0; i < 3; ++i)
    if (fs_ > 0 && std::fabs(x.gyr[i]) >= fs_ - 1) sat_since_eval_ = true;  // the rail
  if (ring_.empty()) ring_.assign(64, Sample{});  // before the first detection: a short window
  ring_[head_] = x;
  head_ = (head_ + 1) % ring_.size();
  count_ = std::min(count_ + 1, ring_.size());
}

StillnessNow StillnessGate::evaluate() {
  StillnessNow o;
  o.acc_gate = acc_gate_;
  o.gyr_gate = gyr_gate_;
  o.saturated = sat_since_eval_;
  sat_since_eval_ = false;
  if (!ready_ || count_ < ring_.size()) {
    was_still_ = false;
    return o;
  }
  // The detector's statistics (detect.hpp): accelerometer, mean over the axes of the window
  // variance / noise variance; gyro, mean over the axes of the mean square about the rest rate /
  // noise variance.
  const double n = static_cast<double>(count_);
  double sa[3] = {0, 0, 0}, sa2[3] = {0, 0, 0}, sg2[3] = {0, 0, 0}, gmax = 0;
  const Sample &ref = ring_[head_ % ring_.size()];
  for (const Sample &x : ring_)
    for (int i = 0; i < 3; ++i) {
      const double a = x.acc[i] - ref.acc[i];  // about the oldest sample: no cancellation
      sa[i] += a;
      sa2[i] += a * a;
      const double g = x.gyr[i] - rate_[i];
      sg2[i] += g * g;
      gmax = std::max(gmax, std::fabs(x.gyr[i]));
    }
  for (int i = 0; i < 3; ++i) {
    const double var = (sa2[i] - sa[i] * sa[i] / n) / (n - 1);
    o.acc_stat += var / acc_var_[i] / 3.0;
    o.gyr_stat += sg2[i] / n / gyr_var_[i] / 3.0;
  }
  const bool still = o.acc_stat <= acc_gate_ && o.gyr_stat <= gyr_gate_;
  if (still && !was_still_) still_since_s_ = last_t_s_;
  was_still_ = still;
  o.hold_s = still ? last_t_s_ - still_since_s_ : 0;
  o.state = still                                             ? Still::Still
            : (fs_ > 0 && (gmax >= 0.9 * fs_ || o.saturated)) ? Still::TooFast
                                                              : Still::Moving;
  return o;
}

}  // namespace sc::fit
