// Segmentation against the simulator's true rests (SimResult: the plan's rest segments, what
// `simulate --save-truth` writes as provenance.simulation.rests), over plans that cover what
// people do. Per plan one '#' line; over all plans:
//   BENCH seg_boundary_err_ms_p95 <x> ms   95 % point of |detected - true| boundary (target <= 60)
//   BENCH seg_rests_found_ratio <x>        true rests matched by a detected rest (>= 0.98)
//   BENCH seg_rests_with_motion <N>        detected rests holding a sample of true motion (0)
// and the fit's own direction figure against an independent scoring of the same calibration on
// the TRUE rests (fit::evaluate, the reference compensation):
//   BENCH fit_direction_figure_ratio <median>   (target 0.8 .. 1.25), with its min and max.
// A true rest is matched by the detected rest overlapping it most when the overlap is >= half of
// it. A sample holds true motion when it is outside every true rest and its true rate exceeds the
// Earth rate by 3 gyro noise sigmas (slower than that, no one could see it).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "fit/detect.hpp"
#include "fit/evaluate.hpp"
#include "fit/fit.hpp"
#include "io/error.hpp"
#include "io/session_csv.hpp"
#include "sim/sim.hpp"

namespace {

using sc::sim::Plan;
using sc::sim::Segment;

Segment rest_seg(double d, double tremor_rad = 0) {
  Segment s;
  s.kind = Segment::Kind::Rest;
  s.duration_s = d;
  s.tremor_rms_rad = tremor_rad;
  return s;
}

// The default plan with every pose rest (not the initial one) set to rest_s.
Plan short_rests(double rest_s) {
  Plan p = sc::sim::default_plan();
  p.name = "short rests 1 s";
  for (std::size_t i = 1; i < p.segments.size(); ++i)
    if (p.segments[i].kind == Segment::Kind::Rest) p.segments[i].duration_s = rest_s;
  return p;
}

Plan long_initial_rest() {
  Plan p = sc::sim::default_plan();
  p.name = "initial rest 300 s";
  p.segments[0].duration_s = 300;
  return p;
}

// After every turn the sensor rings (a hand's put-down): 0.8 s of 2 mrad oscillation, not a rest.
Plan ringing(std::vector<bool> &not_rest) {
  Plan p = sc::sim::default_plan();
  p.name = "put-down ringing";
  std::vector<Segment> out;
  for (std::size_t i = 0; i < p.segments.size(); ++i) {
    if (i > 0 && p.segments[i].kind == Segment::Kind::Rest) {
      out.push_back(rest_seg(0.8, 2e-3));
      not_rest.resize(out.size(), false);
      not_rest.back() = true;
    }
    out.push_back(p.segments[i]);
  }
  not_rest.resize(out.size(), false);
  p.segments = out;
  return p;
}

// Turns at 5 deg/s (world-fixed axes, 0.3 s ramps), about 60 deg each, 3 s rests.
Plan slow_turns() {
  Plan p;
  p.name = "slow turns 5 deg/s";
  p.segments.push_back(rest_seg(20));
  const double axes[6][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0}, {0, 1, 1}, {1, 0, 1}};
  for (int k = 0; k < 12; ++k) {
    Segment s;
    s.kind = Segment::Kind::Spin;
    for (int i = 0; i < 3; ++i) s.axis[i] = axes[k % 6][i];
    s.rate_dps = k % 2 ? -5.0 : 5.0;
    s.ramp_s = 0.3;
    s.duration_s = 60.0 / 5.0 + s.ramp_s;
    p.segments.push_back(s);
    p.segments.push_back(rest_seg(3));
  }
  return p;
}

// A 20-faced fixture: the icosahedron's face normals (neighbours 41.8 deg apart) in turn.
Plan twenty_faces() {
  Plan p;
  p.name = "20-faced fixture";
  p.segments.push_back(rest_seg(20));
  const double f = (1 + std::sqrt(5.0)) / 2, r = 1 / f;
  std::vector<std::array<double, 3>> up;
  for (int a : {-1, 1})
    for (int b : {-1, 1})
      for (int c : {-1, 1}) up.push_back({double(a), double(b), double(c)});
  for (int a : {-1, 1})
    for (int b : {-1, 1}) {
      up.push_back({0, a * r, b * f});
      up.push_back({a * r, b * f, 0});
      up.push_back({a * f, 0, b * r});
    }
  // Visit nearby faces in turn (greedy nearest neighbour from +z-ish).
  std::vector<bool> used(up.size(), false);
  std::array<double, 3> cur = {0, 0, 1};
  for (std::size_t k = 0; k < up.size(); ++k) {
    std::size_t best = 0;
    double bd = -1e9;
    for (std::size_t i = 0; i < up.size(); ++i) {
      if (used[i]) continue;
      const double n = std::sqrt(up[i][0] * up[i][0] + up[i][1] * up[i][1] + up[i][2] * up[i][2]);
      const double d = (up[i][0] * cur[0] + up[i][1] * cur[1] + up[i][2] * cur[2]) / n;
      if (d > bd) bd = d, best = i;
    }
    used[best] = true;
    cur = up[best];
    const double n = std::sqrt(cur[0] * cur[0] + cur[1] * cur[1] + cur[2] * cur[2]);
    for (double &x : cur) x /= n;
    Segment s;
    s.kind = Segment::Kind::FaceUp;
    s.duration_s = 1.5;
    for (int i = 0; i < 3; ++i) s.up[i] = cur[i];
    p.segments.push_back(s);
    p.segments.push_back(rest_seg(3));
  }
  return p;
}

