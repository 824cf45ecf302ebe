// strapcal fit — fit the full error model to a session (fit/fit.hpp, docs/fit.md).
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <limits>

#include "io/constants.hpp"
#include "cli/args.hpp"
#include "cli/command.hpp"
#include "cli/db_record.hpp"
#include "cli/fit_outputs.hpp"
#include "cli/fit_thermal.hpp"
#include "cli/session_input.hpp"
#include "cli/table_compare.hpp"
#include "fit/fit.hpp"
#include "fit/fit_output.hpp"
#include "fit/thermal_output.hpp"
#include "io/error.hpp"
#include "io/files.hpp"
#include "io/params_json.hpp"
#include "io/read_digest.hpp"
#include "io/session_csv.hpp"
#include "report/report.hpp"
#include "sc/comp.h"
#include "sc/image.h"

namespace {

struct Opts {
  std::string session, out, image, truth, serial, report, acc_file, gyr_file;
  sc::cli::SessionInput input;
  sc::cli::ThermalArgs thermal;
  std::string temp_order = "auto";
  double g_mps2 = 0, lat_deg = 1000, alt_m = 0;
  double acc_lsb = 0, gyr_lsb = 0;
  double acc_bi = 0, gyr_bi = 0;  // bias instability, m/s^2 and rad/s
  double t_ref = std::numeric_limits<double>::quiet_NaN();
  bool quiet = false;
  bool force = false;
  std::string method = "auto";
  double overload_hold_s = SC_OVERLOAD_HOLD_DEFAULT_S;  // fit/overload.hpp
  bool no_k2 = false, no_g2 = false;
  sc::cli::DbOptions db;
};

// Physical arguments, when given, are finite and in range (cli/args.hpp).
void check_args(const CLI::App &cmd, const Opts &o) {
  namespace a = sc::cli;
  if (cmd.count("--g") > 0) a::check_gravity_mps2("--g", o.g_mps2);
  if (cmd.count("--lat") > 0) a::check_latitude_deg("--lat", o.lat_deg);
  if (cmd.count("--alt") > 0) a::check_altitude_m("--alt", o.alt_m);
  if (cmd.count("--acc-lsb") > 0) a::check_positive("--acc-lsb", o.acc_lsb, 1.0, "m/s^2");
  if (cmd.count("--gyr-lsb") > 0) a::check_positive("--gyr-lsb", o.gyr_lsb, 1.0, "rad/s");
  if (cmd.count("--t-ref") > 0) a::check_temperature_degc("--t-ref", o.t_ref);
  if (cmd.count("--acc-bias-instability") > 0)
    a::check_range("--acc-bias-instability", o.acc_bi, 0.0, 1.0, "m/s^2");
  if (cmd.count("--gyr-bias-instability") > 0)
    a::check_range("--gyr-bias-instability", o.gyr_bi, 0.0, 0.1, "rad/s");
}

// The session of SESSION.csv or of the imu_tk pair --acc/--gyr; inputs: the files read.
sc::Session load_input(const Opts &o, std::vector<std::string> &inputs) {
  sc::Session s;
  if (!o.acc_file.empty() || !o.gyr_file.empty()) {
    if (o.acc_file.empty() || o.gyr_file.empty())
      throw sc::Error("--acc and --gyr go together (the imu_tk two-file format)");
    if (!o.session.empty()) throw sc::Error("give either SESSION.csv or --acc/--gyr, not both");
    std::string summary;
    s = sc::cli::load_imutk(o.acc_file, o.gyr_file, o.input, &summary);
    if (!o.quiet) std::fputs(summary.c_str(), stdout);
    inputs = {o.acc_file, o.gyr_file};
  } else {
    if (o.session.empty()) throw sc::Error("no input: give SESSION.csv or --acc FILE --gyr FILE");
    std::string summary;
    s = sc::cli::load_session(o.session, o.input, &summary);
    if (!o.quiet) std::fputs(summary.c_str(), stdout);
    inputs = {o.session};
  }
  return s;
}

// The fit's options from the command line (those that need no truth and no session).
sc::fit::FitOptions fit_options(const Opts &o) {
  sc::fit::FitOptions fo;
  fo.serial = o.serial;
  fo.force = o.force;
  if (!(o.overload_hold_s >= 0) || !(o.overload_hold_s <= 60))
    throw sc::Error("--overload-hold must be 0..60 s");
  fo.overload_hold_s = o.overload_hold_s;
  fo.fit_acc_k2 = !o.no_k2;
  fo.fit_gyr_g2 = !o.no_g2;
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
  return fo;
}

// T_ref, the bias instabilities and the count weights: given, or from the truth or the
// session's comment.
void set_reference_and_weights(const Opts &o, const sc::Session &s, const sc::ParamsFile *truth,
                               sc::fit::FitOptions &fo) {
  fo.t_ref_degc = o.t_ref;
  if (truth && !std::isfinite(fo.t_ref_degc)) {
    // Coefficients compare with the truth's only about the same reference temperature.
    fo.t_ref_degc = truth->params.t_ref_degc;
    if (!o.quiet) std::printf("T_ref %.2f degC from --truth\n", fo.t_ref_degc);
  }
  fo.acc_lsb_mps2 = o.acc_lsb;
  fo.acc_bias_instability_mps2 = o.acc_bi;
  fo.gyr_bias_instability_rad_s = o.gyr_bi;
  fo.gyr_lsb_rad_s = o.gyr_lsb;
  std::string weight_source = "options";
  if (s.acc_unit == sc::AccUnit::Lsb || s.gyr_unit == sc::GyrUnit::Lsb) {
    double wa = 0, wg = 0;
    if (truth) {
      wa = truth->params.acc.lsb_weight;
      wg = truth->params.gyr.lsb_weight;
      weight_source = "--truth";
    } else if (!o.session.empty()) {
      sc::cli::weights_from_comment(o.session, wa, wg);
      weight_source = "the session's comment";
    }
    if (fo.acc_lsb_mps2 == 0 && wa > 0) fo.acc_lsb_mps2 = wa;
    if (fo.gyr_lsb_rad_s == 0 && wg > 0) fo.gyr_lsb_rad_s = wg;
    if (wa > 0 && !o.quiet)
      std::printf("count weights from %s: acc %.9g m/s^2, gyr %.9g rad/s\n", weight_source.c_str(),
                  fo.acc_lsb_mps2, fo.gyr_lsb_rad_s);
  }
}

// The parameter file: the fitted set with its provenance, uncertainty, fit and thermal sections.
sc::ParamsFile result_file(const Opts &o, const sc::Session &s, const sc::fit::FitResult &r,
                           const sc::fit::FitOptions &fo, const std::vector<std::string> &inputs,
                           double fit_s) {
  sc::ParamsFile f;
  f.params = r.params;
  sc::cli::FitProvenance pv;
  pv.inputs = inputs;
  for (const auto &ramp : o.thermal.files) pv.inputs.push_back(ramp);
  pv.serial = o.serial;
  pv.has_lat = fo.has_lat;
  pv.lat_deg = fo.lat_deg;
  pv.alt_m = fo.alt_m;
  pv.acc_device_id = s.acc_device_id;
  pv.gyr_device_id = s.gyr_device_id;
  f.extra["provenance"] = sc::cli::provenance_json(r, pv);
  f.extra["uncertainty"] = sc::fit::uncertainty_json(r);
  f.extra["fit"] = sc::fit::fit_section_json(r, fit_s);
  return f;
}

// --image: the fitted set as it is, every term (G2 too: the firmware applies all), checked by
// the firmware core; its quantisation error into f.
void write_image(const std::string &path, const sc::Session &s, const sc::fit::FitResult &r,
                 sc::ParamsFile &f) {
  sc_cal_t cal;
  sc::check(sc_cal_from_params(&r.params, &cal),
            "cannot quantise the fitted set to the firmware formats", sc::ErrorCode::Rejected);
  sc_comp_t probe;
  sc::check(sc_comp_init(&probe, &cal, nullptr), "the firmware core refuses the image",
            sc::ErrorCode::Rejected);
  std::uint8_t buf[SC_IMAGE_SIZE];
  std::size_t len = 0;
  sc::check(sc_image_encode(&cal, buf, sizeof buf, &len), "image encode", sc::ErrorCode::Internal);
  if (s.acc_unit != sc::AccUnit::Lsb || s.gyr_unit != sc::GyrUnit::Lsb)
    throw sc::Error(
        "--image needs a session in raw counts (lsb columns): the firmware "
        "compensates counts");
  sc::write_file_atomic(path, buf, len);
  const sc::cli::QuantError q = sc::cli::firmware_core_error(s, r.params, cal);
  std::printf(
      "\nimage %s (%zu bytes); firmware core (sc_comp_apply) over %zu samples vs the "
      "double model:\n  acc max %.3g m/s^2 (%.3g ug) rms %.3g m/s^2; gyro max %.3g "
      "rad/s (%.3g deg/h) rms %.3g rad/s\n  (fixed-point arithmetic alone, vs the "
      "quantised set in double: acc max %.3g m/s^2, gyro max %.3g rad/s)\n",
      path.c_str(), len, q.n, q.acc_max, q.acc_max / (1e-6 * sc::kStandardGravity_mps2), q.acc_rms,
      q.gyr_max, q.gyr_max * 180 / sc::kPi * 3600, q.gyr_rms, q.acc_max_a, q.gyr_max_a);
  f.extra["fit"]["quantisation_error"] = {{"acc_max_mps2", q.acc_max},
                                          {"acc_rms_mps2", q.acc_rms},
                                          {"gyr_max_rad_s", q.gyr_max},
                                          {"gyr_rms_rad_s", q.gyr_rms}};
}

// --report: the HTML report (the rate-table method's with the hand-turn comparison).
void write_fit_report(const Opts &o, const sc::Session &s, const sc::fit::FitResult &r,
                      const sc::fit::FitOptions &fo, const sc::cli::ThermalRun &thermal) {
  sc::report::ReportInput ri = sc::fit::report_input(r, o.serial, s.source);
  if (!o.thermal.files.empty()) ri.thermal = sc::fit::thermal_report(thermal.fit);
  if (r.method == sc::fit::FitMethod::RateTable) {
    const double lat = fo.has_lat
                           ? fo.lat_deg
                           : (std::isfinite(s.table_geom.lat_deg) ? s.table_geom.lat_deg : 45.0);
    ri.gyro_comparison = sc::cli::hand_turn_comparison(r, lat, &ri.comparison_note);
  }
  sc::report::write_report(o.report, ri);
}

void run(const Opts &o) {
  sc::OutputTransaction outputs;  // all outputs or none (io/files.hpp)
  const auto t_start = std::chrono::steady_clock::now();
  if (!o.thermal.files.empty() && o.session.empty() && o.acc_file.empty()) {
    if (!o.image.empty()) throw sc::Error("--image: a ramp alone gives no calibration");
    sc::cli::run_ramp_only(o.thermal, o.input, o.out, o.report, o.t_ref, o.acc_lsb, o.gyr_lsb,
                           o.quiet);
    outputs.commit();
    return;
  }
  std::vector<std::string> inputs;
  sc::keep_read_digests(true);  // the provenance hashes the bytes read (io/read_digest.hpp)
  sc::Session s = load_input(o, inputs);
  sc::fit::FitOptions fo = fit_options(o);
  sc::ParamsFile truth;
  const bool has_truth = !o.truth.empty();
  if (has_truth) truth = sc::load_params_file(o.truth);
  set_reference_and_weights(o, s, has_truth ? &truth : nullptr, fo);
  // Thermal ramps: their bias change with temperature is removed from the session first, the
  // session then gives the biases at T_ref (order 0) and everything else.
  sc::cli::ThermalRun thermal;
  const sc::Session poses_raw = o.thermal.files.empty() ? sc::Session{} : s;
  if (!o.thermal.files.empty()) {
    if (o.temp_order != "auto")
      throw sc::Error("--temp-order with --thermal: the ramps' order is chosen by held-out error");
    fo.t_ref_degc = sc::cli::joint_t_ref(s, fo.t_ref_degc);
    thermal = sc::cli::fit_thermal_ramps(o.thermal, o.input, fo.t_ref_degc, o.quiet);
    s = sc::fit::remove_thermal_change(s, thermal.fit);
    fo.temp_order = 0;
  }
  const bool tty = isatty(STDERR_FILENO) && !o.quiet;
  if (tty)
    fo.progress = [](double f, const char *stage) {
      std::fprintf(stderr, "\r\033[K[%3.0f%%] %s", 100.0 * f, stage);
      if (f >= 1.0) std::fprintf(stderr, "\r\033[K");
      std::fflush(stderr);
    };

  sc::fit::FitResult r = sc::fit::fit_session(s, fo);
  nlohmann::json thermal_check;
  if (!o.thermal.files.empty()) {
    const sc_params_t without = r.params;
    sc::cli::merge_thermal(r, thermal.fit);
    if (!o.quiet) std::fputs(sc::fit::thermal_summary(thermal.fit).c_str(), stdout);
    thermal_check = sc::cli::check_ramps(thermal, without, r.params, r.g_mps2, o.quiet);
    s = poses_raw;  // the firmware check and the report see the session as recorded
  }
  r.params.cal_id = static_cast<std::uint32_t>(std::time(nullptr));
  sc::cli::settle_saturation(r, s);
  const double fit_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();

  if (!o.quiet) std::fputs(sc::fit::summary_text(r, s.source).c_str(), stdout);
  std::fputs(sc::fit::figures_text(r).c_str(), stdout);
  sc::fit::TruthComparison tc;
  if (has_truth) {
    tc = sc::fit::compare_with_truth(r, truth.params);
    std::fputs(tc.text.c_str(), stdout);
  }

  sc::ParamsFile f = result_file(o, s, r, fo, inputs, fit_s);
  if (has_truth) f.extra["fit"]["truth_error_over_sigma"] = tc.z;
  f.extra["warnings"] = r.warnings;
  if (!o.thermal.files.empty()) {
    f.extra["thermal"] = sc::fit::thermal_json(thermal.fit);
    f.extra["thermal"]["check_on_ramps"] = thermal_check;
    f.extra["thermal"]["determined_by"] = {
        {"session", "biases at T_ref (c0), M_a, M_g, G: " + inputs[0]},
        {"ramps", "bias temperature terms c1..c3 of both triads"},
        {"neither", "scale-factor temperature terms (held at 0)"}};
  }

  std::vector<std::string> wrote;  // announced after the commit
  if (!o.image.empty()) {
    write_image(o.image, s, r, f);
    wrote.push_back(o.image);
  }
  sc::save_params_file(o.out, f);
  wrote.push_back(o.out);
  if (!o.report.empty()) {
    write_fit_report(o, s, r, fo, thermal);
    wrote.push_back(o.report);
  }
  sc::cli::record_fit(o.db, r, o.serial, inputs, f);  // before the commit: --db-required
  outputs.commit();
  // Only now are the outputs in place (a refused --db-required record leaves none).
  for (const auto &w : wrote) std::printf("wrote %s\n", w.c_str());
}

const sc::cli::Registrar reg{
    "fit", [](CLI::App &app) {
      static Opts o;
      auto *cmd = app.add_subcommand(
          "fit", "Fit the full error model (with uncertainties) to a recorded session");
      cmd->add_option("session", o.session,
                      "session CSV (docs/formats.md), or a recording read with the session "
                      "input options")
          ->check(CLI::ExistingPath);
      sc::cli::add_session_input_options(cmd, o.input);
      sc::cli::add_thermal_options(cmd, o.thermal);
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
      cmd->add_option("--acc-bias-instability", o.acc_bi,
                      "accelerometer bias instability B, m/s^2 (from `strapcal allan`): counted "
                      "in the bias sigmas");
      cmd->add_option("--gyr-bias-instability", o.gyr_bi,
                      "gyro bias instability B, rad/s (from `strapcal allan`): counted in the "
                      "bias sigmas");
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
      cmd->add_option("--overload-hold", o.overload_hold_s,
                      "leave out the rest samples within this long after a saturated input, s "
                      "(0: none)")
          ->capture_default_str();
      cmd->add_flag("--no-k2", o.no_k2, "hold the accelerometer K2 at 0 (docs/fit.md)");
      cmd->add_flag("--no-g2", o.no_g2, "hold the gyro quadratic g-sensitivity G2 at 0");
      sc::cli::add_db_options(cmd, o.db);
      cmd->callback([cmd] {
        check_args(*cmd, o);
        run(o);
      });
    }};

}  // namespace
