// strapcal fit — fit the full error model to a session (fit/fit.hpp, docs/fit.md).
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <limits>
#include <regex>

#include "cli/args.hpp"
#include "cli/command.hpp"
#include "cli/session_input.hpp"
#include "fit/evaluate.hpp"
#include "fit/fit.hpp"
#include "io/error.hpp"
#include "io/files.hpp"
#include "io/params_json.hpp"
#include "io/session_csv.hpp"
#include "report/report.hpp"
#include "sc/comp.h"
#include "sc/host_version.hpp"
#include "sc/image.h"

namespace {

using nlohmann::json;

struct Opts {
  std::string session, out, image, truth, serial, report, acc_file, gyr_file;
  sc::cli::SessionInput input;
  std::string temp_order = "auto";
  double g_mps2 = 0, lat_deg = 1000, alt_m = 0;
  double acc_lsb = 0, gyr_lsb = 0;
  double t_ref = std::numeric_limits<double>::quiet_NaN();
  bool quiet = false;
  bool force = false;
  std::string method = "auto";
};

// The simulator (and other tools) write the nominal count weights into a comment line:
//   "# ... raw counts: acc weight <x> m/s^2, gyr weight <y> rad/s per count (nominal)"
// Read them from the leading comment lines if present (a hint only; options win).
void weights_from_comment(const std::string &path, double &wa, double &wg) {
  std::ifstream f(path);
  std::string line;
  const std::regex re(R"(acc weight ([0-9.eE+-]+) m/s\^2, gyr weight ([0-9.eE+-]+) rad/s)");
  for (int n = 0; n < 50 && std::getline(f, line); ++n) {
    if (line.empty() || line[0] != '#') break;
    std::smatch m;
    if (std::regex_search(line, m, re)) {
      wa = std::stod(m[1].str());
      wg = std::stod(m[2].str());
      return;
    }
  }
}

json sigma_or_null(const sc::fit::FitResult &r, const std::string &name) {
  for (const auto &e : r.entries)
    if (e.name == name) return e.fitted ? json(e.sigma) : json(nullptr);
  return json(nullptr);
}

// Uncertainties in the structure of the parameter JSON (null: held at nominal, not fitted).
json uncertainty_json(const sc::fit::FitResult &r) {
  const char *ax[3] = {"x", "y", "z"};
  auto triad = [&](const std::string &pre, const char *unit, bool lower) {
    json j;
    json b = json::array(), m = json::array(), s = json::array();
    for (int i = 0; i < 3; ++i) {
      json bi = json::array(), mi = json::array(), si = json::array();
      for (int k = 0; k < 4; ++k)
        bi.push_back(sigma_or_null(r, pre + ".bias." + ax[i] + ".c" + std::to_string(k)));
      for (int k = 1; k <= 2; ++k)
        si.push_back(sigma_or_null(r, pre + ".scale_tc." + ax[i] + ".s" + std::to_string(k)));
      for (int k = 0; k < 3; ++k)
        mi.push_back(lower && k > i ? json(0.0)
                                    : sigma_or_null(r, pre + ".m." + std::to_string(i) + "." +
                                                           std::to_string(k)));
      b.push_back(bi);
      m.push_back(mi);
      s.push_back(si);
    }
    j[std::string("bias_") + unit] = b;
    j["m"] = m;
    j["scale_tc"] = s;
    return j;
  };
  json u;
  u["note"] =
      "1-sigma, same structure and units as the parameters; null = held at nominal; "
      "upper triangle of the accelerometer M is 0 by the body-frame convention";
  u["accelerometer"] = triad("acc", "mps2", true);
  json g = triad("gyr", "rad_s", false);
  json gs = json::array();
  for (int i = 0; i < 3; ++i) {
    json row = json::array();
    for (int j = 0; j < 3; ++j)
      row.push_back(sigma_or_null(r, "gyr.g_sens." + std::to_string(i) + "." + std::to_string(j)));
    gs.push_back(row);
  }
  g["g_sens_rad_s_per_mps2"] = gs;
  u["gyroscope"] = g;
  return u;
}

double rms(const std::vector<double> &v) {
  double s = 0;
  for (double x : v) s += x * x;
  return v.empty() ? 0 : std::sqrt(s / static_cast<double>(v.size()));
}
double maxabs(const std::vector<double> &v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

struct QuantError {
  double acc_max = 0, acc_rms = 0, gyr_max = 0, gyr_rms = 0;  // vs the double model
  double acc_max_a = 0, gyr_max_a = 0;                        // arithmetic only
  std::size_t n = 0;
};

// Runs the firmware's own fixed-point core (sc_comp_apply) over every sample and compares with
// the double reference of the fitted (unquantised) set, and of the quantised set (arithmetic).
QuantError emulate(const sc::Session &s, const sc_params_t &p, const sc_cal_t &cal) {
  sc_comp_t comp;
  sc::check(sc_comp_init(&comp, &cal, nullptr), "firmware core: sc_comp_init",
            sc::ErrorCode::Rejected);
  sc_params_t pq;
  sc_cal_to_params(&cal, &pq);
  QuantError q;
  double sa = 0, sg = 0;
  for (const auto &x : s.samples) {
    sc_raw_sample_t in;
    for (int i = 0; i < 3; ++i) {
      in.acc_lsb[i] = static_cast<int32_t>(std::lround(x.acc[i]));
      in.gyr_lsb[i] = static_cast<int32_t>(std::lround(x.gyr[i]));
    }
    const double T = s.has_temp ? x.temp_degc : p.t_ref_degc;
    in.temp_degc = static_cast<sc_q16_16_t>(std::lround(T * 65536.0));
    sc_comp_sample_t out;
    sc_comp_apply(&comp, &in, &out);
    const double Tq = in.temp_degc / 65536.0;
    double ra[3], rg[3], qa[3], qg[3];
    const double raw_a[3] = {double(in.acc_lsb[0]), double(in.acc_lsb[1]), double(in.acc_lsb[2])};
    const double raw_g[3] = {double(in.gyr_lsb[0]), double(in.gyr_lsb[1]), double(in.gyr_lsb[2])};
    sc_ref_compensate(&p, raw_a, raw_g, Tq, ra, rg);
    sc_ref_compensate(&pq, raw_a, raw_g, Tq, qa, qg);
    for (int i = 0; i < 3; ++i) {
      const double fa = std::ldexp(static_cast<double>(out.acc_mps2[i]), -SC_Q12_20_FRAC);
      const double fg = std::ldexp(static_cast<double>(out.gyr_rad_s[i]), -SC_Q10_22_FRAC);
      const double ea = fa - ra[i], eg = fg - rg[i];
      q.acc_max = std::max(q.acc_max, std::abs(ea));
      q.gyr_max = std::max(q.gyr_max, std::abs(eg));
      q.acc_max_a = std::max(q.acc_max_a, std::abs(fa - qa[i]));
      q.gyr_max_a = std::max(q.gyr_max_a, std::abs(fg - qg[i]));
      sa += ea * ea;
      sg += eg * eg;
    }
    ++q.n;
  }
  q.acc_rms = std::sqrt(sa / (3.0 * static_cast<double>(q.n)));
  q.gyr_rms = std::sqrt(sg / (3.0 * static_cast<double>(q.n)));
  return q;
}

// Physical arguments, when given, are finite and in range (cli/args.hpp).
void check_args(const CLI::App &cmd, const Opts &o) {
  namespace a = sc::cli;
  if (cmd.count("--g") > 0) a::check_gravity_mps2("--g", o.g_mps2);
  if (cmd.count("--lat") > 0) a::check_latitude_deg("--lat", o.lat_deg);
  if (cmd.count("--alt") > 0) a::check_altitude_m("--alt", o.alt_m);
  if (cmd.count("--acc-lsb") > 0) a::check_positive("--acc-lsb", o.acc_lsb, 1.0, "m/s^2");
  if (cmd.count("--gyr-lsb") > 0) a::check_positive("--gyr-lsb", o.gyr_lsb, 1.0, "rad/s");
  if (cmd.count("--t-ref") > 0) a::check_temperature_degc("--t-ref", o.t_ref);
}

void run(const Opts &o) {
  sc::OutputTransaction outputs;  // all outputs or none (io/files.hpp)
  const auto t_start = std::chrono::steady_clock::now();
  sc::Session s;
  std::vector<std::string> inputs;
  if (!o.acc_file.empty() || !o.gyr_file.empty()) {
    if (o.acc_file.empty() || o.gyr_file.empty())
      throw sc::Error("--acc and --gyr go together (the imu_tk two-file format)");
    if (!o.session.empty()) throw sc::Error("give either SESSION.csv or --acc/--gyr, not both");
    s = sc::read_imutk(o.acc_file, o.gyr_file);
    inputs = {o.acc_file, o.gyr_file};
  } else {
    if (o.session.empty()) throw sc::Error("no input: give SESSION.csv or --acc FILE --gyr FILE");
    std::string summary;
    s = sc::cli::load_session(o.session, o.input, &summary);
    if (!o.quiet) std::fputs(summary.c_str(), stdout);
    inputs = {o.session};
  }

  sc::fit::FitOptions fo;
  fo.serial = o.serial;
  fo.force = o.force;
  fo.method = o.method == "faces"    ? sc::fit::FitMethod::Faces
              : o.method == "scalar" ? sc::fit::FitMethod::Scalar
                                     : sc::fit::FitMethod::Auto;
  if (o.g_mps2 != 0) {
    if (!(o.g_mps2 > 9.7 && o.g_mps2 < 9.9))
      throw sc::Error("--g " + std::to_string(o.g_mps2) + " is not a local gravity on Earth");
    fo.g_mps2 = o.g_mps2;
  }
  if (o.lat_deg != 1000) {
    if (!(std::abs(o.lat_deg) <= 90)) throw sc::Error("--lat must be within -90..90 degrees");
    fo.has_lat = true;
    fo.lat_deg = o.lat_deg;
    fo.alt_m = o.alt_m;
  }
  if (o.temp_order == "auto") {
    fo.temp_order = -1;
  } else if (o.temp_order.size() == 1 && o.temp_order[0] >= '0' && o.temp_order[0] <= '3') {
    fo.temp_order = o.temp_order[0] - '0';
  } else {
    throw sc::Error("--temp-order must be 0, 1, 2, 3 or auto (got \"" + o.temp_order + "\")");
  }

  sc::ParamsFile truth;
  const bool has_truth = !o.truth.empty();
  if (has_truth) truth = sc::load_params_file(o.truth);
  fo.t_ref_degc = o.t_ref;
  if (has_truth && !std::isfinite(fo.t_ref_degc)) {
    // Coefficients compare with the truth's only about the same reference temperature.
    fo.t_ref_degc = truth.params.t_ref_degc;
    if (!o.quiet) std::printf("T_ref %.2f degC from --truth\n", fo.t_ref_degc);
  }
  fo.acc_lsb_mps2 = o.acc_lsb;
  fo.gyr_lsb_rad_s = o.gyr_lsb;
  std::string weight_source = "options";
  if (s.acc_unit == sc::AccUnit::Lsb || s.gyr_unit == sc::GyrUnit::Lsb) {
    double wa = 0, wg = 0;
    if (has_truth) {
      wa = truth.params.acc.lsb_weight;
      wg = truth.params.gyr.lsb_weight;
      weight_source = "--truth";
    } else if (!o.session.empty()) {
      weights_from_comment(o.session, wa, wg);
      weight_source = "the session's comment";
    }
    if (fo.acc_lsb_mps2 == 0 && wa > 0) fo.acc_lsb_mps2 = wa;
    if (fo.gyr_lsb_rad_s == 0 && wg > 0) fo.gyr_lsb_rad_s = wg;
    if (wa > 0 && !o.quiet)
      std::printf("count weights from %s: acc %.9g m/s^2, gyr %.9g rad/s\n", weight_source.c_str(),
                  fo.acc_lsb_mps2, fo.gyr_lsb_rad_s);
  }
  const bool tty = isatty(STDERR_FILENO) && !o.quiet;
  if (tty)
    fo.progress = [](double f, const char *stage) {
      std::fprintf(stderr, "\r\033[K[%3.0f%%] %s", 100.0 * f, stage);
      if (f >= 1.0) std::fprintf(stderr, "\r\033[K");
      std::fflush(stderr);
    };

  sc::fit::FitResult r = sc::fit::fit_session(s, fo);
  r.params.cal_id = static_cast<std::uint32_t>(std::time(nullptr));
  const double fit_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();

  // ---- print
  std::vector<double> gb, ga, db, da;
  for (const auto &p : r.poses) {
    gb.push_back(p.g_err_before_mps2);
    ga.push_back(p.g_err_after_mps2);
  }
  for (const auto &m : r.motions)
    if (m.used) {
      db.push_back(m.dir_err_before_deg);
      da.push_back(m.dir_err_after_deg);
    }
  if (!o.quiet) {
    std::printf("session %s: %zu samples at %.1f Hz, temperature %.2f..%.2f degC\n",
                s.source.c_str(), r.n_samples, r.rate_hz, r.session_t_min_degc,
                r.session_t_max_degc);
    std::printf("method: %s\n", r.method == "faces" ? "six-face protocol (--method faces)"
                                                    : "scalar, multi-position (--method scalar)");
    std::printf(
        "static detection: window %.3f s, threshold %.2f x the initial rest's variance "
        "(acc noise %.3g m/s^2, gyro noise %.3g rad/s per sample, rms of axes)\n",
        r.window_s, r.threshold_factor,
        std::sqrt((r.acc_noise_mps2[0] * r.acc_noise_mps2[0] +
                   r.acc_noise_mps2[1] * r.acc_noise_mps2[1] +
                   r.acc_noise_mps2[2] * r.acc_noise_mps2[2]) /
                  3),
        std::sqrt((r.gyr_noise_rad_s[0] * r.gyr_noise_rad_s[0] +
                   r.gyr_noise_rad_s[1] * r.gyr_noise_rad_s[1] +
                   r.gyr_noise_rad_s[2] * r.gyr_noise_rad_s[2]) /
                  3));
    std::printf("  %zu static poses, %zu motions (%zu used); gravity %.6f m/s^2\n", r.poses.size(),
                r.motions.size(), da.size(), r.g_mps2);
    std::printf("temperature orders: acc bias %d scale %d, gyro bias %d scale %d\n",
                r.acc_bias_order, r.acc_scale_order, r.gyr_bias_order, r.gyr_scale_order);
    for (const auto &st : r.stages)
      std::printf(
          "stage %-18s residuals %5zu params %3zu chi2/dof %.3f condition %.3g rank %d\n"
          "  optimiser: %s\n",
          st.name.c_str(), st.n_residuals, st.n_params, st.chi2_dof, st.condition, st.rank,
          st.optimiser.c_str());
    std::printf("\npose  t_start_s  temp_degc  |a|-g before m/s^2  after m/s^2\n");
    for (std::size_t k = 0; k < r.poses.size(); ++k)
      std::printf("%4zu %10.2f %10.2f %19.6f %12.6f\n", k, r.poses[k].t_start_s,
                  r.poses[k].temp_degc, r.poses[k].g_err_before_mps2, r.poses[k].g_err_after_mps2);
    std::printf("\nmotion from->to  duration_s  direction error before deg  after deg\n");
    for (std::size_t k = 0; k < r.motions.size(); ++k) {
      const auto &m = r.motions[k];
      std::printf("%6zu %4d->%-4d %10.2f %27.4f %10.4f%s\n", k, m.from_pose, m.to_pose,
                  m.duration_s, m.dir_err_before_deg, m.dir_err_after_deg,
                  m.used ? "" : "  (excluded: saturated)");
    }
    std::printf("\nparameter                 value            1-sigma     unit\n");
    for (const auto &e : r.entries) {
      if (e.fitted)
        std::printf("%-22s %16.9g %12.3g  %s\n", e.name.c_str(), e.value, e.sigma, e.unit.c_str());
      else
        std::printf("%-22s %16.9g %12s  %s\n", e.name.c_str(), e.value, "held", e.unit.c_str());
    }
    for (const auto &w : r.warnings) std::printf("warning: %s\n", w.c_str());
  }
  std::printf("gravity magnitude error rms: before %.4g m/s^2, after %.4g m/s^2 (%.0fx)\n", rms(gb),
              rms(ga), rms(ga) > 0 ? rms(gb) / rms(ga) : 0.0);
  std::printf(
      "gravity direction error rms after motions: before %.4g deg, after %.4g deg "
      "(%.0fx)\n",
      rms(db), rms(da), rms(da) > 0 ? rms(db) / rms(da) : 0.0);

  const double dph = 180.0 / M_PI * 3600.0;
  std::printf(
      "gyro rate at rest after calibration: rms %.4g deg/h, max %.4g deg/h (Earth rate and rest "
      "noise allow %.4g deg/h)\n",
      r.rest_rate_rms_rad_s * dph, r.rest_rate_max_rad_s * dph, r.rest_rate_allowance_rad_s * dph);

  // ---- truth comparison
  json truth_json;
  if (has_truth) {
    double s2 = 0;
    int n = 0;
    std::printf("\nparameter               error/sigma   (error = fit - truth)\n");
    for (const auto &e : r.entries) {
      if (!e.fitted) continue;
      const double tv = e.id.in(truth.params);
      const double z = (e.value - tv) / e.sigma;
      s2 += z * z;
      ++n;
      truth_json[e.name] = z;
      std::printf("%-22s %10.2f\n", e.name.c_str(), z);
    }
    if (n > 0) std::printf("rms error/sigma over %d parameters: %.3f\n", n, std::sqrt(s2 / n));
    if (std::abs(truth.params.t_ref_degc - r.params.t_ref_degc) > 1e-9)
      std::printf(
          "note: truth T_ref %.2f degC, fit T_ref %.2f degC: temperature terms compare "
          "only when the references agree\n",
          truth.params.t_ref_degc, r.params.t_ref_degc);
  }

  // ---- JSON
  sc::ParamsFile f;
  f.params = r.params;
  json prov;
  json hashes = json::array();
  for (const auto &in : inputs)
    hashes.push_back({{"file", in}, {"sha256", sc::sha256_file_hex(in)}});
  prov["inputs"] = hashes;
  prov["tool"] = std::string("strapcal ") + sc::kToolVersion;
  prov["serial"] = o.serial;
  prov["fit_unix_time"] = r.params.cal_id;
  prov["session_temperature_degc"] = {{"min", r.session_t_min_degc}, {"max", r.session_t_max_degc}};
  prov["calibrated_range_degc"] = {{"t_min", r.params.t_min_degc},
                                   {"t_max", r.params.t_max_degc},
                                   {"t_ref", r.params.t_ref_degc}};
  prov["gravity_mps2"] = r.g_mps2;
  if (fo.has_lat) {
    prov["latitude_deg"] = fo.lat_deg;
    prov["altitude_m"] = fo.alt_m;
  }
  f.extra["provenance"] = prov;
  f.extra["uncertainty"] = uncertainty_json(r);
  json fit;
  fit["method"] = r.method;
  fit["samples"] = r.n_samples;
  fit["rate_hz"] = r.rate_hz;
  fit["static_window_s"] = r.window_s;
  fit["static_threshold_factor"] = r.threshold_factor;
  fit["poses"] = r.poses.size();
  fit["motions"] = r.motions.size();
  fit["motions_used"] = da.size();
  fit["temperature_order"] = {{"acc_bias", r.acc_bias_order},
                              {"acc_scale", r.acc_scale_order},
                              {"gyr_bias", r.gyr_bias_order},
                              {"gyr_scale", r.gyr_scale_order}};
  json stages = json::array();
  for (const auto &st : r.stages)
    stages.push_back({{"name", st.name},
                      {"residuals", st.n_residuals},
                      {"params", st.n_params},
                      {"chi2", st.chi2},
                      {"chi2_dof", st.chi2_dof},
                      {"condition", st.condition},
                      {"rank", st.rank},
                      {"optimiser", st.optimiser}});
  fit["stages"] = stages;
  fit["residuals"] = {{"gravity_magnitude_rms_before_mps2", rms(gb)},
                      {"gravity_magnitude_rms_after_mps2", rms(ga)},
                      {"gravity_magnitude_max_after_mps2", maxabs(ga)},
                      {"gravity_direction_rms_before_deg", rms(db)},
                      {"gravity_direction_rms_after_deg", rms(da)},
                      {"gravity_direction_max_after_deg", maxabs(da)},
                      {"rest_rate_rms_after_dph", r.rest_rate_rms_rad_s * dph},
                      {"rest_rate_max_after_dph", r.rest_rate_max_rad_s * dph},
                      {"rest_rate_allowance_dph", r.rest_rate_allowance_rad_s * dph}};
  json poses = json::array();
  for (const auto &p : r.poses)
    poses.push_back({p.t_start_s, p.t_end_s, p.temp_degc, p.g_err_after_mps2});
  fit["pose_g_err_mps2"] = {{"columns", {"t_start_s", "t_end_s", "temp_degc", "g_err"}},
                            {"rows", poses}};
  json mots = json::array();
  for (const auto &m : r.motions) mots.push_back({m.from_pose, m.to_pose, m.dir_err_after_deg});
  fit["motion_dir_err_deg"] = {{"columns", {"from", "to", "dir_err"}}, {"rows", mots}};
  fit["seconds"] = fit_s;
  if (has_truth) fit["truth_error_over_sigma"] = truth_json;
  f.extra["fit"] = fit;
  f.extra["warnings"] = r.warnings;

  // ---- image
  if (!o.image.empty()) {
    sc_cal_t cal;
    sc::check(sc_cal_from_params(&r.params, &cal),
              "cannot quantise the fitted set to the firmware formats", sc::ErrorCode::Rejected);
    std::uint8_t buf[SC_IMAGE_SIZE];
    std::size_t len = 0;
    sc::check(sc_image_encode(&cal, buf, sizeof buf, &len), "image encode",
              sc::ErrorCode::Internal);
    if (s.acc_unit != sc::AccUnit::Lsb || s.gyr_unit != sc::GyrUnit::Lsb)
      throw sc::Error(
          "--image needs a session in raw counts (lsb columns): the firmware "
          "compensates counts");
    sc::write_file_atomic(o.image, buf, len);
    const QuantError q = emulate(s, r.params, cal);
    std::printf(
        "\nwrote %s (%zu bytes); firmware core (sc_comp_apply) over %zu samples vs the "
        "double model:\n  acc max %.3g m/s^2 (%.3g ug) rms %.3g m/s^2; gyro max %.3g "
        "rad/s (%.3g deg/h) rms %.3g rad/s\n  (fixed-point arithmetic alone, vs the "
        "quantised set in double: acc max %.3g m/s^2, gyro max %.3g rad/s)\n",
        o.image.c_str(), len, q.n, q.acc_max, q.acc_max / 9.80665e-6, q.acc_rms, q.gyr_max,
        q.gyr_max * 180 / M_PI * 3600, q.gyr_rms, q.acc_max_a, q.gyr_max_a);
    f.extra["fit"]["quantisation_error"] = {{"acc_max_mps2", q.acc_max},
                                            {"acc_rms_mps2", q.acc_rms},
                                            {"gyr_max_rad_s", q.gyr_max},
                                            {"gyr_rms_rad_s", q.gyr_rms}};
  }
  sc::save_params_file(o.out, f);
  std::printf("wrote %s\n", o.out.c_str());

  // ---- report
  if (!o.report.empty()) {
    sc::report::ReportInput ri;
    ri.serial = o.serial;
    ri.session_source = s.source;
    ri.summary = {{"samples", std::to_string(r.n_samples)},
                  {"poses / motions",
                   std::to_string(r.poses.size()) + " / " + std::to_string(r.motions.size())},
                  {"gravity magnitude rms before / after (m/s^2)",
                   std::to_string(rms(gb)) + " / " + std::to_string(rms(ga))},
                  {"gravity direction rms before / after (deg)",
                   std::to_string(rms(db)) + " / " + std::to_string(rms(da))},
                  {"gyro rate at rest after, rms / max / allowance (deg/h)",
                   std::to_string(r.rest_rate_rms_rad_s * dph) + " / " +
                       std::to_string(r.rest_rate_max_rad_s * dph) + " / " +
                       std::to_string(r.rest_rate_allowance_rad_s * dph)},
                  {"static threshold (x rest variance)", std::to_string(r.threshold_factor)}};
    for (const auto &st : r.stages)
      ri.summary.push_back({"stage " + st.name, "chi2/dof " + std::to_string(st.chi2_dof) +
                                                    ", condition " + std::to_string(st.condition) +
                                                    ", " + st.optimiser});
    for (std::size_t k = 0; k < r.poses.size(); ++k) {
      sc::report::StaticPose sp;
      sp.index = static_cast<int>(k);
      sp.t_start_s = r.poses[k].t_start_s;
      sp.t_end_s = r.poses[k].t_end_s;
      sp.temp_degc = r.poses[k].temp_degc;
      sp.g_err_before_mps2 = r.poses[k].g_err_before_mps2;
      sp.g_err_after_mps2 = r.poses[k].g_err_after_mps2;
      ri.poses.push_back(sp);
    }
    for (std::size_t k = 0; k < r.motions.size(); ++k) {
      sc::report::Motion m;
      m.index = static_cast<int>(k);
      m.from_pose = r.motions[k].from_pose;
      m.to_pose = r.motions[k].to_pose;
      m.dir_err_before_deg = r.motions[k].dir_err_before_deg;
      m.dir_err_after_deg = r.motions[k].dir_err_after_deg;
      ri.motions.push_back(m);
    }
    // Temperature dependence of the biases: fitted polynomials (points: the poses' |a|-g is
    // not per axis, so only the curves are drawn).
    for (int tri = 0; tri < 2; ++tri) {
      sc::report::TempDependence td;
      td.title = tri == 0 ? "accelerometer bias" : "gyroscope bias";
      td.unit = tri == 0 ? "m/s^2" : "rad/s";
      td.t_ref_degc = r.params.t_ref_degc;
      td.t_min_degc = r.params.t_min_degc;
      td.t_max_degc = r.params.t_max_degc;
      for (int i = 0; i < 3; ++i) {
        const double *c = tri == 0 ? r.params.acc.bias[i] : r.params.gyr.bias[i];
        td.axes[static_cast<std::size_t>(i)].coeffs = {c[0], c[1], c[2], c[3]};
      }
      ri.temperature.push_back(td);
    }
    for (const auto &e : r.entries)
      ri.params.push_back({e.name, e.value, e.fitted ? e.sigma : -1.0, e.unit});
    ri.warnings = r.warnings;
    sc::report::write_report(o.report, ri);
    std::printf("wrote %s\n", o.report.c_str());
  }
  outputs.commit();
}

const sc::cli::Registrar reg{
    "fit", [](CLI::App &app) {
      static Opts o;
      auto *cmd = app.add_subcommand(
          "fit", "Fit the full error model (with uncertainties) to a recorded session");
      cmd->add_option("session", o.session,
                      "session CSV (docs/formats.md), or a recording read with the session "
                      "input options")
          ->check(CLI::ExistingFile);
      sc::cli::add_session_input_options(cmd, o.input);
      cmd->add_option("-o,--out", o.out, "parameter set to write (JSON)")->required();
      cmd->add_option("--image", o.image,
                      "also write the binary image and emulate the firmware's fixed-point core");
      cmd->add_option("--g", o.g_mps2, "local gravity, m/s^2");
      cmd->add_option("--lat", o.lat_deg,
                      "latitude, deg (Earth rate; normal gravity unless --g is given)");
      cmd->add_option("--alt", o.alt_m, "height, m (normal gravity with --lat)");
      cmd->add_option("--temp-order", o.temp_order,
                      "temperature polynomial order of the biases: 0..3 or auto (held-out error, "
                      "within what the poses support)")
          ->capture_default_str();
      cmd->add_option("--truth", o.truth, "truth parameters (JSON): print error / sigma")
          ->check(CLI::ExistingFile);
      cmd->add_option("--t-ref", o.t_ref,
                      "reference temperature of the polynomials, degC (default: the midpoint "
                      "of the session's range; with --truth: the truth's)");
      cmd->add_option("--serial", o.serial, "sensor serial number (<= 16 ASCII characters)");
      cmd->add_option("--report", o.report, "write an HTML report");
      cmd->add_option("--acc", o.acc_file, "imu_tk accelerometer file (t x y z, counts)")
          ->check(CLI::ExistingFile);
      cmd->add_option("--gyr", o.gyr_file, "imu_tk gyroscope file (t x y z, counts)")
          ->check(CLI::ExistingFile);
      cmd->add_option("--acc-lsb", o.acc_lsb, "accelerometer count weight, m/s^2 (nominal)");
      cmd->add_option("--gyr-lsb", o.gyr_lsb, "gyro count weight, rad/s (nominal)");
      cmd->add_flag("-q,--quiet", o.quiet, "print only the summary lines");
      cmd->add_option("--method", o.method,
                      "scalar (multi-position), faces (six faces and three full turns) or auto "
                      "(scalar; faces when the session follows that protocol and the scalar "
                      "method cannot fit it)")
          ->check(CLI::IsMember({"auto", "scalar", "faces"}))
          ->capture_default_str();
      cmd->add_flag("--force", o.force,
                    "write the result even when a check fails (a stage far from its noise "
                    "model, worse than uncalibrated on held-out poses, an unsupported forced "
                    "order); each failure becomes a warning");
      cmd->callback([cmd] {
        check_args(*cmd, o);
        run(o);
      });
    }};

}  // namespace
