// strapcal export PARAMS.json --format px4|ardupilot|kalibr [-o FILE] [--allan ALLAN.csv]
// [--session SESSION.csv] — parameter files for the autopilots and Kalibr's imu.yaml.
#include <cstdio>
#include <iostream>

#include "cli/command.hpp"
#include "export/export.hpp"
#include "io/error.hpp"
#include "io/files.hpp"
#include "io/params_json.hpp"
#include "io/session_csv.hpp"
#include "noise/allan.hpp"

namespace {

struct Opts {
  std::string params, format, out, allan, session, topic = "/imu0";
  std::uint32_t acc_id = 0, gyr_id = 0;
};

void run(const Opts &o) {
  sc::exporter::ExportOptions eo;
  eo.px4_acc_device_id = o.acc_id;
  eo.px4_gyr_device_id = o.gyr_id;
  eo.kalibr_topic = o.topic;
  std::string text;
  if (o.format == "kalibr") {
    if (o.allan.empty())
      throw sc::Error("--format kalibr needs --allan ALLAN.csv (strapcal allan)");
    const auto a = sc::noise::allan_from_csv(sc::read_file_text(o.allan), o.allan);
    eo.source = o.allan;
    text = sc::exporter::export_kalibr(a, eo);
  } else if (o.format == "px4" || o.format == "ardupilot") {
    const auto pf = sc::load_params_file(o.params);
    eo.source = o.params;
    const auto t = o.format == "px4" ? sc::exporter::Target::Px4 : sc::exporter::Target::ArduPilot;
    std::vector<sc::exporter::Residual> res{sc::exporter::residual_grid(pf.params, t)};
    if (!o.session.empty())
      res.push_back(sc::exporter::residual_session(pf.params, t, sc::read_session_csv(o.session)));
    text = t == sc::exporter::Target::Px4 ? sc::exporter::export_px4(pf.params, eo, res)
                                          : sc::exporter::export_ardupilot(pf.params, eo, res);
  } else {
    throw sc::Error("unknown --format '" + o.format + "' (px4, ardupilot or kalibr)");
  }
  if (o.out.empty()) {
    std::cout << text;
  } else {
    sc::write_file_atomic(o.out, text);
    std::printf("wrote %s (%s)\n", o.out.c_str(), o.format.c_str());
  }
}

const sc::cli::Registrar reg{
    "export", [](CLI::App &app) {
      static Opts o;
      auto *cmd = app.add_subcommand(
          "export",
          "Parameter file for PX4 / ArduPilot, or Kalibr's imu.yaml from the Allan terms");
      cmd->add_option("params", o.params, "parameter set (JSON)")
          ->required()
          ->check(CLI::ExistingFile);
      cmd->add_option("--format", o.format, "px4 | ardupilot | kalibr")
          ->required()
          ->check(CLI::IsMember({"px4", "ardupilot", "kalibr"}));
      cmd->add_option("-o,--out", o.out, "file to write (default: stdout)");
      cmd->add_option("--allan", o.allan, "Allan CSV (strapcal allan), for kalibr")
          ->check(CLI::ExistingFile);
      cmd->add_option("--session", o.session,
                      "session CSV on which to compute the residual the target leaves")
          ->check(CLI::ExistingFile);
      cmd->add_option("--px4-acc-id", o.acc_id, "PX4: CAL_ACC0_ID of the sensor (for TC_A0_ID)");
      cmd->add_option("--px4-gyro-id", o.gyr_id, "PX4: CAL_GYRO0_ID of the sensor (for TC_G0_ID)");
      cmd->add_option("--rostopic", o.topic, "Kalibr: IMU topic (default /imu0)");
      cmd->callback([] { run(o); });
    }};

}  // namespace