struct Score {
  std::vector<double> err_ms;
  std::size_t n_true = 0, found = 0, with_motion = 0, n_det = 0;
};

void score(const sc::sim::SimResult &r, const std::vector<bool> &not_rest,
           const sc::sim::Config &cfg, Score &sc_out) {
  const auto det = sc::fit::detect_static(r.session, [] {
    sc::fit::DetectOptions o;
    o.require_initial_rest = false;
    return o;
  }());
  const std::size_t n = r.session.samples.size();
  std::vector<unsigned char> in_rest(n, 0);
  std::vector<std::pair<std::size_t, std::size_t>> truth;
  for (std::size_t k : r.rest_intervals) {
    if (k < not_rest.size() && not_rest[k]) continue;
    const auto &it = r.intervals[k];
    truth.push_back({it.begin, it.end});
    for (std::size_t i = it.begin; i < it.end; ++i) in_rest[i] = 1;
  }
  double sig = 0;
  for (int ax = 0; ax < 3; ++ax)
    sig = std::max(sig, cfg.noise.gyr.white[ax] * std::sqrt(cfg.rate_hz));
  const double moving = sc::sim::kEarthRate_rad_s + 3 * sig;
  const double dt_ms = 1000.0 / cfg.rate_hz;
  for (const auto &iv : det.statics) {
    bool mot = false;
    for (std::size_t i = iv.first; i < iv.last && !mot; ++i) {
      if (in_rest[i]) continue;
      const double *w = r.truth_samples[i].w_body_rad_s;
      mot = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]) > moving;
    }
    sc_out.with_motion += mot;
  }
  sc_out.n_det += det.statics.size();
  for (const auto &t : truth) {
    ++sc_out.n_true;
    std::size_t best = 0, bo = 0;
    for (std::size_t k = 0; k < det.statics.size(); ++k) {
      const std::size_t a = std::max(t.first, det.statics[k].first);
      const std::size_t b = std::min(t.second, det.statics[k].last);
      if (b > a && b - a > bo) bo = b - a, best = k;
    }
    if (2 * bo < t.second - t.first) continue;
    ++sc_out.found;
    const auto &d = det.statics[best];
    sc_out.err_ms.push_back(std::abs(double(d.first) - double(t.first)) * dt_ms);
    sc_out.err_ms.push_back(std::abs(double(d.last) - double(t.second)) * dt_ms);
  }
}

double p95(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(0.95 * static_cast<double>(v.size() - 1))];
}

sc::sim::Config config(std::uint64_t seed) {
  sc::sim::Config cfg;
  cfg.rate_hz = 100;
  cfg.seed = seed;
  cfg.lat_deg = 45;
  cfg.record_truth = true;
  return cfg;
}

// The fit's direction figure (rms over the used motions) / the same calibration scored on the
// true rests by fit::evaluate. 0 when the fit refuses.
double direction_ratio(const sc::sim::SimResult &r, std::string *why) {
  sc::fit::FitOptions o;
  o.has_lat = true;
  o.lat_deg = 45;
  o.g_mps2 = r.g_mps2;
  o.acc_lsb_mps2 = r.truth.acc.lsb_weight;
  o.gyr_lsb_rad_s = r.truth.gyr.lsb_weight;
  sc::fit::FitResult f;
  try {
    f = sc::fit::fit_session(r.session, o);
  } catch (const sc::Error &e) {
    *why = e.what();
    return 0;
  }
  double s2 = 0;
  std::size_t nm = 0;
  for (const auto &m : f.motions)
    if (m.used) s2 += m.dir_err_after_deg * m.dir_err_after_deg, ++nm;
  sc::fit::Detection truth_det;
  for (std::size_t k : r.rest_intervals)
    truth_det.statics.push_back({r.intervals[k].begin, r.intervals[k].end});
  truth_det.gyr_saturated.assign(r.session.samples.size(), 0);
  const auto ev = sc::fit::evaluate(r.session, truth_det,
                                    sc::fit::params_for_session(f.params, r.session), r.g_mps2);
  const double fig = nm ? std::sqrt(s2 / static_cast<double>(nm)) : 0;
  return ev.dir_rms_deg > 0 ? fig / ev.dir_rms_deg : 0;
}

}  // namespace

