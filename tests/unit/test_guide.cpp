// The guided capture's logic: the detector fed sample by sample gives the rests of the batch
// detector on recorded files (real and simulated); the verdict's predicted sigmas against the
// fit's on a simulated handheld session; the gyro count weight estimated from the turns; a
// session that never meets the target says what is missing; the guide's steps come in order and
// the view fits the terminal.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "fit/detect_live.hpp"
#include "fit/fit.hpp"
#include "fit/inspect.hpp"
#include "fit/verdict.hpp"
#include "guide/guide.hpp"
#include "guide/view.hpp"
#include "real_sessions.hpp"
#include "sim/sim.hpp"

namespace {

sc::sim::SimResult handheld(std::uint64_t seed) {
  sc::sim::Config cfg;
  cfg.rate_hz = 100;
  cfg.seed = seed;
  cfg.lat_deg = 45;
  sc::sim::HandheldOptions h;
  h.seed = seed;
  return sc::sim::simulate(sc::sim::random_unit(seed, cfg.sensor), sc::sim::handheld_plan(h), cfg);
}

sc::sim::SimResult faces(std::uint64_t seed) {
  sc::sim::Config cfg;
  cfg.rate_hz = 100;
  cfg.seed = seed;
  cfg.lat_deg = 45;
  sc::sim::FacesOptions f;
  f.seed = seed;
  return sc::sim::simulate(sc::sim::random_unit(seed, cfg.sensor), sc::sim::faces_plan(f), cfg);
}

// Feeds s sample by sample, updating every second as the live view does, and checks that the
// final rests are the batch detector's, interval for interval.
void expect_live_equals_batch(const sc::Session &s) {
  sc::fit::LiveDetector ld(s, 1.0);
  std::size_t updates = 0;
  for (const auto &x : s.samples) {
    ld.push(x);
    if (ld.due() && ld.update()) ++updates;
  }
  EXPECT_GT(updates, 3u) << s.source;
  const sc::fit::Detection &live = ld.finish();
  sc::fit::DetectOptions o;
  o.require_initial_rest = false;
  const sc::fit::Detection batch = sc::fit::detect_static(s, o);
  ASSERT_EQ(live.statics.size(), batch.statics.size()) << s.source;
  for (std::size_t k = 0; k < batch.statics.size(); ++k) {
    EXPECT_EQ(live.statics[k].first, batch.statics[k].first) << s.source << " rest " << k;
    EXPECT_EQ(live.statics[k].last, batch.statics[k].last) << s.source << " rest " << k;
  }
  EXPECT_EQ(live.threshold_factor, batch.threshold_factor);
  EXPECT_GT(batch.statics.size(), 5u) << s.source;  // a session with rests, not a trivial case
}

TEST(GuideLiveDetector, SameRestsAsBatchOnRealRecordings) {
  for (const auto &r : sc::test::real_multiposition_sessions())
    expect_live_equals_batch(sc::test::load_real(r));
}

TEST(GuideLiveDetector, SameRestsAsBatchOnSimulatedHandheld) {
  expect_live_equals_batch(handheld(3).session);
}

// The verdict on a full handheld session: every term determined, the target met, the predicted
// accelerometer sigmas a lower bound of the fit's (white noise only; the fit adds the pose floor
// and its chi2 factor) but of the same order, and the gyro weight estimated from the turns
// within 2 % of the truth.
TEST(GuideVerdict, HandheldSessionMeetsTargetAndPredictsTheFitSigmas) {
  const auto sim = handheld(5);
  sc::fit::DetectOptions dopt;
  dopt.require_initial_rest = false;
  const auto det = sc::fit::detect_static(sim.session, dopt);
  sc::fit::VerdictOptions vo;
  vo.g_mps2 = sim.g_mps2;
  const sc::fit::Verdict v = sc::fit::session_verdict(sim.session, det, vo);
  std::printf("%s", sc::fit::verdict_text(v).c_str());
  EXPECT_TRUE(v.acc_determined);
  EXPECT_TRUE(v.gsens_determined);
  EXPECT_TRUE(v.gyr_determined);
  EXPECT_TRUE(v.target_met) << v.summary;
  EXPECT_GE(v.n_poses, 12u);
  EXPECT_GE(v.n_captured, 18u);  // 20 poses: 6 faces, 8 corners, 6 edges (tilted <= 6 deg)
  ASSERT_TRUE(v.gyr_weight_estimated);
  EXPECT_NEAR(v.gyr_lsb_rad_s / sim.truth.gyr.lsb_weight, 1.0, 0.02);

  sc::fit::FitOptions fo;
  fo.g_mps2 = sim.g_mps2;
  fo.has_lat = true;
  fo.lat_deg = sim.lat_deg;
  fo.acc_lsb_mps2 = sim.truth.acc.lsb_weight;
  fo.gyr_lsb_rad_s = sim.truth.gyr.lsb_weight;
  const sc::fit::FitResult fr = sc::fit::fit_session(sim.session, fo);
  double fit_scale_ppm = 0;
  for (const auto &e : fr.entries)
    if (e.id.triad == sc::fit::ParamId::Triad::Acc && e.id.kind == sc::fit::ParamId::Kind::Matrix &&
        e.id.i == e.id.j && e.fitted)
      fit_scale_ppm = std::max(fit_scale_ppm, 1e6 * e.sigma / std::fabs(e.value));
  const double predicted = v.terms[1].sigma;
  std::printf("acc scale 1-sigma: predicted %.3g ppm, fit %.3g ppm\n", predicted, fit_scale_ppm);
  ASSERT_GT(fit_scale_ppm, 0);
  EXPECT_LE(predicted, 1.5 * fit_scale_ppm);
  EXPECT_GE(predicted, fit_scale_ppm / 10);
}

// The six-face protocol holds six poses: the verdict names what is missing, and no gyro weight
// is made up.
TEST(GuideVerdict, FacesSessionIsNotEnoughAndSaysWhy) {
  const auto sim = faces(2);
  sc::fit::DetectOptions dopt;
  dopt.require_initial_rest = false;
  const auto det = sc::fit::detect_static(sim.session, dopt);
  const sc::fit::Verdict v = sc::fit::session_verdict(sim.session, det, {});
  std::printf("%s", sc::fit::verdict_text(v).c_str());
  EXPECT_FALSE(v.target_met);
  EXPECT_LT(v.n_poses, 12u);
  ASSERT_FALSE(v.missing.empty());
  EXPECT_NE(v.missing.front().find("poses: "), std::string::npos) << v.missing.front();
  EXPECT_LE(v.n_captured, 6u);
  EXPECT_GE(v.next, 0);
  EXPECT_FALSE(v.cube[static_cast<std::size_t>(v.next)].captured);
}

// The guide fed a handheld session (as the device would stream it): the initial rest first, then
// the poses, then done before the session ends; coverage never shrinks and the suggested
// direction changes as poses come.
TEST(Guide, StepsInOrderCoverageGrowsAndStopsByItself) {
  const auto sim = handheld(7);
  sc::guide::GuideOptions go;
  go.threaded = false;
  go.verdict.target.initial_rest_s = 1.5;  // the handheld plan rests 2-4 s at the start
  sc::Session proto = sim.session;
  sc::guide::Guide g(proto, go);
  std::vector<sc::guide::Step> steps;
  std::size_t last_cov = 0, changes = 0;
  std::string last_next;
  double done_t = -1;
  for (std::size_t i = 0; i < sim.session.samples.size(); ++i) {
    g.push(sim.session.samples[i]);
    if (i % 20 != 19) continue;  // a refresh every 0.2 s of stream
    const auto s = g.snapshot();
    if (steps.empty() || steps.back() != s.step) steps.push_back(s.step);
    if (s.have_verdict) {
      // A new detector threshold (chosen on the longer session) may shorten a rest below the
      // hold time or move a direction: two cells at most may drop out at one update.
      EXPECT_GE(s.verdict->n_captured + 2, last_cov);
      last_cov = std::max(last_cov, s.verdict->n_captured);
      if (s.verdict->next_text != last_next) ++changes, last_next = s.verdict->next_text;
    }
    const auto lines = sc::guide::render_lines(s, go, {"sim:x", "s.csv", 600}, 60, 20);
    EXPECT_LE(lines.size(), 20u);
    for (const auto &l : lines) EXPECT_LE(l.size(), 60u);
    if (s.step == sc::guide::Step::Done) {
      done_t = s.t_s;
      break;
    }
  }
  ASSERT_EQ(steps.size(), 3u);
  EXPECT_EQ(steps[0], sc::guide::Step::InitialRest);
  EXPECT_EQ(steps[1], sc::guide::Step::Poses);
  EXPECT_EQ(steps[2], sc::guide::Step::Done);
  EXPECT_GT(done_t, 0);
  EXPECT_LT(done_t, sim.session.samples.back().t_s);
  EXPECT_GE(last_cov, 10u);
  EXPECT_GE(changes, 5u);
  const sc::fit::Verdict fin = g.finish();
  EXPECT_TRUE(fin.target_met) << fin.summary;
}

// The stillness gate says still in the middle of each simulated rest and not still in the
// middle of each turn.
TEST(Guide, StillnessGateFollowsThePlan) {
  const auto sim = handheld(11);
  sc::fit::DetectOptions dopt;
  dopt.require_initial_rest = false;
  const auto det = sc::fit::detect_static(sim.session, dopt);
  sc::fit::StillnessGate gate(32768);
  gate.set_detection(det);
  std::size_t checked_still = 0, checked_moving = 0, wrong = 0;
  const auto &v = sim.session.samples;
  for (std::size_t k = 0; k < sim.intervals.size(); ++k) {
    const auto &iv = sim.intervals[k];
    const bool rest = std::find(sim.rest_intervals.begin(), sim.rest_intervals.end(), k) !=
                      sim.rest_intervals.end();
    const double mid = 0.5 * (iv.t_begin_s + iv.t_end_s);
    if (iv.t_end_s - iv.t_begin_s < 1.0) continue;
    sc::fit::StillnessGate g2 = gate;
    for (const auto &x : v) {
      if (x.t_s < mid - 0.5) continue;
      g2.push(x);
      if (x.t_s >= mid) break;
    }
    const auto st = g2.evaluate();
    if (rest) {
      ++checked_still;
      wrong += st.state != sc::fit::Still::Still;
    } else {
      ++checked_moving;
      wrong += st.state == sc::fit::Still::Still;
    }
  }
  EXPECT_GT(checked_still, 15u);
  EXPECT_GT(checked_moving, 15u);
  EXPECT_EQ(wrong, 0u);
}

// A gyro whose range is smaller than the hand's turns: the guide says "too fast" and counts the
// saturation events.
TEST(Guide, TooFastAndSaturationWarnings) {
  sc::sim::Config cfg;
  cfg.rate_hz = 100;
  cfg.seed = 21;
  cfg.sensor.gyr_range_dps = 40;  // the handheld plan turns up to ~90 deg in 1 s
  sc::sim::HandheldOptions h;
  h.seed = 21;
  const auto sim =
      sc::sim::simulate(sc::sim::random_unit(21, cfg.sensor), sc::sim::handheld_plan(h), cfg);
  ASSERT_GT(sim.saturated_samples, 0u);
  sc::guide::GuideOptions go;
  go.threaded = false;
  sc::guide::Guide g(sim.session, go);
  std::size_t too_fast = 0, events = 0;
  for (std::size_t i = 0; i < sim.session.samples.size(); ++i) {
    g.push(sim.session.samples[i]);
    if (i % 20 != 19) continue;
    const auto s = g.snapshot();
    too_fast += s.still.state == sc::fit::Still::TooFast;
    events = s.n_saturation_events;
  }
  EXPECT_GT(too_fast, 0u);
  EXPECT_GT(events, 0u);
}

// The temperature warning: the handheld session holds 25 degC with the sensor's temperature
// noise, so a span limit below that noise warns and the default 2 degC does not.
TEST(Guide, TemperatureSpanWarning) {
  const auto sim = handheld(7);
  for (const double limit : {1e-6, 2.0}) {
    sc::guide::GuideOptions go;
    go.threaded = false;
    go.max_temp_span_degc = limit;
    sc::guide::Guide g(sim.session, go);
    for (std::size_t i = 0; i < 2000; ++i) g.push(sim.session.samples[i]);
    const auto s = g.snapshot();
    EXPECT_EQ(s.temp_warning, limit < 1) << "limit " << limit;
    const auto lines = sc::guide::render_lines(s, go, {"sim:x", "s.csv", 600}, 120, 40);
    const bool shown = std::any_of(lines.begin(), lines.end(), [](const std::string &l) {
      return l.find("! temperature span") != std::string::npos;
    });
    EXPECT_EQ(shown, limit < 1);
  }
}

// Issue 27 item 11: a jump of the stream's time (samples lost) is detected and said, once per
// jump, where before the guide ran its full time and advised "more turns between poses"; the
// view speaks in words and physical units (no "x noise variance", no "lsb").
TEST(Guide, StreamJumpIsDetectedAndTheViewSpeaksPlainly) {
  const auto sim = handheld(7);
  sc::guide::GuideOptions go;
  go.threaded = false;
  sc::guide::Guide g(sim.session, go);
  const std::size_t cut = 3000, lost = 150;  // 1.5 s of samples missing at 100 Hz
  for (std::size_t i = 0; i < 6000; ++i) {
    if (i >= cut && i < cut + lost) continue;
    g.push(sim.session.samples[i]);
    if (i + 1 == cut) {
      const auto s = g.snapshot();
      EXPECT_EQ(s.n_jumps, 0u);  // jitter-free 100 Hz: no false jump
      for (const auto &l : sc::guide::render_lines(s, go, {"sim:x", "s.csv", 600}, 200, 60)) {
        EXPECT_EQ(l.find("noise variance"), std::string::npos) << l;
        EXPECT_EQ(l.find(" lsb"), std::string::npos) << l;  // a unit, not --gyr-lsb
      }
    }
  }
  const auto s = g.snapshot();
  EXPECT_EQ(s.n_jumps, 1u);
  EXPECT_NEAR(s.last_jump_t_s, sim.session.samples[cut + lost].t_s, 1e-9);
  EXPECT_NEAR(s.largest_jump_s, 1.51, 1e-6);
  const auto lines = sc::guide::render_lines(s, go, {"sim:x", "s.csv", 600}, 200, 60);
  EXPECT_TRUE(std::any_of(lines.begin(), lines.end(), [](const std::string &l) {
    return l.find("! the stream jumped 1 time(s)") != std::string::npos;
  }));
}

// One line per event: the steps and the captured directions appear, each once.
TEST(GuideView, EventLines) {
  const auto sim = handheld(7);
  sc::guide::GuideOptions go;
  go.threaded = false;
  go.verdict.target.initial_rest_s = 1.5;
  sc::guide::Guide g(sim.session, go);
  std::vector<std::string> all;
  sc::guide::Snapshot prev;
  bool first = true;
  for (std::size_t i = 0; i < sim.session.samples.size(); ++i) {
    g.push(sim.session.samples[i]);
    if (i % 20 != 19) continue;
    const auto s = g.snapshot();
    for (auto &l : sc::guide::event_lines(first ? nullptr : &prev, s, go)) all.push_back(l);
    prev = s;
    first = false;
    if (s.step == sc::guide::Step::Done) break;
  }
  auto count = [&](const std::string &needle) {
    return std::count_if(all.begin(), all.end(),
                         [&](const std::string &l) { return l.find(needle) != std::string::npos; });
  };
  EXPECT_EQ(count("step 1 initial rest"), 1);
  EXPECT_EQ(count("step 2 poses"), 1);
  EXPECT_EQ(count("step 3 done"), 1);
  EXPECT_GE(count("captured "), 10);
  EXPECT_LE(count("captured +x ("), 1);  // a direction is announced once
}

}  // namespace
