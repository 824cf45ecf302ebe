// strapcal host — `strapcal inspect` logic (inspect.hpp, docs/inspect.md).
#include "fit/inspect.hpp"

#include <algorithm>
#include <cstdarg>
#include <cmath>
#include <cstdio>
#include <limits>

#include "io/constants.hpp"
#include "fit/overload.hpp"
#include "io/printf.hpp"
#include "io/error.hpp"

namespace sc::fit {
namespace {

using sc::text::printf_line;

const char *acc_unit_name(AccUnit u) {
  switch (u) {
    case AccUnit::Lsb: return "lsb";
    case AccUnit::Mps2: return "m/s^2";
    case AccUnit::G: return "g";
  }
  return "?";
}

const char *gyr_unit_name(GyrUnit u) {
  switch (u) {
    case GyrUnit::Lsb: return "lsb";
    case GyrUnit::RadS: return "rad/s";
    case GyrUnit::Dps: return "deg/s";
  }
  return "?";
}

std::vector<CubeDirection> cube_directions() {
  std::vector<CubeDirection> out;
  for (int x = -1; x <= 1; ++x)
    for (int y = -1; y <= 1; ++y)
      for (int z = -1; z <= 1; ++z) {
        const int nz = (x != 0) + (y != 0) + (z != 0);
        if (nz == 0) continue;
        CubeDirection c;
        c.dir = Eigen::Vector3d(x, y, z).normalized();
        c.kind = nz == 1 ? "face" : nz == 2 ? "edge" : "corner";
        const int v[3] = {x, y, z};
        for (int a = 0; a < 3; ++a)
          if (v[a] != 0) c.name += std::string(v[a] > 0 ? "+" : "-") + "xyz"[a];
        out.push_back(c);
      }
  // Faces first, then edges, then corners (stable within a kind).
  std::stable_sort(out.begin(), out.end(), [](const CubeDirection &a, const CubeDirection &b) {
    auto rank = [](const std::string &k) { return k == "face" ? 0 : k == "edge" ? 1 : 2; };
    return rank(a.kind) < rank(b.kind);
  });
  return out;
}

}  // namespace

TimeQuality time_quality(const Session &s) {
  TimeQuality q;
  const auto &v = s.samples;
  if (v.size() < 2) return q;
  std::vector<double> dt(v.size() - 1);
  for (std::size_t i = 1; i < v.size(); ++i) dt[i - 1] = v[i].t_s - v[i - 1].t_s;
  std::vector<double> tmp = dt;
  const auto mid = tmp.begin() + static_cast<std::ptrdiff_t>(tmp.size() / 2);
  std::nth_element(tmp.begin(), mid, tmp.end());
  q.median_dt_s = *mid;
  q.rate_hz = q.median_dt_s > 0 ? 1.0 / q.median_dt_s : 0.0;
  double s2 = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < dt.size(); ++i) {
    if (dt[i] > kGapPeriods * q.median_dt_s) {
      ++q.n_gaps;
      q.gap_total_s += dt[i] - q.median_dt_s;
      q.longest_gap_s = std::max(q.longest_gap_s, dt[i]);
      if (q.gaps.size() < kMaxGapsListed) q.gaps.push_back({v[i].t_s, dt[i]});
      continue;
    }
    const double e = dt[i] - q.median_dt_s;
    s2 += e * e;
    q.jitter_max_s = std::max(q.jitter_max_s, std::abs(e));
    ++n;
  }
  q.jitter_rms_s = n ? std::sqrt(s2 / static_cast<double>(n)) : 0.0;
  return q;
}

