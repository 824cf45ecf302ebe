// strapcal export PARAMS.json --format px4|ardupilot|kalibr|openvins|vins-fusion [-o FILE]
// [--allan ALLAN.csv] [--session SESSION.csv] [--instance N] [--acc-id ID --gyro-id ID]
// [--rotation NAME] [--sysid N --compid N] [--ap-imus N] [--ap-keep-gyro-cal] [--g G] [--force]
// — parameter files for the autopilots and the noise files of Kalibr, OpenVINS and VINS-Fusion
// (docs/export.md).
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
  std::string params, format, out, allan, session, topic = "/imu0", rotation = "ROTATION_NONE";
  std::uint32_t acc_id = 0, gyr_id = 0;
  int instance = -1, sysid = 0, compid = 0, ap_imus = 0;
  double g_mps2 = 0;
  bool keep_gyro_cal = false, force = false;
};

// Device ids not given as options: from the parameter file's provenance (written by `fit` from
// a session that came from a ULog), else from the --session CSV's "# device_id_acc" lines.
void ids_from_inputs(const sc::ParamsFile &pf, const Opts &o, sc::exporter::ExportOptions &eo) {
  if (eo.acc_device_id && eo.gyr_device_id) return;
  std::uint32_t acc = 0, gyr = 0;
  std::string from;
  const auto &pv = pf.extra.contains("provenance") ? pf.extra["provenance"] : nlohmann::json();
  auto id = [&](const char *key) -> std::uint32_t {
    if (!pv.is_object() || !pv.contains(key)) return 0;
    if (!pv[key].is_number_unsigned() || pv[key].get<std::uint64_t>() > 0xFFFFFFFFu)
      throw sc::Error(o.params + ": provenance." + key + " is not a 32-bit device id");
    return pv[key].get<std::uint32_t>();
  };
  acc = id("device_id_acc");
  gyr = id("device_id_gyr");
  if (acc || gyr) from = o.params + " (the fit's session, read from a PX4 ULog)";
  if (!acc && !gyr && !o.session.empty()) {
    const sc::Session s = sc::read_session_csv(o.session);
    acc = s.acc_device_id;
    gyr = s.gyr_device_id;
    if (acc || gyr) from = o.session + " (# device_id_acc / device_id_gyr)";
  }
  const bool opt = eo.acc_device_id || eo.gyr_device_id;
  if (!eo.acc_device_id) eo.acc_device_id = acc;
  if (!eo.gyr_device_id) eo.gyr_device_id = gyr;
  if (acc || gyr) eo.id_source = opt ? "--acc-id / --gyro-id and " + from : from;
}

// VINS-Fusion's g_norm: --g, else the local gravity the fit used (provenance.gravity_mps2).
void vins_gravity(const sc::ParamsFile &pf, const Opts &o, sc::exporter::ExportOptions &eo) {
  if (o.g_mps2 != 0) {
    eo.g_mps2 = o.g_mps2;
    eo.g_from = "--g";
    return;
  }
  const auto &pv = pf.extra.contains("provenance") ? pf.extra["provenance"] : nlohmann::json();
  if (!pv.is_object() || !pv.contains("gravity_mps2") || !pv["gravity_mps2"].is_number())
    throw sc::Error(o.params +
                    ": no provenance.gravity_mps2 (the local gravity of the fit) for VINS-Fusion's "
                    "g_norm: give --g");
  eo.g_mps2 = pv["gravity_mps2"].get<double>();
  eo.g_from = "the local gravity the fit used (" + o.params + ", provenance.gravity_mps2)";
}

