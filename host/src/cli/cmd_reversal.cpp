// strapcal reversal — in-field gyro bias by reversal (routine 0x0202): 2 poses 180 deg apart
// (or 4 poses 90 deg apart) about the vertical; the horizontal Earth rate cancels. The operator
// is prompted between the poses (--yes for scripts).
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>

#include "io/constants.hpp"
#include "cli/command.hpp"
#include "cli/db_device.hpp"
#include "cli/field_progress.hpp"
#include "transport/ops.hpp"
#include "transport/uds_client.hpp"

namespace {

struct Opts {
  std::string port, key_file;
  double lat = 0, duration = 30;
  int positions = 2;
  bool yes = false;
};

const sc::cli::Registrar reg{
    "reversal", [](CLI::App &app) {
      static Opts o;
      auto *cmd = app.add_subcommand(
          "reversal", "In-field gyro bias by reversal about the vertical (prompts between poses)");
      cmd->add_option("--port", o.port, "can:IFACE | sim:PATH | i2c:... | sim-i2c:PATH")
          ->required();
      cmd->add_option("--key-file", o.key_file, "device secret: 32 hex characters")
          ->required()
          ->check(CLI::ExistingFile);
      cmd->add_option("--lat", o.lat, "latitude in degrees")->required();
      cmd->add_option("--duration", o.duration, "window per pose in seconds (default 30)");
      cmd->add_option("--positions", o.positions, "2 (180 deg) or 4 (90 deg steps)");
      cmd->add_flag("--yes", o.yes, "do not wait for Enter between the poses");
      static sc::cli::DbOptions db;
      sc::cli::add_db_options(cmd, db);
      cmd->callback([] {
        using namespace sc::transport;
        RoutineOptions ro;
        ro.secret = load_key_file(o.key_file);
        ro.lat_deg = o.lat;
        ro.duration_s = o.duration;
        ro.positions = o.positions;
        ro.info = [](const std::string &s) { std::fprintf(stderr, "%s\n", s.c_str()); };
        ro.progress = sc::cli::field_progress(o.duration);
        const int step = o.positions == 4 ? 90 : 180;
        // `next` is the pose about to be measured: the one before it is done.
        ro.prompt = [step](int next, int total) {
          std::fprintf(stderr,
                       "pose %d of %d measured. Rotate the sensor by %d deg about the vertical "
                       "(always the same way) for pose %d and keep it still%s\n",
                       next - 1, total, step, next, o.yes ? "" : "; press Enter when it rests");
          if (!o.yes) {
            std::string line;
            std::getline(std::cin, line);
          }
        };
        const RoutineRecord r = run_field_routine(parse_port_uri(o.port), true, ro);
        const double k = std::ldexp(1.0, -22) * 180.0 / sc::kPi * 3600.0;
        std::printf("field bias stored: %.4f %.4f %.4f deg/h (1-sigma %.4f %.4f %.4f deg/h)\n",
                    r.bias_rad_s[0] * k, r.bias_rad_s[1] * k, r.bias_rad_s[2] * k,
                    r.sigma_rad_s[0] * k, r.sigma_rad_s[1] * k, r.sigma_rad_s[2] * k);
        sc::cli::record_device_read_back(db, "reversal", parse_port_uri(o.port),
                                         sc::cli::routine_json(r));
      });
    }};

}  // namespace
