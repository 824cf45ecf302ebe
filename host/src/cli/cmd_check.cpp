// strapcal check — apply a calibration to another session and print the residuals before
// (nominal count weights only) and after (the full model). fit/evaluate.hpp.
#include <cmath>
#include <cstdio>
#include <string>

#include "io/constants.hpp"
#include "cli/args.hpp"
#include "cli/command.hpp"
#include "cli/db_record.hpp"
#include "cli/session_input.hpp"
#include "fit/detect.hpp"
#include "fit/evaluate.hpp"
#include "fit/fit.hpp"
#include "fit/table.hpp"
#include "io/error.hpp"
#include "io/params_json.hpp"
#include "io/session_csv.hpp"

namespace {

struct Opts {
  std::string params, session, acc_file, gyr_file;
  sc::cli::SessionInput input;
  double g_mps2 = 0, lat_deg = 1000, alt_m = 0;
  sc::cli::DbOptions db;
};

void run(const Opts &o) {
  const sc::ParamsFile pf = sc::load_params_file(o.params);
  sc::Session s;
  if (!o.acc_file.empty() || !o.gyr_file.empty()) {
    if (o.acc_file.empty() || o.gyr_file.empty())
      throw sc::Error("--acc and --gyr go together (the imu_tk two-file format)");
    std::string summary;
    s = sc::cli::load_imutk(o.acc_file, o.gyr_file, o.input, &summary);
    std::fputs(summary.c_str(), stdout);
  } else {
    if (o.session.empty()) throw sc::Error("no session: give SESSION.csv or --acc/--gyr");
    std::string summary;
    s = sc::cli::load_session(o.session, o.input, &summary);
    std::fputs(summary.c_str(), stdout);
  }
  double g = sc::fit::kStandardGravity_mps2;
  std::string g_from = "standard gravity: pass --g or --lat/--alt to validate with the true one";
  if (o.g_mps2 > 0) {
    g = o.g_mps2;
    g_from = "--g";
  } else if (o.lat_deg != 1000) {
    g = sc::fit::normal_gravity_mps2(o.lat_deg, o.alt_m);
    g_from = "normal gravity at --lat/--alt";
  } else if (pf.extra.contains("provenance") && pf.extra["provenance"].contains("gravity_mps2")) {
    g = pf.extra["provenance"]["gravity_mps2"].get<double>();
    g_from =
        "the fit's own gravity (from the parameter file): a gravity error of the fit cancels "
        "here; pass --g or --lat/--alt to validate with the true one";
  }
  std::printf("gravity %.6f m/s^2: %s\n", g, g_from.c_str());
  sc::fit::DetectOptions dopt;
  dopt.require_initial_rest = false;  // the poses alone carry what check compares
  const sc::fit::Detection det = sc::fit::detect_static(s, dopt);
  const sc_params_t after = sc::fit::params_for_session(pf.params, s);
  sc_params_t before;
  sc_params_identity(&before, after.acc.lsb_weight, after.gyr.lsb_weight);
  before.t_ref_degc = after.t_ref_degc;
  before.t_min_degc = -1e9;
  before.t_max_degc = 1e9;
  const auto eb = sc::fit::evaluate(s, det, before, g);
  const auto ea = sc::fit::evaluate(s, det, after, g);
  if (sc::fit::has_table_log(s)) {
    // A rate-table session: the gyro against the table's known rates (fit/table.hpp).
    const sc::fit::TableCheck tb = sc::fit::check_rate_table(s, before);
    const sc::fit::TableCheck ta = sc::fit::check_rate_table(s, after);
    std::printf(
        "rate table: %d +- rate pairs; gyro scale error rms %.4g ppm before, %.4g ppm after "
        "(max %.4g); cross-axis rate rms %.4g mrad before, %.4g mrad after (max %.4g)\n",
        ta.pairs, tb.scale_rms_ppm, ta.scale_rms_ppm, ta.scale_max_ppm, tb.cross_rms_mrad,
        ta.cross_rms_mrad, ta.cross_max_mrad);
    std::printf(
        "rate table: the static poses below include the table's constant-rate spins (the "
        "variance detector sees them as rests): read the gyro from the line above, not from "
        "the rest rates\n");
  }
  std::printf("session %s: %zu samples, %zu static poses, %zu motions; gravity %.6f m/s^2\n",
              s.source.c_str(), s.samples.size(), ea.poses.size(), ea.motions.size(), g);
  std::printf(
      "\npose  t_start_s  temp_degc  |a|-g before m/s^2  after m/s^2  rest rate after "
      "deg/h\n");
  for (std::size_t k = 0; k < ea.poses.size(); ++k)
    std::printf("%4zu %10.2f %10.2f %19.6f %12.6f %12.2f\n", k, ea.poses[k].t_start_s,
                ea.poses[k].temp_degc, eb.poses[k].g_err_after_mps2, ea.poses[k].g_err_after_mps2,
                ea.rest_rate_rad_s[k] * 180 / sc::kPi * 3600);
  std::printf("\nmotion from->to  direction error before deg  after deg\n");
  for (std::size_t k = 0; k < ea.motions.size(); ++k)
    std::printf("%6zu %4d->%-4d %26.4f %10.4f%s\n", k, ea.motions[k].from_pose,
                ea.motions[k].to_pose, eb.motions[k].dir_err_after_deg,
                ea.motions[k].dir_err_after_deg, ea.motions[k].used ? "" : "  (saturated)");
  const double dph = 180 / sc::kPi * 3600;
  std::printf("\n                                 before        after\n");
  std::printf("gravity magnitude rms, m/s^2   %10.4g   %10.4g\n", eb.g_rms_mps2, ea.g_rms_mps2);
  std::printf("gravity magnitude max, m/s^2   %10.4g   %10.4g\n", eb.g_max_mps2, ea.g_max_mps2);
  std::printf("gravity direction rms, deg     %10.4g   %10.4g\n", eb.dir_rms_deg, ea.dir_rms_deg);
  std::printf("gravity direction max, deg     %10.4g   %10.4g\n", eb.dir_max_deg, ea.dir_max_deg);
  std::printf(
      "gyro rate at rest rms, deg/h   %10.4g   %10.4g   (includes the Earth rate, "
      "<= 15.04 deg/h)\n",
      eb.rest_rate_rms_rad_s * dph, ea.rest_rate_rms_rad_s * dph);
  std::printf("gyro rate at rest max, deg/h   %10.4g   %10.4g\n", eb.rest_rate_max_rad_s * dph,
              ea.rest_rate_max_rad_s * dph);
  // What the nonlinear terms are worth on this session: the same set without K2 and G2 (what a
  // calibration without them, or an export that cannot carry them, leaves).
  {
    bool nl = false;
    sc_params_t lin = after;
    for (int i = 0; i < 3; ++i) {
      nl = nl || lin.acc_k2_s2_per_m[i] != 0;
      lin.acc_k2_s2_per_m[i] = 0;
      for (int k = 0; k < SC_GSENS2_TERMS; ++k) {
        nl = nl || lin.g_sens2_rad_s_per_mps2sq[i][k] != 0;
        lin.g_sens2_rad_s_per_mps2sq[i][k] = 0;
      }
    }
    if (nl) {
      const auto el = sc::fit::evaluate(s, det, lin, g);
      std::printf(
          "without K2 and G2: gravity magnitude rms %.4g m/s^2, max %.4g m/s^2; gyro at "
          "rest rms %.4g deg/h (with them: %.4g, %.4g, %.4g)\n",
          el.g_rms_mps2, el.g_max_mps2, el.rest_rate_rms_rad_s * dph, ea.g_rms_mps2, ea.g_max_mps2,
          ea.rest_rate_rms_rad_s * dph);
    }
  }
  if (ea.temp_clamped > 0)
    std::printf(
        "warning: %zu static samples outside the calibrated range %.2f..%.2f degC "
        "(clamped)\n",
        ea.temp_clamped, pf.params.t_min_degc, pf.params.t_max_degc);
  sc::cli::record_check(o.db, pf,
                        o.acc_file.empty() ? std::vector<std::string>{o.session}
                                           : std::vector<std::string>{o.acc_file, o.gyr_file},
                        {{"gravity_mps2", g},
                         {"poses", ea.poses.size()},
                         {"motions", ea.motions.size()},
                         {"gravity_magnitude_rms_before_mps2", eb.g_rms_mps2},
                         {"gravity_magnitude_rms_after_mps2", ea.g_rms_mps2},
                         {"gravity_direction_rms_before_deg", eb.dir_rms_deg},
                         {"gravity_direction_rms_after_deg", ea.dir_rms_deg},
                         {"rest_rate_rms_after_dph", ea.rest_rate_rms_rad_s * dph}});
}

const sc::cli::Registrar reg{
    "check", [](CLI::App &app) {
      static Opts o;
      auto *cmd = app.add_subcommand(
          "check", "Apply a calibration to a session and print residuals before and after");
      cmd->add_option("params", o.params, "parameter set (JSON)")
          ->required()
          ->check(CLI::ExistingFile);
      cmd->add_option("session", o.session, "session CSV (or see the session input options)")
          ->check(CLI::ExistingPath);
      sc::cli::add_session_input_options(cmd, o.input);
      cmd->add_option("--acc", o.acc_file, "imu_tk accelerometer file")->check(CLI::ExistingFile);
      cmd->add_option("--gyr", o.gyr_file, "imu_tk gyroscope file")->check(CLI::ExistingFile);
      cmd->add_option("--g", o.g_mps2, "local gravity, m/s^2 (default: the fit's)");
      cmd->add_option("--lat", o.lat_deg, "latitude, deg (normal gravity)");
      cmd->add_option("--alt", o.alt_m, "height, m");
      sc::cli::add_db_options(cmd, o.db);
      cmd->callback([cmd] {
        // Physical arguments, when given, are finite and in range (cli/args.hpp).
        if (cmd->count("--g") > 0) sc::cli::check_gravity_mps2("--g", o.g_mps2);
        if (cmd->count("--lat") > 0) sc::cli::check_latitude_deg("--lat", o.lat_deg);
        if (cmd->count("--alt") > 0) sc::cli::check_altitude_m("--alt", o.alt_m);
        run(o);
      });
    }};

}  // namespace