Inspection inspect_session(const Session &s, const FitOptions &opt) {
  Inspection in;
  in.source = s.source;
  in.acc_unit = acc_unit_name(s.acc_unit);
  in.gyr_unit = gyr_unit_name(s.gyr_unit);
  in.n_samples = s.samples.size();
  in.time = time_quality(s);
  if (!s.samples.empty()) in.duration_s = s.samples.back().t_s - s.samples.front().t_s;
  DetectOptions dopt;
  dopt.require_initial_rest = false;
  in.det = detect_static(s, dopt);
  const Detection &d = in.det;
  const auto &v = s.samples;

  // Rests.
  in.directions_bias_removed = d.ellipsoid.ok;
  for (std::size_t k = 0; k < d.statics.size(); ++k) {
    const Interval &iv = d.statics[k];
    InspectRest r;
    r.first = iv.first;
    r.last = iv.last;
    r.t_start_s = v[iv.first].t_s;
    r.length_s = v[iv.last - 1].t_s - v[iv.first].t_s;
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    for (std::size_t i = iv.first; i < iv.last; ++i)
      m += Eigen::Vector3d(v[i].acc[0], v[i].acc[1], v[i].acc[2]);
    m /= static_cast<double>(iv.last - iv.first);
    r.gravity = d.ellipsoid.ok ? d.ellipsoid.direction(m) : m.normalized();
    if (k < d.interval_noise.size())
      for (int a = 0; a < 3; ++a) {
        r.acc_sd[a] = std::sqrt(d.interval_noise[k].acc_var[a]);
        r.gyr_sd[a] = std::sqrt(d.interval_noise[k].gyr_var[a]);
      }
    in.rests.push_back(r);
  }
  // Cube coverage.
  in.cube = cube_directions();
  for (auto &c : in.cube) {
    for (const auto &r : in.rests)
      if (r.gravity.allFinite())
        c.nearest_deg = std::min(
            c.nearest_deg, std::acos(std::clamp(c.dir.dot(r.gravity), -1.0, 1.0)) * 180 / kPi);
    c.covered = c.nearest_deg <= kCoverDeg;
    in.n_cube_covered += c.covered ? 1 : 0;
  }
  // Motions: the stretches between consecutive rests.
  for (std::size_t k = 0; k + 1 < d.statics.size(); ++k) {
    ++in.n_motions;
    in.motion_s += v[d.statics[k + 1].first].t_s - v[d.statics[k].last - 1].t_s;
  }
  // Temperature.
  in.has_temp = s.has_temp;
  if (s.has_temp && !v.empty()) {
    in.temp_min_degc = std::numeric_limits<double>::infinity();
    in.temp_max_degc = -in.temp_min_degc;
    for (const auto &x : v) {
      in.temp_min_degc = std::min(in.temp_min_degc, x.temp_degc);
      in.temp_max_degc = std::max(in.temp_max_degc, x.temp_degc);
    }
  }

  // Findings.
  auto &f = in.findings;
  if (d.n_orientations < kMinOrientations)
    f.push_back("too few poses: " + std::to_string(d.n_orientations) +
                " distinct orientations (need 9 for the 9 accelerometer terms, 12 or more "
                "recommended)");
  if (!d.ellipsoid.ok)
    f.push_back(
        "the rests' mean vectors do not determine an ellipsoid (fewer than 9 rests, or "
        "all in one plane): directions are raw, not bias-removed");
  if (in.n_cube_covered < 12)
    f.push_back(std::to_string(in.n_cube_covered) +
                " of the 26 cube directions covered: turn the sensor so that more faces, "
                "edges and corners point up");
  if (!d.has_initial_rest)
    f.push_back(d.statics.empty() || d.statics[0].first > d.window
                    ? "no initial rest: the session starts moving; the gyro bias comes from "
                      "the poses"
                    : "no initial rest: the first seconds are not still (gyro " +
                          text::printf_line("%.0f", d.initial_gyr_stat) +
                          " times the rest noise variance); the gyro bias comes from the poses");
  if (d.n_saturated > 0)
    f.push_back(std::to_string(d.n_saturated) +
                " samples with the gyro at a rail: motions through them cannot be integrated");
  if (d.n_acc_saturated > 0)
    f.push_back(std::to_string(d.n_acc_saturated) +
                " samples with the accelerometer at a rail (saturation)");
  {
    const auto ov = rests_in_overload_hold(s, d, opt.overload_hold_s);
    if (!ov.empty())
      f.push_back(std::to_string(ov.size()) + " rests begin within the overload hold (" +
                  text::printf_line("%.3g s", opt.overload_hold_s) +
                  ") after a saturated input: the fit leaves the samples inside the hold out "
                  "(the bias shifts after an overload)");
  }
  if (in.time.n_gaps > 0)
    f.push_back(std::to_string(in.time.n_gaps) + " gaps longer than 1.5 periods (longest " +
                text::printf_line("%.3g s", in.time.longest_gap_s) + ")");
  if (in.time.jitter_max_s > 0.5 * in.time.median_dt_s)
    f.push_back("time-step jitter up to " +
                text::printf_line("%.3g", in.time.jitter_max_s / in.time.median_dt_s) + " periods");

  {
    VerdictOptions vo;
    vo.g_mps2 = opt.g_mps2 > 0 ? opt.g_mps2 : kStandardGravity_mps2;
    vo.gyr_lsb_rad_s = opt.gyr_lsb_rad_s;
    in.target = session_verdict(s, in.det, vo);
  }
  // What the fit would do.
  try {
    const FitResult r = fit_session(s, opt);
    in.fit_ok = true;
    in.fit_warnings = r.warnings;
    in.fit_poses = r.poses.size();
    in.fit_motions = r.motions.size();
  } catch (const Error &e) {
    in.fit_ok = false;
    in.fit_error = e.what();
  }
  in.verdict = in.fit_ok ? "fit would succeed: " + std::to_string(in.fit_poses) + " poses, " +
                               std::to_string(in.fit_motions) + " motions, " +
                               std::to_string(in.fit_warnings.size()) + " warnings"
                         : "fit would refuse: " + in.fit_error;
  return in;
}

