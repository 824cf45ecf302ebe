// Simulator: the handheld and faces plans and the logger traits (sim.hpp): every trait is
// measured in the output -- rest and turn lengths, pose coverage, tremor level, sample-time
// jitter, dropped samples, offset-binary counts, the box misalignment of the faces plan.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "expect_error_code.hpp"
#include "io/error.hpp"
#include "io/session_csv.hpp"
#include "sc/params.h"
#include "sim/sim.hpp"

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
using Kind = sc::sim::Segment::Kind;

Eigen::Vector3d v3(const double v[3]) { return Eigen::Vector3d(v[0], v[1], v[2]); }

double angle_deg(const Eigen::Vector3d &a, const Eigen::Vector3d &b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) / kDeg;
}

TEST(SimHandheld, RestsTurnsAndPoseCoverage) {
  for (std::uint64_t seed : {1ull, 2ull, 3ull, 77ull}) {
    sc::sim::HandheldOptions o;
    o.seed = seed;
    const auto p = sc::sim::handheld_plan(o);
    ASSERT_GE(p.segments.size(), 3u);
    // Initial rest 2-4 s; its first 0.8-1.5 s in the hand (stronger tremor).
    ASSERT_EQ(p.segments[0].kind, Kind::Rest);
    ASSERT_EQ(p.segments[1].kind, Kind::Rest);
    const double initial = p.segments[0].duration_s + p.segments[1].duration_s;
    EXPECT_GE(initial, 2.0);
    EXPECT_LE(initial, 4.0);
    EXPECT_GE(p.segments[0].duration_s, 0.8);
    EXPECT_LE(p.segments[0].duration_s, 1.5);
    EXPECT_DOUBLE_EQ(p.segments[0].tremor_rms_rad, 1e-3 * o.hand_tremor_rms_mrad);
    EXPECT_DOUBLE_EQ(p.segments[1].tremor_rms_rad, 1e-3 * o.tremor_rms_mrad);
    // Then turn, pose, turn, pose ...: turns 1-2 s, poses 2-6 s with tremor.
    std::vector<Eigen::Vector3d> ups;
    for (std::size_t i = 2; i < p.segments.size(); i += 2) {
      const auto &t = p.segments[i], &r = p.segments[i + 1];
      ASSERT_EQ(t.kind, Kind::FaceUp);
      ASSERT_EQ(r.kind, Kind::Rest);
      EXPECT_GE(t.duration_s, 1.0);
      EXPECT_LE(t.duration_s, 2.0);
      EXPECT_GE(r.duration_s, 2.0);
      EXPECT_LE(r.duration_s, 6.0);
      EXPECT_GT(r.tremor_rms_rad, 0);
      ups.push_back(v3(t.up).normalized());
    }
    // Distinct poses (> 20 deg apart) and the kind of cube direction each is near.
    int faces = 0, edges = 0, corners = 0;
    for (std::size_t i = 0; i < ups.size(); ++i) {
      for (std::size_t j = 0; j < i; ++j) EXPECT_GT(angle_deg(ups[i], ups[j]), 20.0);
      Eigen::Vector3d c = ups[i];
      for (int k = 0; k < 3; ++k) c[k] = std::fabs(c[k]) < 0.35 ? 0.0 : (c[k] > 0 ? 1.0 : -1.0);
      EXPECT_LE(angle_deg(ups[i], c), sc::sim::kHandPoseTiltDeg + 1e-9);
      const int nz = static_cast<int>(c.cwiseAbs().sum() + 0.5);
      faces += nz == 1;
      edges += nz == 2;
      corners += nz == 3;
    }
    EXPECT_GE(ups.size(), 12u);
    EXPECT_EQ(faces, 6);
    EXPECT_EQ(corners, 8);
    EXPECT_GE(edges, 4);
  }
  sc::sim::HandheldOptions o;
  o.initial_rest = false;
  EXPECT_EQ(sc::sim::handheld_plan(o).segments.front().kind, Kind::FaceUp);
  o.initial_rest = true;
  o.start_in_hand = false;
  const auto p = sc::sim::handheld_plan(o);
  EXPECT_EQ(p.segments[0].kind, Kind::Rest);
  EXPECT_EQ(p.segments[1].kind, Kind::FaceUp);
}

