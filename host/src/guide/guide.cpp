// strapcal host — the guided capture (guide.hpp).
#include "guide/guide.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <utility>

namespace sc::guide {

Guide::Guide(const Session &proto, const GuideOptions &o)
    : opt_(o), proto_(proto), gate_(o.gyr_full_scale) {
  proto_.samples.clear();
  if (opt_.threaded) {
    worker_det_ = std::make_unique<fit::LiveDetector>(proto_, opt_.update_every_s);
    worker_ = std::thread([this] { worker_loop(); });
  } else {
    inline_det_ = std::make_unique<fit::LiveDetector>(proto_, opt_.update_every_s);
  }
}

Guide::~Guide() {
  {
    std::lock_guard<std::mutex> lk(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  if (worker_.joinable()) worker_.join();
}

void Guide::update_once(fit::LiveDetector &ld) {
  if (!ld.update()) return;
  auto v = std::make_shared<const fit::Verdict>(
      fit::session_verdict(ld.session(), ld.detection(), opt_.verdict));
  auto d = std::make_shared<const fit::Detection>(ld.detection());
  std::lock_guard<std::mutex> lk(mu_);
  pub_.det = std::move(d);
  pub_.verdict = std::move(v);
  ++pub_.seq;
}

void Guide::worker_loop() {
  for (;;) {
    std::vector<Sample> batch;
    {
      std::unique_lock<std::mutex> lk(mu_);
      cv_.wait_for(lk, std::chrono::milliseconds(100),
                   [this] { return stop_ || !pending_.empty(); });
      if (stop_) return;
      batch.swap(pending_);
    }
    for (const Sample &x : batch) worker_det_->push(x);
    if (worker_det_->due()) update_once(*worker_det_);
  }
}

void Guide::check_jump(double t_s) {
  const double dt = t_s - prev_t_s_;
  if (step_s_ == 0) {
    if (dt > 0) first_steps_.push_back(dt);
    if (first_steps_.size() == 64) {
      std::nth_element(first_steps_.begin(), first_steps_.begin() + 32, first_steps_.end());
      step_s_ = first_steps_[32];
    }
  }
  if (dt <= 0 || (step_s_ > 0 && dt > kJumpSteps * step_s_)) {
    ++cur_.n_jumps;
    cur_.last_jump_t_s = t_s;
    cur_.largest_jump_s = std::max(cur_.largest_jump_s, std::fabs(dt));
  }
}

void Guide::push(const Sample &x) {
  if (!any_sample_) {
    any_sample_ = true;
    t0_s_ = x.t_s;
    cur_.temp_min_degc = cur_.temp_max_degc = x.temp_degc;
  } else {
    check_jump(x.t_s);
  }
  prev_t_s_ = x.t_s;
  cur_.t_s = x.t_s;
  ++cur_.n_samples;
  if (proto_.has_temp) {
    cur_.temp_min_degc = std::min(cur_.temp_min_degc, x.temp_degc);
    cur_.temp_max_degc = std::max(cur_.temp_max_degc, x.temp_degc);
    cur_.temp_warning = cur_.temp_max_degc - cur_.temp_min_degc > opt_.max_temp_span_degc;
  }
  gate_.push(x);
  if (opt_.threaded) {
    {
      std::lock_guard<std::mutex> lk(mu_);
      pending_.push_back(x);
    }
    cv_.notify_one();
  } else {
    inline_det_->push(x);
    if (inline_det_->due()) update_once(*inline_det_);
  }
}

Snapshot Guide::snapshot() {
  std::shared_ptr<const fit::Detection> det;
  {
    std::lock_guard<std::mutex> lk(mu_);
    if (pub_.seq != seen_seq_) {
      seen_seq_ = pub_.seq;
      det = pub_.det;
      cur_.verdict = pub_.verdict;
      cur_.have_verdict = true;
    }
  }
  if (det) gate_.set_detection(*det);
  cur_.still = gate_.evaluate();
  if (cur_.still.saturated) {
    ++cur_.n_saturation_events;
    cur_.last_saturation_t_s = cur_.t_s;
  }
  const double need = opt_.verdict.target.initial_rest_s;
  if (cur_.step == Step::InitialRest) {
    const fit::Still st = cur_.still.state;
    if (st == fit::Still::Still || st == fit::Still::Unknown)
      cur_.initial_hold_s = cur_.t_s - t0_s_;
    if (st == fit::Still::Still && cur_.initial_hold_s >= need) {
      cur_.step = Step::Poses;
    } else if (st == fit::Still::Moving || st == fit::Still::TooFast) {
      cur_.step = Step::Poses;
      cur_.initial_cut_short = cur_.initial_hold_s < need;
    }
  }
  if (cur_.step == Step::Poses && cur_.have_verdict && cur_.verdict->target_met)
    cur_.step = Step::Done;
  return cur_;
}

fit::Verdict Guide::finish() {
  {
    std::lock_guard<std::mutex> lk(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  if (worker_.joinable()) worker_.join();
  fit::LiveDetector &ld = opt_.threaded ? *worker_det_ : *inline_det_;
  for (const Sample &x : pending_) ld.push(x);
  pending_.clear();
  const fit::Detection &d = ld.finish();
  return fit::session_verdict(ld.session(), d, opt_.verdict);
}

}  // namespace sc::guide