nlohmann::json inspection_to_json(const Inspection &in) {
  using nlohmann::json;
  const Detection &d = in.det;
  json j;
  j["schema"] = "strapcal-inspect/1";
  j["source"] = in.source;
  j["samples"] = in.n_samples;
  j["units"] = {{"acc", in.acc_unit}, {"gyr", in.gyr_unit}};
  j["duration_s"] = in.duration_s;
  const auto &t = in.time;
  j["time"] = {{"rate_hz", t.rate_hz},
               {"median_dt_s", t.median_dt_s},
               {"jitter_rms_s", t.jitter_rms_s},
               {"jitter_max_s", t.jitter_max_s},
               {"gaps", t.n_gaps},
               {"gap_total_s", t.gap_total_s},
               {"longest_gap_s", t.longest_gap_s}};
  json gl = json::array();
  for (const auto &g : t.gaps) gl.push_back({{"t_s", g.t_s}, {"dt_s", g.dt_s}});
  j["time"]["gap_list"] = gl;
  j["noise"] = {
      {"from", d.noise_from},
      {"acc_sd", {std::sqrt(d.acc_var[0]), std::sqrt(d.acc_var[1]), std::sqrt(d.acc_var[2])}},
      {"gyr_sd", {std::sqrt(d.gyr_var[0]), std::sqrt(d.gyr_var[1]), std::sqrt(d.gyr_var[2])}}};
  json cands = json::array();
  for (std::size_t k = 0; k < d.candidates.size(); ++k) {
    const auto &c = d.candidates[k];
    cands.push_back({{"factor", c.factor},
                     {"intervals", c.n_intervals},
                     {"orientations", c.n_orientations},
                     {"static_s", c.static_s},
                     {"score", std::isfinite(c.score) ? json(c.score) : json(nullptr)},
                     {"eligible", c.eligible},
                     {"chosen", k == d.chosen}});
  }
  j["detector"] = {{"window_s", d.window_s},
                   {"window", d.window},
                   {"threshold_factor", d.threshold_factor},
                   {"gyr_threshold_factor", d.gyr_threshold_factor},
                   {"candidates", cands}};
  j["initial_rest"] = {{"present", d.has_initial_rest}, {"length_s", d.initial_rest_s}};
  json rests = json::array();
  for (const auto &r : in.rests)
    rests.push_back({{"t_start_s", r.t_start_s},
                     {"length_s", r.length_s},
                     {"acc_sd", {r.acc_sd[0], r.acc_sd[1], r.acc_sd[2]}},
                     {"gyr_sd", {r.gyr_sd[0], r.gyr_sd[1], r.gyr_sd[2]}},
                     {"gravity", {r.gravity[0], r.gravity[1], r.gravity[2]}}});
  j["rests"] = rests;
  j["orientations"] = d.n_orientations;
  j["directions_bias_removed"] = in.directions_bias_removed;
  if (d.ellipsoid.ok) {
    json m = json::array();
    for (int r = 0; r < 3; ++r)
      m.push_back({d.ellipsoid.m(r, 0), d.ellipsoid.m(r, 1), d.ellipsoid.m(r, 2)});
    j["coarse_ellipsoid"] = {
        {"bias", {d.ellipsoid.bias[0], d.ellipsoid.bias[1], d.ellipsoid.bias[2]}},
        {"m", m},
        {"rms_rel", d.ellipsoid.rms_rel}};
  }
  json cube = json::array();
  for (const auto &c : in.cube)
    cube.push_back({{"name", c.name},
                    {"kind", c.kind},
                    {"covered", c.covered},
                    {"nearest_deg", c.nearest_deg}});
  j["cube"] = {{"covered", in.n_cube_covered}, {"directions", cube}};
  j["motions"] = {{"count", in.n_motions}, {"total_s", in.motion_s}};
  j["saturation"] = {{"gyr_samples", d.n_saturated}, {"acc_samples", d.n_acc_saturated}};
  j["temperature"] = in.has_temp
                         ? json{{"min_degc", in.temp_min_degc}, {"max_degc", in.temp_max_degc}}
                         : json(nullptr);
  j["findings"] = in.findings;
  j["fit"] = {{"ok", in.fit_ok},
              {"poses", in.fit_poses},
              {"motions", in.fit_motions},
              {"warnings", in.fit_warnings},
              {"error", in.fit_error}};
  j["verdict"] = in.verdict;
  {
    const Verdict &v = in.target;
    json terms = json::array();
    for (const auto &term : v.terms)
      terms.push_back({{"name", term.name},
                       {"unit", term.unit},
                       {"determined", term.determined},
                       {"sigma", term.sigma},
                       {"target", term.target},
                       {"met", term.met}});
    j["target"] = {{"met", v.target_met}, {"poses", v.n_poses},  {"captured", v.n_captured},
                   {"terms", terms},      {"next", v.next_text}, {"missing", v.missing}};
  }
  return j;
}