// The tremor as the sensor sees it (noise-free truth): the gravity direction wanders by about
// sqrt(2) x the rms per axis, the rate is the tremor's (2-7 Hz); in the hand at the start the
// gyro norm is 0.01-0.08 rad/s as in recorded hand-held sessions.
TEST(SimHandheld, TremorLevel) {
  sc::sim::Config cfg;
  cfg.noise = sc::sim::no_noise();
  cfg.record_truth = true;
  sc::sim::HandheldOptions o;
  o.seed = 5;
  const auto plan = sc::sim::handheld_plan(o);
  const auto r = sc::sim::simulate(sc::sim::random_unit(5), plan, cfg);
  double a2 = 0, w2 = 0, hand_w2 = 0;
  std::size_t n = 0, hand_n = 0;
  for (std::size_t k = 0; k < r.intervals.size(); ++k) {
    const auto &it = r.intervals[k];
    if (it.kind != Kind::Rest) continue;
    const double tremor = plan.segments[k].tremor_rms_rad;
    const Eigen::Vector3d f0 = v3(it.f_body_mps2), w0 = v3(it.w_body_rad_s);
    for (std::size_t i = it.begin; i < it.end; ++i) {
      const double t = r.session.samples[i].t_s;
      if (t < it.t_begin_s + sc::sim::kTremorFadeS || t > it.t_end_s - sc::sim::kTremorFadeS)
        continue;  // fading in or out
      const auto &ts = r.truth_samples[i];
      const double dw = (v3(ts.w_body_rad_s) - w0).norm();
      if (k == 0) {
        hand_w2 += dw * dw;
        ++hand_n;
        continue;
      }
      ASSERT_DOUBLE_EQ(tremor, 1e-3 * o.tremor_rms_mrad);
      const double da = angle_deg(v3(ts.f_body_mps2), f0) * kDeg;
      a2 += da * da / (tremor * tremor);
      w2 += dw * dw / (tremor * tremor);
      ++n;
      EXPECT_NEAR(v3(ts.f_body_mps2).norm(), r.g_mps2, 1e-9);  // a rotation only
    }
  }
  const double ang_ratio = std::sqrt(a2 / double(n)) / std::sqrt(2.0);
  const double rate_per_rad = std::sqrt(w2 / double(n)) / std::sqrt(3.0);
  const double hand_norm = std::sqrt(hand_w2 / double(hand_n));
  std::printf(
      "tremor: direction rms / (sqrt 2 rms) %.3f, rate rms per axis %.1f rad/s per rad, "
      "in-hand gyro norm rms %.4f rad/s\n",
      ang_ratio, rate_per_rad, hand_norm);
  EXPECT_GT(ang_ratio, 0.8);
  EXPECT_LT(ang_ratio, 1.2);
  EXPECT_GT(rate_per_rad, 2 * kPi * sc::sim::kTremorMinHz * 0.8);
  EXPECT_LT(rate_per_rad, 2 * kPi * sc::sim::kTremorMaxHz);
  EXPECT_GT(hand_norm, 0.01);
  EXPECT_LT(hand_norm, 0.08);
}

