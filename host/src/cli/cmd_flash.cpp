// strapcal flash — write a parameter set to the sensor: session, unlock, write, read back,
// compare, commit (reset) and read again. Exit 0 only when the read-back matched.
#include <unistd.h>

#include <cstdio>
#include <string>

#include "cli/command.hpp"
#include "cli/db_device.hpp"
#include "io/error.hpp"
#include "transport/ops.hpp"
#include "transport/uds_client.hpp"

namespace {

struct Opts {
  std::string input, port, key_file, reset_gpio;
  bool no_reset = false, any_serial = false, stats = false;
  sc::cli::DbOptions db;
};

void run(const Opts &o) {
  using namespace sc::transport;
  const PortUri port = parse_port_uri(o.port);
  const auto image = load_image_or_params(o.input);
  FlashOptions fo;
  fo.secret = load_key_file(o.key_file);
  fo.reset = !o.no_reset;
  fo.any_serial = o.any_serial;
  if (!o.reset_gpio.empty()) fo.reset_gpio = parse_gpio_spec(o.reset_gpio);
  const bool tty = ::isatty(STDERR_FILENO) == 1;
  if (tty) {
    fo.progress = [](const std::string &stage, std::size_t done, std::size_t total) {
      const int width = 30;
      const int fill = total ? static_cast<int>(width * done / total) : width;
      std::fprintf(stderr, "\r%-8s [%.*s%*s] %3d%%", stage.c_str(), fill,
                   "##############################", width - fill, "",
                   total ? static_cast<int>(100 * done / total) : 100);
      if (stage == "done") std::fprintf(stderr, "\n");
      std::fflush(stderr);
    };
  }
  const FlashResult r = flash_image(port, image, fo);
  std::printf("flashed %zu bytes to %s: read-back matched%s (store sequence %u, %.2f s)\n",
              image.size(), port.text.c_str(), fo.reset ? ", and again after the reset" : "",
              r.image_seq, r.seconds);
  if (o.stats)
    std::printf("frames %llu (sent %llu, received %llu), ISO-TP minimum %llu\n",
                static_cast<unsigned long long>(r.frames.tx_frames) +
                    static_cast<unsigned long long>(r.frames.rx_frames),
                static_cast<unsigned long long>(r.frames.tx_frames),
                static_cast<unsigned long long>(r.frames.rx_frames),
                static_cast<unsigned long long>(r.frames_min));
  sc::cli::record_device_read_back(o.db, "flash", port,
                                   {{"verified", r.verified}, {"flashed_bytes", image.size()}});
}

const sc::cli::Registrar reg{
    "flash", [](CLI::App &app) {
      static Opts o;
      auto *cmd = app.add_subcommand(
          "flash", "Write PARAMS.json or IMAGE.bin to the sensor, verify it, commit (reset)");
      cmd->add_option("input", o.input, "parameter set (JSON) or binary image")
          ->required()
          ->check(CLI::ExistingFile);
      cmd->add_option("--port", o.port,
                      "can:IFACE[,tx=0x7E0,rx=0x7E8] | sim:PATH | i2c:/dev/i2c-N@0x68 | "
                      "sim-i2c:PATH")
          ->required();
      cmd->add_option("--key-file", o.key_file, "device secret: 32 hex characters")
          ->required()
          ->check(CLI::ExistingFile);
      cmd->add_option("--reset-gpio", o.reset_gpio,
                      "pulse this GPIO (CHIP:LINE, libgpiod) to reset the sensor after the "
                      "commit instead of ECUReset");
      cmd->add_flag("--no-reset", o.no_reset, "do not reset after writing (no second check)");
      cmd->add_flag("--any-serial,--force", o.any_serial,
                    "allow an image whose serial differs from the device's");
      cmd->add_flag("--stats", o.stats, "print the CAN frame counts of the transfer");
      sc::cli::add_db_options(cmd, o.db);
      cmd->callback([] { run(o); });
    }};

}  // namespace
