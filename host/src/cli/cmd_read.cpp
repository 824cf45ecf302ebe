// strapcal read — identity, status, field bias and parameter image of the sensor.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "io/constants.hpp"
#include "cli/command.hpp"
#include "cli/db_device.hpp"
#include "io/error.hpp"
#include "io/files.hpp"
#include "io/params_json.hpp"
#include "sc/image.h"
#include "transport/ops.hpp"
#include "transport/ops_dronecan.hpp"

namespace {

struct Opts {
  std::string port, out, image_out;
  sc::cli::DbOptions db;
};

void run(const Opts &o) {
  using namespace sc::transport;
  const PortUri port = parse_port_uri(o.port);
  if (port.kind == PortUri::Kind::DroneCan) {  // the node's info and parameters only
    if (!o.out.empty() || !o.image_out.empty() || !o.db.url.empty() || o.db.required)
      throw sc::Error(
          "--out, --image-out and --db need the image over UDS (can:IFACE), which "
          "DroneCAN does not carry");
    auto c = open_dronecan(port);
    std::fputs(dronecan_read_report(*c, c->select_node(port.dcan_node)).c_str(), stdout);
    return;
  }
  const DeviceInfo d = read_device(port);
  const auto &s = d.status;
  std::printf("device     %s\n", port.text.c_str());
  std::printf("serial     %s\n", d.serial.empty() ? "(none: no image)" : d.serial.c_str());
  std::printf("firmware   %s\n", d.fw_version.c_str());
  if (s.flags & SC_DEVICE_ST_IMAGE_VALID)
    std::printf("image      active, slot %u, sequence %u, calibration id %u\n", s.active_slot,
                s.image_seq, s.cal_id);
  else
    std::printf("image      none stored\n");
  const double lsb = std::ldexp(1.0, -22) * 180.0 / sc::kPi * 3600.0;
  std::printf("field bias %.4f %.4f %.4f deg/h%s\n", d.field_bias_q22[0] * lsb,
              d.field_bias_q22[1] * lsb, d.field_bias_q22[2] * lsb,
              (s.flags & SC_DEVICE_ST_FIELD_STORED) ? "" : " (none stored)");
  std::printf(
      "counters   samples %u, saturated %u, temp clamped %u, corrupt slots %u, "
      "corrupt field records %u, flash errors %u, resets %u, max erase count %u\n",
      s.samples, s.saturations, s.temp_clamps, s.corrupt_slots, s.corrupt_field, s.flash_errors,
      s.resets, s.max_erase);
  std::printf("stream     mode %u at %u Hz from 0x%03X\n", d.stream_mode, d.stream_rate_hz,
              d.stream_base_id);
  if ((!o.out.empty() || !o.image_out.empty()) && d.image.empty())
    throw sc::Error(sc::ErrorCode::DeviceRefused,
                    "the device has no parameter image to save: flash one first");
  if (s.version >= 2)
    std::printf("image      stored image %s, %u refused install(s); security %u failed key(s)%s\n",
                (s.flags2 & SC_DEVICE_ST2_STORED_IN_USE) ? "in use" : "NOT in use",
                s.install_refused, s.sa_failed,
                (s.flags2 & SC_DEVICE_ST2_SA_DELAY) ? ", delay running" : "");
  if (s.version >= 3)
    std::printf("overload   %u sample(s) with a saturated input, %u flagged overload\n",
                s.input_saturations, s.overloads);
  if (!d.image.empty())
    std::printf("image fmt  version %u (%zu bytes)\n",
                sc_image_version(d.image.data(), d.image.size()), d.image.size());
  sc::OutputTransaction outputs;   // --out and --image-out: both or none
  std::vector<std::string> wrote;  // announced after the commit
  if (!o.image_out.empty()) {
    sc::write_file_atomic(o.image_out, d.image.data(), d.image.size());
    wrote.push_back(o.image_out + " (" + std::to_string(d.image.size()) + " bytes)");
  }
  if (!o.out.empty()) {
    sc_cal_t cal;
    sc::check(sc_image_decode(d.image.data(), d.image.size(), &cal), "device image",
              sc::ErrorCode::DeviceRefused);
    sc::ParamsFile f;
    sc_cal_to_params(&cal, &f.params);
    for (int i = 0; i < 3; ++i) f.params.field_bias_rad_s[i] = std::ldexp(d.field_bias_q22[i], -22);
    f.extra["provenance"] = {{"source", "read from " + port.text},
                             {"firmware", d.fw_version},
                             {"image_sequence", s.image_seq}};
    sc::save_params_file(o.out, f);
    wrote.push_back(o.out);
  }
  sc::cli::record_device(o.db, "read", port.text, d, {});  // before the commit: --db-required
  outputs.commit();
  for (const auto &w : wrote) std::printf("wrote %s\n", w.c_str());
}

const sc::cli::Registrar reg{
    "read", [](CLI::App &app) {
      static Opts o;
      auto *cmd = app.add_subcommand("read", "Read the sensor's identity, status and parameters");
      cmd->add_option(
             "--port", o.port,
             "can:IFACE | sim:PATH | i2c:/dev/i2c-N@0x68 | sim-i2c:PATH | dronecan:IFACE[,node=N]")
          ->required();
      cmd->add_option("--out", o.out, "save the parameters as JSON");
      cmd->add_option("--image-out", o.image_out, "save the binary image as read");
      sc::cli::add_db_options(cmd, o.db);
      cmd->callback([] { run(o); });
    }};

}  // namespace