// With the default noise, the poses held in the hand are a bit noisier than a true rest in the
// accelerometer (tremor adds ~ (g tremor)^2 to the noise variance), clearly in the gyro.
TEST(SimHandheld, PosesNoisierThanTrueRest) {
  sc::sim::HandheldOptions o;
  o.seed = 6;
  const auto plan = sc::sim::handheld_plan(o);
  auto still = plan;
  for (auto &s : still.segments) s.tremor_rms_rad = 0;
  sc::sim::Config cfg;
  cfg.seed = 6;
  const auto unit = sc::sim::random_unit(6);
  const auto a = sc::sim::simulate(unit, plan, cfg), b = sc::sim::simulate(unit, still, cfg);
  auto var = [](const sc::sim::SimResult &r, bool gyr) {
    double s2 = 0, n = 0;
    for (std::size_t k = 2; k < r.intervals.size(); ++k) {
      const auto &it = r.intervals[k];
      if (it.kind != Kind::Rest) continue;
      for (int ax = 0; ax < 3; ++ax) {
        double m = 0;
        for (std::size_t i = it.begin; i < it.end; ++i)
          m += (gyr ? r.session.samples[i].gyr[ax] : r.session.samples[i].acc[ax]);
        m /= double(it.end - it.begin);
        for (std::size_t i = it.begin; i < it.end; ++i) {
          const double d = (gyr ? r.session.samples[i].gyr[ax] : r.session.samples[i].acc[ax]) - m;
          s2 += d * d;
          n += 1;
        }
      }
    }
    return s2 / n;
  };
  const double ra = var(a, false) / var(b, false), rg = var(a, true) / var(b, true);
  std::printf("pose variance with tremor / without: acc %.2f, gyr %.1f\n", ra, rg);
  EXPECT_GT(ra, 1.1);
  EXPECT_LT(ra, 4.0);
  EXPECT_GT(rg, 10.0);
}

// Jitter: the timestamps are the true sample times, spread uniformly over +-jitter periods.
TEST(SimSampling, JitterIsTheTrueSampleTime) {
  sc::sim::Config cfg;
  cfg.noise = sc::sim::no_noise();
  cfg.jitter_frac = 0.3;
  cfg.rate_hz = 100;
  sc::sim::Plan p;
  sc::sim::Segment rot;
  rot.kind = Kind::Rotate;
  rot.duration_s = 20;
  rot.angle_deg = 720;
  rot.axis[0] = 1;
  rot.axis[2] = 0;
  p.segments.push_back(rot);
  sc_params_t unit;
  sc_params_identity(&unit, 1e-3, 1e-4);
  const auto r = sc::sim::simulate(unit, p, cfg);
  ASSERT_EQ(r.session.samples.size(), 2000u);
  double s1 = 0, s2 = 0, mx = 0;
  for (std::size_t k = 0; k < r.session.samples.size(); ++k) {
    const double t = r.session.samples[k].t_s;
    if (k > 0) {
      EXPECT_GT(t, r.session.samples[k - 1].t_s);
    }
    const double d = t * cfg.rate_hz - double(k);
    if (k > 0) {  // sample 0 is clamped at t >= 0
      s1 += d;
      s2 += d * d;
    }
    mx = std::max(mx, std::fabs(d));
    // The gyro x reading is the profile's rate at exactly this time: angle/D (1 - cos 2 pi x).
    const double x = t / rot.duration_s;
    const double w = 720 * kDeg / rot.duration_s * (1 - std::cos(2 * kPi * x));
    const double w_earth = r.session.samples[k].gyr[0] * 1e-4 - w;
    EXPECT_LT(std::fabs(w_earth), 1e-4) << "sample " << k;  // the Earth rate only
  }
  const double n = double(r.session.samples.size() - 1);
  const double sd = std::sqrt(s2 / n - (s1 / n) * (s1 / n));
  std::printf("jitter: mean %.4f, std %.4f (uniform: %.4f), max %.4f periods\n", s1 / n, sd,
              0.3 / std::sqrt(3.0), mx);
  EXPECT_LE(mx, 0.3 + 1e-9);
  EXPECT_NEAR(s1 / n, 0.0, 0.02);
  EXPECT_NEAR(sd, 0.3 / std::sqrt(3.0), 0.01);
}