std::string inspection_text(const Inspection &in) {
  const Detection &d = in.det;
  std::string o;
  const auto &t = in.time;
  o += printf_line("session %s: %zu samples, %.2f s\n", in.source.c_str(), in.n_samples,
                   in.duration_s);
  o += printf_line(
      "time: rate %.6g Hz (median step %.6g s), jitter rms %.3g s max %.3g s, %zu gaps > %.1f "
      "periods",
      t.rate_hz, t.median_dt_s, t.jitter_rms_s, t.jitter_max_s, t.n_gaps, kGapPeriods);
  if (t.n_gaps) o += printf_line(" (longest %.4g s, %.4g s lost)", t.longest_gap_s, t.gap_total_s);
  o += "\n";
  for (const auto &g : t.gaps) o += printf_line("  gap after t = %.4f s: %.4g s\n", g.t_s, g.dt_s);
  o += printf_line(
      "noise (per sample, from the %s): acc sd %.4g %.4g %.4g %s, gyro sd %.4g %.4g %.4g %s\n",
      d.noise_from.c_str(), std::sqrt(d.acc_var[0]), std::sqrt(d.acc_var[1]),
      std::sqrt(d.acc_var[2]), in.acc_unit.c_str(), std::sqrt(d.gyr_var[0]),
      std::sqrt(d.gyr_var[1]), std::sqrt(d.gyr_var[2]), in.gyr_unit.c_str());
  o += printf_line(
      "detector: window %zu samples (%.3g s), accelerometer threshold %.3g x noise variance "
      "(chosen), gyro gate %.4g x\n",
      d.window, d.window_s, d.threshold_factor, d.gyr_threshold_factor);
  o += "  candidate  factor  rests  orientations  static_s  score\n";
  for (std::size_t k = 0; k < d.candidates.size(); ++k) {
    const auto &c = d.candidates[k];
    o += printf_line("  %s %8zu %8.3f %6zu %13zu %9.1f  %s%s\n", k == d.chosen ? "*" : " ", k,
                     c.factor, c.n_intervals, c.n_orientations, c.static_s,
                     std::isfinite(c.score) ? text::printf_line("%.3f", c.score).c_str() : "-",
                     c.eligible ? "" : "  (not eligible)");
  }
  if (d.has_initial_rest)
    o += printf_line("initial rest: %.2f s (gyro-bias prior)\n", d.initial_rest_s);
  else
    o += printf_line("initial rest: none (the gyro bias comes from the poses)\n");
  o += printf_line("rests: %zu, %zu distinct orientations (> %.0f deg apart), directions %s\n",
                   in.rests.size(), d.n_orientations, kMinDirectionSepDeg,
                   in.directions_bias_removed ? "bias-removed (coarse ellipsoid)" : "raw");
  o += "   #  t_start_s  length_s   acc_sd (x y z)                gyr_sd (x y z)              "
       "gravity direction\n";
  for (std::size_t k = 0; k < in.rests.size(); ++k) {
    const auto &r = in.rests[k];
    o += printf_line(
        "%4zu %10.2f %9.2f   %9.3g %9.3g %9.3g   %9.3g %9.3g %9.3g   %+.3f %+.3f %+.3f\n", k,
        r.t_start_s, r.length_s, r.acc_sd[0], r.acc_sd[1], r.acc_sd[2], r.gyr_sd[0], r.gyr_sd[1],
        r.gyr_sd[2], r.gravity[0], r.gravity[1], r.gravity[2]);
  }
  o += printf_line("cube directions covered (a rest within %.0f deg): %zu of 26\n", kCoverDeg,
                   in.n_cube_covered);
  for (const char *kind : {"face", "edge", "corner"}) {
    std::string cov, mis;
    for (const auto &c : in.cube) {
      if (c.kind != kind) continue;
      (c.covered ? cov : mis) += " " + c.name;
    }
    o += printf_line("  %-7s covered:%s\n          missing:%s\n", kind,
                     cov.empty() ? " -" : cov.c_str(), mis.empty() ? " -" : mis.c_str());
  }
  o += printf_line("motions: %zu, %.1f s in total\n", in.n_motions, in.motion_s);
  o += printf_line("saturation: gyro %zu samples, accelerometer %zu samples\n", d.n_saturated,
                   d.n_acc_saturated);
  if (in.has_temp)
    o += printf_line("temperature: %.2f .. %.2f degC (span %.2f)\n", in.temp_min_degc,
                     in.temp_max_degc, in.temp_max_degc - in.temp_min_degc);
  else
    o += "temperature: not recorded\n";
  if (!in.findings.empty()) {
    o += "findings:\n";
    for (const auto &f : in.findings) o += "  - " + f + "\n";
  }
  if (in.fit_ok)
    for (const auto &w : in.fit_warnings) o += "fit warning: " + w + "\n";
  o += "verdict: " + in.verdict + "\n";
  o += "guided-capture " + verdict_text(in.target);
  return o;
}

}  // namespace sc::fit