void run(const Opts &o) {
  sc::exporter::ExportOptions eo;
  // The ids come from the options; for PX4, an id not given comes from the fit's JSON
  // (provenance device_id_acc / device_id_gyr: the session was read from a PX4 ULog), else from
  // --session. A device id holds a driver type number from the autopilot's own table, so a PX4
  // log's ids are not used for ArduPilot.
  eo.acc_device_id = o.acc_id;
  eo.gyr_device_id = o.gyr_id;
  eo.instance = o.instance;
  eo.rotation = sc::exporter::rotation_by_name(o.rotation);
  eo.ardupilot_keep_gyro_cal = o.keep_gyro_cal;
  eo.kalibr_force = o.force;
  eo.kalibr_topic = o.topic;
  if ((o.sysid || o.compid) && o.format != "px4")
    throw sc::Error("--sysid and --compid apply to --format px4 (the QGroundControl .params file)");
  if (o.ap_imus && o.format != "ardupilot")
    throw sc::Error("--ap-imus applies to --format ardupilot");
  if (o.g_mps2 != 0 && o.format != "vins-fusion")
    throw sc::Error("--g applies to --format vins-fusion (its g_norm)");
  eo.qgc_sysid = o.sysid ? o.sysid : 1;
  eo.qgc_compid = o.compid ? o.compid : 1;
  eo.ap_imu_count = o.ap_imus;
  std::string text;
  const bool vio = o.format == "kalibr" || o.format == "openvins" || o.format == "vins-fusion";
  if (vio) {
    if (o.allan.empty())
      throw sc::Error("--format " + o.format + " needs --allan ALLAN.csv (strapcal allan)");
    const auto a = sc::noise::allan_from_csv(sc::read_file_text(o.allan), o.allan);
    eo.source = o.allan;
    const auto kp = sc::load_params_file(o.params);
    eo.params = &kp.params;
    if (o.format == "vins-fusion") vins_gravity(kp, o, eo);
    text = o.format == "kalibr"     ? sc::exporter::export_kalibr(a, eo)
           : o.format == "openvins" ? sc::exporter::export_openvins(a, eo)
                                    : sc::exporter::export_vins_fusion(a, eo);
    const char *name = o.format == "kalibr"     ? "Kalibr"
                       : o.format == "openvins" ? "OpenVINS"
                                                : "VINS-Fusion";
    for (const auto &w : sc::exporter::nonlinear_notes(kp.params, name))
      std::fprintf(stderr, "warning: %s\n", w.c_str());
    if (!a.motion.empty())
      std::fprintf(stderr,
                   "warning: %s: the session had motions (%s); written because of --force\n",
                   o.allan.c_str(), a.motion.c_str());
  } else if (o.format == "px4" || o.format == "ardupilot") {
    const auto pf = sc::load_params_file(o.params);
    eo.source = o.params;
    if (o.format == "px4") ids_from_inputs(pf, o, eo);
    const auto t = o.format == "px4" ? sc::exporter::Target::Px4 : sc::exporter::Target::ArduPilot;
    const bool fold = !(t == sc::exporter::Target::ArduPilot && o.keep_gyro_cal);
    std::vector<sc::exporter::Residual> res{
        sc::exporter::residual_grid(pf.params, t, eo.rotation, fold)};
    if (!o.session.empty())
      res.push_back(sc::exporter::residual_session(pf.params, t, sc::read_session_csv(o.session),
                                                   eo.rotation, fold));
    text = t == sc::exporter::Target::Px4 ? sc::exporter::export_px4(pf.params, eo, res)
                                          : sc::exporter::export_ardupilot(pf.params, eo, res);
    for (const auto &w : sc::exporter::export_warnings(t, pf.params, eo))
      std::fprintf(stderr, "warning: %s\n", w.c_str());
  } else {
    throw sc::Error("unknown --format '" + o.format +
                    "' (px4, ardupilot, kalibr, openvins or vins-fusion)");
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
      cmd->add_option("--format", o.format,
                      "px4 (QGroundControl .params) | ardupilot (.parm) | kalibr (imu.yaml) | "
                      "openvins (kalibr_imu_chain.yaml, noise under imu0:) | vins-fusion "
                      "(acc_n, acc_w, gyr_n, gyr_w, g_norm, imu_topic)")
          ->required()
          ->check(CLI::IsMember({"px4", "ardupilot", "kalibr", "openvins", "vins-fusion"}));
      cmd->add_option("-o,--out", o.out, "file to write (default: stdout)");
      cmd->add_option("--allan", o.allan,
                      "Allan CSV (strapcal allan), for kalibr, openvins and vins-fusion")
          ->check(CLI::ExistingFile);
      cmd->add_option("--session", o.session,
                      "session CSV on which to compute the residual the target leaves")
          ->check(CLI::ExistingFile);
      cmd->add_option("--acc-id,--px4-acc-id", o.acc_id,
                      "the accelerometer's device id on the autopilot (PX4: CAL_ACCi_ID and "
                      "TC_Ai_ID; ArduPilot: INS_ACC*_ID)");
      cmd->add_option("--gyro-id,--px4-gyro-id", o.gyr_id,
                      "the gyro's device id (PX4: CAL_GYROi_ID, TC_Gi_ID; ArduPilot: INS_GYR*_ID)");
      cmd->add_option("--instance", o.instance,
                      "sensor slot in the autopilot's numbering: PX4 0..3 (default 0), ArduPilot "
                      "1..3 (default 1)")
          ->check(CLI::Range(0, 3));
      cmd->add_option("--rotation", o.rotation,
                      "the driver's chip-to-board rotation: ROTATION_YAW_90, Yaw90, ... (default "
                      "ROTATION_NONE; docs/export.md)");
      cmd->add_flag("--ap-keep-gyro-cal", o.keep_gyro_cal,
                    "ArduPilot: do not write INS_GYR_CAL 0 (keeps the start-up gyro calibration; "
                    "the field bias is then not folded in)");
      cmd->add_option("--sysid", o.sysid,
                      "px4: the vehicle's MAV_SYS_ID, the file's Vehicle-Id (default 1; "
                      "QGroundControl refuses a file whose id differs)")
          ->check(CLI::Range(1, 255));
      cmd->add_option("--compid", o.compid,
                      "px4: the file's Component-Id (default 1, the autopilot)")
          ->check(CLI::Range(1, 255));
      cmd->add_option("--ap-imus", o.ap_imus,
                      "ardupilot: how many IMUs the board detects (1..3; default: up to the "
                      "exported slot); every one needs its id and offsets to arm")
          ->check(CLI::Range(1, 3));
      cmd->add_option("--g", o.g_mps2,
                      "vins-fusion: g_norm, m/s^2 (default: the local gravity of the fit)");
      cmd->add_flag("--force", o.force,
                    "kalibr, openvins, vins-fusion: write even when the Allan session had "
                    "motions (rests and turns)");
      cmd->add_option("--rostopic", o.topic,
                      "kalibr, openvins, vins-fusion: IMU topic (default /imu0)");
      cmd->callback([] { run(o); });
    }};

}  // namespace