int main() {
  struct Named {
    std::string name;
    Plan plan;
    std::vector<bool> not_rest;
    int encoding = 0;  // 1 offset binary, 2 the imu_tk file pair
  };
  std::vector<Named> plans;
  plans.push_back({"default", sc::sim::default_plan(), {}, 0});
  {
    sc::sim::HandheldOptions h;
    plans.push_back({"hand-held with tremor", sc::sim::handheld_plan(h), {}, 0});
  }
  {
    Named r{"put-down ringing", {}, {}, 0};
    r.plan = ringing(r.not_rest);
    plans.push_back(r);
  }
  plans.push_back({"slow turns 5 deg/s", slow_turns(), {}, 0});
  plans.push_back({"short rests 1 s", short_rests(1.0), {}, 0});
  plans.push_back({"20-faced fixture", twenty_faces(), {}, 0});
  plans.push_back({"initial rest 300 s", long_initial_rest(), {}, 0});
  plans.push_back({"offset-binary counts", sc::sim::default_plan(), {}, 1});
  plans.push_back({"imu_tk file pair", sc::sim::default_plan(), {}, 2});
  const int kSeeds = 3;
  Score all;
  std::vector<double> ratios;
  const auto tmp = std::filesystem::temp_directory_path();
  for (const auto &np : plans) {
    Score ps;
    for (int s = 1; s <= kSeeds; ++s) {
      const auto cfg = config(static_cast<std::uint64_t>(s));
      const auto truth = sc::sim::random_unit(cfg.seed, cfg.sensor);
      auto r = sc::sim::simulate(truth, np.plan, cfg);
      if (np.encoding == 1) sc::sim::to_offset_binary(r.session, 16, 16);
      if (np.encoding == 2) {
        const auto a = (tmp / "bench_segment_acc.txt").string();
        const auto g = (tmp / "bench_segment_gyr.txt").string();
        sc::write_imutk(a, g, r.session);
        r.session = sc::read_imutk(a, g);
        std::filesystem::remove(a);
        std::filesystem::remove(g);
      }
      Score one;
      try {
        score(r, np.not_rest, cfg, one);
      } catch (const sc::Error &e) {
        std::printf("# %-24s seed %d: detector error: %s\n", np.name.c_str(), s, e.what());
        one.n_true = r.rest_intervals.size();
      }
      ps.err_ms.insert(ps.err_ms.end(), one.err_ms.begin(), one.err_ms.end());
      ps.n_true += one.n_true;
      ps.found += one.found;
      ps.with_motion += one.with_motion;
      ps.n_det += one.n_det;
      if (np.encoding == 0 && (np.name == "default" || np.name == "hand-held with tremor")) {
        std::string why;
        const double q = direction_ratio(r, &why);
        if (q > 0) {
          ratios.push_back(q);
          std::printf("# %-24s seed %d: direction figure ratio %.3f\n", np.name.c_str(), s, q);
        } else
          std::printf("# %-24s seed %d: fit refused: %.160s\n", np.name.c_str(), s, why.c_str());
      }
    }
    double mx = 0;
    for (double e : ps.err_ms) mx = std::max(mx, e);
    std::printf(
        "# %-24s rests %zu/%zu found (%zu detected), boundary p95 %.0f ms max %.0f ms, "
        "with motion %zu\n",
        np.name.c_str(), ps.found, ps.n_true, ps.n_det, p95(ps.err_ms), mx, ps.with_motion);
    all.err_ms.insert(all.err_ms.end(), ps.err_ms.begin(), ps.err_ms.end());
    all.n_true += ps.n_true;
    all.found += ps.found;
    all.with_motion += ps.with_motion;
  }
  std::printf("BENCH seg_boundary_err_ms_p95 %.1f ms\n", p95(all.err_ms));
  std::printf("BENCH seg_rests_found_ratio %.4f\n",
              all.n_true ? static_cast<double>(all.found) / static_cast<double>(all.n_true) : 0.0);
  std::printf("BENCH seg_rests_with_motion %zu\n", all.with_motion);
  std::sort(ratios.begin(), ratios.end());
  const double med = ratios.empty() ? 0 : ratios[ratios.size() / 2];
  std::printf("BENCH fit_direction_figure_ratio %.3f\n", med);
  std::printf("BENCH fit_direction_figure_ratio_min %.3f\n", ratios.empty() ? 0 : ratios.front());
  std::printf("BENCH fit_direction_figure_ratio_max %.3f\n", ratios.empty() ? 0 : ratios.back());
  return 0;
}
