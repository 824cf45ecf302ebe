// strapcal inspect SESSION.csv [--plot S.svg] [--json] — what the static detector sees in a
// session (time steps, noise, threshold, rests, gravity directions against the 26 cube
// directions, motions, saturation, temperature) and what `strapcal fit` would do with it.
// docs/inspect.md. Exit status 0 whenever the session could be read and inspected, also when
// the fit would refuse it (the verdict says so).
#include <cstdio>

#include "cli/command.hpp"
#include "cli/session_input.hpp"
#include "fit/fit.hpp"
#include "fit/inspect.hpp"
#include "io/error.hpp"
#include "io/session_csv.hpp"

namespace {

struct Opts {
  std::string session, plot, acc_file, gyr_file;
  bool json = false;
  double g_mps2 = 0, lat_deg = 1000, alt_m = 0, acc_lsb = 0, gyr_lsb = 0;
  sc::cli::SessionInput input;
};

void run(const Opts &o) {
  sc::Session s;
  if (!o.acc_file.empty() || !o.gyr_file.empty()) {
    if (o.acc_file.empty() || o.gyr_file.empty())
      throw sc::Error("--acc and --gyr go together (the imu_tk two-file format)");
    s = sc::cli::load_imutk(o.acc_file, o.gyr_file, o.input);
  } else {
    if (o.session.empty()) throw sc::Error("no session: give SESSION.csv or --acc/--gyr");
    s = sc::cli::load_session(o.session, o.input);  // the same import options as fit
  }
  sc::fit::FitOptions fo;
  fo.g_mps2 = o.g_mps2;
  if (o.lat_deg != 1000) {
    fo.has_lat = true;
    fo.lat_deg = o.lat_deg;
    fo.alt_m = o.alt_m;
  }
  fo.acc_lsb_mps2 = o.acc_lsb;
  fo.gyr_lsb_rad_s = o.gyr_lsb;
  const sc::fit::Inspection in = sc::fit::inspect_session(s, fo);
  // Plot first: a failing gnuplot must not leave output that looks like a complete run.
  if (!o.plot.empty()) sc::fit::write_inspect_svg(o.plot, s, in);
  if (o.json) {
    std::printf("%s\n", sc::fit::inspection_to_json(in).dump(2).c_str());
  } else {
    std::fputs(sc::fit::inspection_text(in).c_str(), stdout);
    if (!o.plot.empty()) std::printf("wrote %s\n", o.plot.c_str());
  }
}

const sc::cli::Registrar reg{
    "inspect", [](CLI::App &app) {
      static Opts o;
      auto *cmd = app.add_subcommand(
          "inspect",
          "Show what the static detector sees in a session and what `fit` would do with it");
      cmd->add_option("session", o.session, "session CSV (docs/formats.md)")
          ->check(CLI::ExistingPath);
      cmd->add_option("--plot", o.plot,
                      "also write an SVG: norms over time with the rests, gravity directions "
                      "on the sphere (needs gnuplot)");
      cmd->add_flag("--json", o.json, "print the inspection as JSON (docs/inspect.md)");
      cmd->add_option("--g", o.g_mps2, "local gravity, m/s^2 (for the trial fit)");
      cmd->add_option("--lat", o.lat_deg, "latitude, deg (for the trial fit)");
      cmd->add_option("--alt", o.alt_m, "height, m (normal gravity with --lat)");
      cmd->add_option("--acc", o.acc_file, "imu_tk accelerometer file (t x y z, counts)")
          ->check(CLI::ExistingFile);
      cmd->add_option("--gyr", o.gyr_file, "imu_tk gyroscope file (t x y z, counts)")
          ->check(CLI::ExistingFile);
      sc::cli::add_session_input_options(cmd, o.input);
      cmd->add_option("--acc-lsb", o.acc_lsb, "accelerometer count weight, m/s^2 (nominal)");
      cmd->add_option("--gyr-lsb", o.gyr_lsb, "gyro count weight, rad/s (nominal)");
      cmd->callback([] { run(o); });
    }};

}  // namespace