// Dropped samples: the expected fraction, no run longer than kMaxDropRun, timestamps still on
// the sample clock, the kept samples carry the same noise as without drops, intervals re-indexed.
TEST(SimSampling, DroppedSamples) {
  sc::sim::Config cfg;
  cfg.seed = 9;
  const auto unit = sc::sim::random_unit(9);
  const auto plan = sc::sim::default_plan();
  const auto full = sc::sim::simulate(unit, plan, cfg);
  cfg.drop_rate = 0.01;
  const auto r = sc::sim::simulate(unit, plan, cfg);
  const std::size_t n0 = full.session.samples.size(), n = r.session.samples.size();
  EXPECT_EQ(n0 - n, r.dropped_samples);
  const double expect = 0.01 * double(n0), sigma = std::sqrt(expect);
  std::printf("dropped %zu of %zu (expected %.0f +- %.0f)\n", r.dropped_samples, n0, expect, sigma);
  EXPECT_NEAR(double(r.dropped_samples), expect, 4 * sigma);
  std::size_t j = 0, longest_gap = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const auto &s = r.session.samples[k];
    const double idx = s.t_s * cfg.rate_hz;
    ASSERT_NEAR(idx, std::round(idx), 1e-6);
    const auto nominal = static_cast<std::size_t>(std::llround(idx));
    if (k > 0) longest_gap = std::max(longest_gap, nominal - j);
    j = nominal;
    const auto &f = full.session.samples[nominal];
    for (int a = 0; a < 3; ++a) {
      ASSERT_EQ(s.acc[a], f.acc[a]);
      ASSERT_EQ(s.gyr[a], f.gyr[a]);
    }
    ASSERT_EQ(s.temp_degc, f.temp_degc);
  }
  EXPECT_LE(longest_gap, std::size_t(sc::sim::kMaxDropRun + 1));
  EXPECT_GE(longest_gap, 2u);
  for (const auto &it : r.intervals) {
    if (it.begin < n) {
      EXPECT_GE(r.session.samples[it.begin].t_s, it.t_begin_s);
    }
    if (it.begin > 0) {
      EXPECT_LT(r.session.samples[it.begin - 1].t_s, it.t_begin_s);
    }
    if (it.end > 0) {
      EXPECT_LT(r.session.samples[it.end - 1].t_s, it.t_end_s);
    }
  }
  cfg.drop_rate = 0.6;
  EXPECT_ERROR_CODE(sc::sim::simulate(unit, plan, cfg), sc::ErrorCode::BadInput);
  cfg.drop_rate = 0;
  cfg.jitter_frac = 0.51;
  EXPECT_ERROR_CODE(sc::sim::simulate(unit, plan, cfg), sc::ErrorCode::BadInput);
}

TEST(SimSampling, OffsetBinaryCounts) {
  sc::sim::Config cfg;
  cfg.seed = 10;
  const auto r = sc::sim::simulate(sc::sim::random_unit(10), sc::sim::static_plan(5), cfg);
  sc::Session s = r.session;
  sc::sim::to_offset_binary(s, 16, 16);
  for (std::size_t k = 0; k < s.samples.size(); ++k)
    for (int a = 0; a < 3; ++a) {
      EXPECT_EQ(s.samples[k].acc[a], r.session.samples[k].acc[a] + 32768);
      EXPECT_EQ(s.samples[k].gyr[a], r.session.samples[k].gyr[a] + 32768);
      EXPECT_GE(s.samples[k].acc[a], 0);
      EXPECT_LT(s.samples[k].acc[a], 65536);
    }
  // Written as `lsb` columns of the session CSV and read back unchanged.
  const std::string text = sc::session_csv_text(s, "offset binary");
  const sc::Session back = sc::parse_session_csv(text.data(), text.size(), "ob");
  ASSERT_EQ(back.samples.size(), s.samples.size());
  EXPECT_EQ(back.samples[3].acc[2], s.samples[3].acc[2]);
  sc::Session phys = r.session;
  phys.acc_unit = sc::AccUnit::Mps2;
  EXPECT_ERROR_CODE(sc::sim::to_offset_binary(phys, 16, 16), sc::ErrorCode::BadInput);
  sc::Session narrow = r.session;
  EXPECT_ERROR_CODE(sc::sim::to_offset_binary(narrow, 4, 16),
                    sc::ErrorCode::BadInput);  // counts beyond 4 bits
}

