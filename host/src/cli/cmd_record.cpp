// strapcal record — record the sensor's sample stream to a session CSV (raw lsb columns, or
// compensated mps2 / rad_s columns).
#include <cstdio>
#include <string>

#include "cli/command.hpp"
#include "io/error.hpp"
#include "io/files.hpp"
#include "io/session_csv.hpp"
#include "transport/ops.hpp"

namespace {

struct Opts {
  std::string port, out, also_raw;
  double duration = 10;
  bool raw = false, comp = false;
};

const sc::cli::Registrar reg{
    "record", [](CLI::App &app) {
      static Opts o;
      auto *cmd = app.add_subcommand("record", "Record the sensor's sample stream to a CSV");
      cmd->add_option("--port", o.port, "can:IFACE | sim:PATH")->required();
      cmd->add_option("--duration", o.duration, "seconds to record")->required();
      cmd->add_option("--out", o.out, "session CSV to write")->required();
      auto *raw = cmd->add_flag("--raw", o.raw, "raw counts (lsb columns)");
      cmd->add_flag("--compensated", o.comp, "compensated output (mps2, rad_s; the default)")
          ->excludes(raw);
      cmd->add_option("--also-raw", o.also_raw,
                      "with --compensated: also write the raw samples of the same sequence "
                      "numbers to this CSV");
      cmd->callback([] {
        using namespace sc::transport;
        RecordOptions ro;
        ro.duration_s = o.duration;
        ro.compensated = !o.raw;
        if (o.raw && !o.also_raw.empty()) throw sc::Error("--also-raw needs --compensated");
        ro.also_raw_path = o.also_raw;
        const Recording r = record_stream(parse_port_uri(o.port), ro);
        sc::OutputTransaction outputs;  // the CSV and its raw pair: both or none
        const std::string note = std::string("strapcal record from ") + o.port + ", " +
                                 (ro.compensated ? "compensated" : "raw") + ", " +
                                 std::to_string(r.rate_hz) + " Hz";
        sc::write_session_csv(o.out, r.main, note);
        if (!o.also_raw.empty()) sc::write_session_csv(o.also_raw, r.raw, note + " (raw pair)");
        outputs.commit();
        if (r.restarted) {
          // A restarted stream is not a sequence wrap. The file ends with
          // the last sample before the restart; the command fails so that a script notices.
          char after[32];
          std::snprintf(after, sizeof after, "%.1f", r.restarted_after_s);
          throw sc::Error(sc::ErrorCode::Transport,
                          "the device's sample stream restarted " + std::string(after) +
                              " s into the recording (the device was reset or power-cycled, e.g. "
                              "by a flash from another client): " +
                              o.out + " ends with the " + std::to_string(r.main.samples.size()) +
                              " samples before the restart; record again");
        }
        std::printf("recorded %zu samples at %u Hz to %s\n", r.main.samples.size(), r.rate_hz,
                    o.out.c_str());
        if (r.missed > 0 || r.dropped > 0)
          std::fprintf(stderr,
                       "strapcal: warning: %llu samples missed (%llu incomplete): the reader "
                       "could not keep up or the bus lost frames\n",
                       static_cast<unsigned long long>(r.missed),
                       static_cast<unsigned long long>(r.dropped));
      });
    }};

}  // namespace
