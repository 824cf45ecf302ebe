// strapcal record — record the sensor's sample stream to a session CSV (raw lsb columns, or
// compensated mps2 / rad_s columns).
#include <cstdio>
#include <string>

#include "cli/command.hpp"
#include "cli/record_guide.hpp"
#include "io/error.hpp"
#include "io/files.hpp"
#include "io/session_csv.hpp"
#include "transport/ops.hpp"

namespace {

struct Opts {
  std::string port, out, also_raw;
  double duration = 10;
  bool raw = false, comp = false;
  bool guide = false;
  sc::cli::GuidedRecordArgs g;
};

const sc::cli::Registrar reg{
    "record", [](CLI::App &app) {
      static Opts o;
      auto *cmd = app.add_subcommand("record", "Record the sensor's sample stream to a CSV");
      cmd->add_option("--port", o.port, "can:IFACE | sim:PATH | dronecan:IFACE[,node=N] (RawIMU)")
          ->required();
      auto *dur = cmd->add_option("--duration", o.duration,
                                  "seconds to record (with --guide: at most, default 600)");
      cmd->add_option("--out", o.out, "session CSV to write")->required();
      auto *raw = cmd->add_flag("--raw", o.raw, "raw counts (lsb columns)");
      cmd->add_flag("--compensated", o.comp, "compensated output (mps2, rad_s; the default)")
          ->excludes(raw);
      cmd->add_option("--also-raw", o.also_raw,
                      "with --compensated: also write the raw samples of the same sequence "
                      "numbers to this CSV");
      auto &gt = o.g.guide.verdict.target;
      auto *guide =
          cmd->add_flag("--guide", o.guide,
                        "guided capture: a live view of what to do next, stops when the session "
                        "meets its target (raw counts; docs/guide.md)");
      cmd->add_option("--target-sigma", o.g.target_sigma,
                      "with --guide: KEY=VALUE 1-sigma targets (acc_bias_mps2, acc_matrix_ppm, "
                      "gyr_matrix_ppm, gsens_dps_per_g)")
          ->needs(guide);
      cmd->add_option("--min-poses", gt.min_poses, "with --guide: distinct poses (default 12)")
          ->needs(guide);
      cmd->add_option("--hold", gt.min_hold_s, "with --guide: seconds per pose (default 2)")
          ->needs(guide);
      cmd->add_option("--initial-rest", gt.initial_rest_s,
                      "with --guide: seconds of the initial rest (default 10)")
          ->needs(guide);
      cmd->add_option("--gyr-lsb", o.g.guide.verdict.gyr_lsb_rad_s,
                      "with --guide: gyro count weight, rad/s (default: estimated from the turns)")
          ->needs(guide);
      cmd->add_option("--gyr-range", o.g.guide.gyr_full_scale,
                      "with --guide: gyro full scale in counts (default 32768)")
          ->needs(guide);
      cmd->add_option("--max-temp-span", o.g.guide.max_temp_span_degc,
                      "with --guide: warn when the temperature spans more, degC (default 2)")
          ->needs(guide);
      cmd->callback([dur] {
        using namespace sc::transport;
        if (o.guide) {
          if (o.comp || !o.also_raw.empty())
            throw sc::Error("--guide records raw counts: without --compensated/--also-raw");
          o.g.port = o.port;
          o.g.out = o.out;
          if (dur->count() > 0) o.g.duration_s = o.duration;
          sc::cli::run_guided_record(o.g);
          return;
        }
        if (dur->count() == 0) throw CLI::RequiredError("--duration");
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