// Faces plan: 2.5 s initial rest with the box +z up, the six faces, then full turns about the
// box axes while each points up; the box is misaligned from the body axes by a small rotation.
TEST(SimFaces, FacesAndTurnsAreBoxAxes) {
  sc::sim::FacesOptions o;
  o.seed = 12;
  double ax[3][3];
  sc::sim::faces_box_axes(o, ax);
  Eigen::Matrix3d B;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) B(i, j) = ax[i][j];
  EXPECT_NEAR((B.transpose() * B - Eigen::Matrix3d::Identity()).norm(), 0, 1e-12);
  const double mis = Eigen::AngleAxisd(B).angle();
  EXPECT_GT(mis, 1e-4);
  EXPECT_LE(mis, std::sqrt(3.0) * 1e-3 * o.box_misalign_mrad + 1e-12);
  sc::sim::Config cfg;
  cfg.noise = sc::sim::no_noise();
  const auto plan = sc::sim::faces_plan(o);
  const auto r = sc::sim::simulate(sc::sim::random_unit(12), plan, cfg);
  ASSERT_EQ(r.intervals[0].kind, Kind::Rest);
  EXPECT_DOUBLE_EQ(r.intervals[0].t_end_s, 2.5);
  int face_seen[6] = {0, 0, 0, 0, 0, 0};
  int turns = 0;
  for (const auto &it : r.intervals) {
    if (it.kind == Kind::Rest) {
      const Eigen::Vector3d u = v3(it.f_body_mps2) / r.g_mps2;  // up, body frame
      int hit = -1;
      for (int f = 0; f < 6; ++f) {
        const Eigen::Vector3d e = (f % 2 ? -1.0 : 1.0) * B.col(f / 2);
        if ((u - e).norm() < 1e-9) hit = f;
      }
      ASSERT_GE(hit, 0) << "a rest not on a box face";
      ++face_seen[hit];
      EXPECT_GE(it.t_end_s - it.t_begin_s, 2.5 - 1e-9);
    } else if (it.kind == Kind::Rotate) {
      EXPECT_NEAR(it.angle_rad, 2 * kPi, 1e-12);
      const Eigen::Vector3d n = v3(it.axis_body);
      bool box_axis = false;
      for (int k = 0; k < 3; ++k) box_axis = box_axis || (n - B.col(k)).norm() < 1e-12;
      EXPECT_TRUE(box_axis);
      // About the vertical: the gravity direction is the same before and after.
      Eigen::Vector3d up = Eigen::Vector3d::Zero();
      for (const auto &jt : r.intervals)
        if (jt.kind == Kind::Rest && jt.t_end_s == it.t_begin_s)
          up = v3(jt.f_body_mps2).normalized();
      EXPECT_NEAR(std::fabs(up.dot(n)), 1.0, 1e-9);
      ++turns;
    }
  }
  for (int f = 0; f < 6; ++f) EXPECT_GE(face_seen[f], 1) << f;
  EXPECT_EQ(turns, 3);
}

TEST(SimPlanJson, TremorRoundTripsAndNamedPlans) {
  const auto p = sc::sim::handheld_plan();
  const auto q = sc::sim::plan_from_json(sc::sim::plan_to_json(p));
  ASSERT_EQ(p.segments.size(), q.segments.size());
  for (std::size_t i = 0; i < p.segments.size(); ++i)
    EXPECT_NEAR(q.segments[i].tremor_rms_rad, p.segments[i].tremor_rms_rad, 1e-15);
  EXPECT_EQ(sc::sim::named_plan("handheld").name, "handheld");
  EXPECT_EQ(sc::sim::named_plan("faces").name, "faces");
  auto j = sc::sim::plan_to_json(p);
  j["segments"][2]["tremor_rms_mrad"] = 1.0;  // a turn cannot tremble
  EXPECT_ERROR_CODE(sc::sim::plan_from_json(j), sc::ErrorCode::BadInput);
}

}  // namespace
