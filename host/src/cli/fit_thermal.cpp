// strapcal fit --thermal (cli/fit_thermal.hpp).
#include "cli/fit_thermal.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "io/constants.hpp"
#include "fit/thermal_output.hpp"
#include "io/error.hpp"
#include "io/files.hpp"
#include "io/session_csv.hpp"
#include "report/report.hpp"

namespace sc::cli {

void add_thermal_options(CLI::App *cmd, ThermalArgs &a) {
  cmd->add_option("--thermal", a.files,
                  "a single-orientation temperature ramp (repeatable): the ramps give the bias "
                  "temperature terms, the session the matrices and the biases at T_ref; alone "
                  "(no session), the bias change with temperature relative to the ramp's start")
      ->check(CLI::ExistingPath);
  cmd->add_option("--legs", a.legs,
                  "the ramps' legs the temperature curve is fitted to (heating and cooling "
                  "are always compared)")
      ->check(CLI::IsMember({"both", "heating", "cooling"}))
      ->capture_default_str();
  cmd->add_option("--thermal-lag", a.lag,
                  "first-order lag of the bias behind the temperature reading: auto (estimated, "
                  "applied when it lowers the held-out error) or off")
      ->check(CLI::IsMember({"auto", "off"}))
      ->capture_default_str();
  cmd->add_option("--thermal-bin", a.bin_degc,
                  "temperature bin of the ramp fit, degC (every bin weighs the same)")
      ->check(CLI::Range(0.05, 20.0))
      ->capture_default_str();
}

ThermalRun fit_thermal_ramps(const ThermalArgs &a, const SessionInput &in, double t_ref,
                             bool quiet) {
  ThermalRun run;
  for (const std::string &path : a.files) {
    std::string summary;
    run.ramps.push_back(load_session(path, in, &summary));
    if (!quiet) std::fputs(summary.c_str(), stdout);
  }
  fit::ThermalOptions to;
  to.t_ref_degc = t_ref;
  to.legs = a.legs == "heating"   ? fit::ThermalLegs::Heating
            : a.legs == "cooling" ? fit::ThermalLegs::Cooling
                                  : fit::ThermalLegs::Both;
  to.lag = a.lag == "off" ? 0 : -1;
  to.bin_degc = a.bin_degc;
  std::vector<const Session *> ptrs;
  for (const Session &s : run.ramps) ptrs.push_back(&s);
  run.fit = fit::fit_thermal(ptrs, to);
  return run;
}

double joint_t_ref(const Session &poses, double t_ref_opt) {
  if (std::isfinite(t_ref_opt)) return t_ref_opt;
  if (!poses.has_temp || poses.samples.empty())
    throw Error("--thermal needs a multi-position session with a temperature column");
  double mn = std::numeric_limits<double>::infinity(), mx = -mn;
  for (const Sample &x : poses.samples) {
    mn = std::min(mn, x.temp_degc);
    mx = std::max(mx, x.temp_degc);
  }
  return std::round(0.5 * (mn + mx) * 10.0) / 10.0;
}

void merge_thermal(fit::FitResult &r, fit::ThermalFit &tf) {
  sc_params_t &p = r.params;
  const double w[2] = {p.acc.lsb_weight, p.gyr.lsb_weight};
  for (int c = 0; c < 6; ++c) tf.axis[c].weight = w[c / 3];
  p.t_min_degc = std::min(p.t_min_degc, tf.t_min_degc);
  p.t_max_degc = std::max(p.t_max_degc, tf.t_max_degc);
  r.acc_bias_order = tf.acc_order;
  r.gyr_bias_order = tf.gyr_order;
  for (int c = 0; c < 6; ++c) {
    const fit::ThermalAxis &ax = tf.axis[c];
    const int i = c % 3;
    for (int q = 1; q <= 3; ++q) {
      const double v = ax.coef[q] * w[c / 3];
      (c < 3 ? p.acc.bias : p.gyr.bias)[i][q] = v;
      const std::string name =
          std::string(c < 3 ? "acc" : "gyr") + ".bias." + "xyz"[i] + ".c" + std::to_string(q);
      for (auto &e : r.entries)
        if (e.name == name) {
          e.value = v;
          e.fitted = q <= ax.order;
          e.sigma = q <= ax.order ? std::sqrt(ax.cov[q][q]) * w[c / 3] : 0.0;
        }
    }
  }
  // Their covariance: one block per axis (the axes are fitted separately); the session's
  // stages keep theirs, whose bias temperature terms were not fitted there.
  for (int c = 0; c < 6; ++c) {
    const fit::ThermalAxis &ax = tf.axis[c];
    if (ax.order < 1) continue;
    fit::CovarianceBlock b;
    b.kind = fit::FitStage::Thermal;
    b.stage = "thermal ramps " + ax.name;
    for (int q = 1; q <= ax.order; ++q)
      b.names.push_back(std::string(c < 3 ? "acc" : "gyr") + ".bias." + "xyz"[c % 3] + ".c" +
                        std::to_string(q));
    for (int q = 1; q <= ax.order; ++q)
      for (int k = 1; k <= ax.order; ++k) b.cov.push_back(ax.cov[q][k] * w[c / 3] * w[c / 3]);
    r.covariance.push_back(std::move(b));
  }
  // The multi-position fit's "held" notes on the bias temperature terms no longer hold.
  r.warnings.erase(std::remove_if(r.warnings.begin(), r.warnings.end(),
                                  [](const std::string &w_text) {
                                    return w_text.rfind("accelerometer bias temperature terms",
                                                        0) == 0 ||
                                           w_text.rfind("gyro bias temperature terms", 0) == 0;
                                  }),
                   r.warnings.end());
  r.warnings.push_back(
      "bias temperature terms from the thermal ramps (acc order " + std::to_string(tf.acc_order) +
      ", gyro order " + std::to_string(tf.gyr_order) +
      "); scale-factor temperature terms held at 0: one orientation cannot tell them from the "
      "bias (on the axis along gravity the ramp's curve holds both)");
  for (const std::string &w_text : fit::thermal_warnings(tf))
    r.warnings.push_back("thermal: " + w_text);
}

nlohmann::json check_ramps(const ThermalRun &run, const sc_params_t &before,
                           const sc_params_t &after, double g_mps2, bool quiet) {
  nlohmann::json out = nlohmann::json::array();
  if (!quiet) std::printf("check on the ramps (1 degC bins):\n");
  for (const Session &s : run.ramps) {
    const fit::RampCheck b = fit::check_on_ramp(s, before, g_mps2);
    const fit::RampCheck a = fit::check_on_ramp(s, after, g_mps2);
    if (!quiet)
      std::printf(
          "  %s: |a|-g rms %.4g -> %.4g m/s^2; gyro change over temperature rms %.4g -> %.4g "
          "deg/h (without -> with the ramps' terms)\n",
          s.source.c_str(), b.acc_g_rms_mps2, a.acc_g_rms_mps2,
          b.gyr_spread_rms_rad_s * 180 / kPi * 3600, a.gyr_spread_rms_rad_s * 180 / kPi * 3600);
    out.push_back({{"source", s.source},
                   {"bins", a.bins},
                   {"acc_g_rms_mps2", {{"without", b.acc_g_rms_mps2}, {"with", a.acc_g_rms_mps2}}},
                   {"gyr_spread_rms_rad_s",
                    {{"without", b.gyr_spread_rms_rad_s}, {"with", a.gyr_spread_rms_rad_s}}}});
  }
  return out;
}

void run_ramp_only(const ThermalArgs &a, const SessionInput &in, const std::string &out,
                   const std::string &report, double t_ref, double acc_lsb, double gyr_lsb,
                   bool quiet) {
  OutputTransaction outputs;
  ThermalRun run = fit_thermal_ramps(a, in, t_ref, quiet);
  fit::ThermalFit &tf = run.fit;
  const double wa = tf.acc_unit == AccUnit::Lsb ? acc_lsb : acc_unit_to_mps2(tf.acc_unit);
  const double wg = tf.gyr_unit == GyrUnit::Lsb ? gyr_lsb : gyr_unit_to_rad_s(tf.gyr_unit);
  for (int c = 0; c < 6; ++c) tf.axis[c].weight = c < 3 ? wa : wg;
  std::fputs(fit::thermal_summary(tf).c_str(), stdout);
  std::printf(
      "a ramp alone gives the change of the biases with temperature, relative to %.2f degC; "
      "no parameter set: fit a multi-position session with --thermal for a calibration\n",
      tf.t_ref_degc);
  write_file_atomic(out, fit::thermal_json(tf).dump(2) + "\n");
  std::printf("wrote %s\n", out.c_str());
  if (!report.empty()) {
    report::ReportInput ri;
    ri.title = "strapcal thermal ramp report";
    for (const Session &s : run.ramps)
      ri.session_source += (ri.session_source.empty() ? "" : ", ") + s.source;
    ri.warnings = fit::thermal_warnings(tf);
    ri.thermal = fit::thermal_report(tf);
    report::write_report(report, ri);
    std::printf("wrote %s\n", report.c_str());
  }
  outputs.commit();
}

}  // namespace sc::cli
