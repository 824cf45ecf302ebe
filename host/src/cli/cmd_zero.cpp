// strapcal zero — in-field zero-rate gyro bias (routine 0x0201): the sensor stands still for
// --duration seconds; the device measures, checks and stores the field bias.
#include <cmath>
#include <cstdio>
#include <string>

#include "io/constants.hpp"
#include "cli/command.hpp"
#include "cli/db_device.hpp"
#include "cli/field_progress.hpp"
#include "transport/ops.hpp"
#include "transport/ops_dronecan.hpp"
#include "transport/uds_client.hpp"

namespace {

struct Opts {
  std::string port, key_file;
  double lat = 0, duration = 30;
};

void print_result(const sc::transport::RoutineRecord &r) {
  const double k = std::ldexp(1.0, -22) * 180.0 / sc::kPi * 3600.0;
  std::printf("field bias stored: %.4f %.4f %.4f deg/h (1-sigma %.4f %.4f %.4f deg/h)\n",
              r.bias_rad_s[0] * k, r.bias_rad_s[1] * k, r.bias_rad_s[2] * k, r.sigma_rad_s[0] * k,
              r.sigma_rad_s[1] * k, r.sigma_rad_s[2] * k);
}

const sc::cli::Registrar reg{
    "zero", [](CLI::App &app) {
      static Opts o;
      auto *cmd = app.add_subcommand("zero", "In-field zero-rate gyro bias (sensor still)");
      cmd->add_option("--port", o.port,
                      "can:IFACE | sim:PATH | i2c:... | sim-i2c:PATH | dronecan:IFACE[,node=N]")
          ->required();
      cmd->add_option("--key-file", o.key_file,
                      "device secret: 32 hex characters (not with dronecan:, whose trigger "
                      "needs none)")
          ->check(CLI::ExistingFile);
      cmd->add_option("--lat", o.lat, "latitude in degrees (vertical Earth rate)")->required();
      cmd->add_option("--duration", o.duration, "measurement window in seconds (default 30)");
      static sc::cli::DbOptions db;
      sc::cli::add_db_options(cmd, db);
      cmd->callback([] {
        using namespace sc::transport;
        const PortUri port = parse_port_uri(o.port);
        if (port.kind == PortUri::Kind::DroneCan) {
          if (!db.url.empty() || db.required) throw sc::Error("--db: not over DroneCAN");
          auto c = open_dronecan(port);
          const auto r =
              dronecan_zero(*c, c->select_node(port.dcan_node), o.lat, o.duration,
                            [](const std::string &s) { std::fprintf(stderr, "%s\n", s.c_str()); });
          const double k = 180.0 / M_PI * 3600.0;
          std::printf("field bias stored: %.4f %.4f %.4f deg/h (over DroneCAN, %.0f s)\n",
                      r.bias_rad_s[0] * k, r.bias_rad_s[1] * k, r.bias_rad_s[2] * k, r.seconds);
          return;
        }
        if (o.key_file.empty()) throw sc::Error("--key-file is required (UDS unlock)");
        RoutineOptions ro;
        ro.secret = load_key_file(o.key_file);
        ro.lat_deg = o.lat;
        ro.duration_s = o.duration;
        ro.info = [](const std::string &s) { std::fprintf(stderr, "%s\n", s.c_str()); };
        ro.progress = sc::cli::field_progress(o.duration);
        const RoutineRecord r = run_field_routine(parse_port_uri(o.port), false, ro);
        print_result(r);
        sc::cli::record_device_read_back(db, "zero", parse_port_uri(o.port),
                                         sc::cli::routine_json(r));
      });
    }};

}  // namespace
