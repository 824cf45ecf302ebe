// strapcal record --guide (record_guide.hpp; the view: guide/view.hpp).
#include "cli/record_guide.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <optional>

#include "guide/view.hpp"
#include "io/error.hpp"
#include "io/files.hpp"
#include "io/session_csv.hpp"
#include "transport/ops.hpp"

namespace sc::cli {

void parse_target_sigma(const std::vector<std::string> &kv, fit::VerdictTargets &o) {
  for (const auto &e : kv) {
    const auto eq = e.find('=');
    if (eq == std::string::npos)
      throw Error("--target-sigma: '" + e + "' is not KEY=VALUE (docs/guide.md)");
    const std::string k = e.substr(0, eq), val = e.substr(eq + 1);
    char *end = nullptr;
    const double x = std::strtod(val.c_str(), &end);
    if (val.empty() || *end != '\0' || !(x > 0) || !(x < 1e9))
      throw Error("--target-sigma " + k + ": '" + val + "' is not a positive number");
    if (k == "acc_bias_mps2")
      o.acc_bias_mps2 = x;
    else if (k == "acc_matrix_ppm")
      o.acc_matrix_ppm = x;
    else if (k == "gyr_matrix_ppm")
      o.gyr_matrix_ppm = x;
    else if (k == "gsens_dps_per_g")
      o.gsens_dps_per_g = x;
    else
      throw Error("--target-sigma: unknown term '" + k +
                  "' (acc_bias_mps2, acc_matrix_ppm, gyr_matrix_ppm, gsens_dps_per_g)");
  }
}

namespace {

std::string params_name(const std::string &csv) {
  const auto dot = csv.rfind('.');
  const auto slash = csv.rfind('/');
  const std::string stem = dot != std::string::npos && (slash == std::string::npos || dot > slash)
                               ? csv.substr(0, dot)
                               : csv;
  return stem + ".params.json";
}

}  // namespace

void run_guided_record(const GuidedRecordArgs &a0) {
  GuidedRecordArgs a = a0;
  parse_target_sigma(a.target_sigma, a.guide.verdict.target);
  if (!(a.duration_s > 0 && a.duration_s <= 24 * 3600))
    throw Error("--duration must be positive (at most 24 h)");
  const auto &tg = a.guide.verdict.target;
  if (!(tg.initial_rest_s >= 0 && tg.initial_rest_s <= 600) ||
      !(tg.min_hold_s > 0 && tg.min_hold_s <= 60) || tg.min_poses < 9 || tg.min_poses > 26)
    throw Error("--initial-rest 0..600 s, --hold 0..60 s, --min-poses 9..26");
  Session proto;
  proto.acc_unit = AccUnit::Lsb;
  proto.gyr_unit = GyrUnit::Lsb;
  proto.source = a.port;
  guide::Guide g(proto, a.guide);
  const bool tty = guide::ansi_terminal();
  const guide::ViewInfo vi{a.port, a.out, a.duration_s};
  std::optional<guide::Snapshot> prev;
  int last_w = 0, last_h = 0;
  auto refresh = [&]() {
    guide::Snapshot s = g.snapshot();
    if (tty) {
      int w = 0, h = 0;
      guide::terminal_size(w, h);
      const bool clear = w != last_w || h != last_h;
      last_w = w;
      last_h = h;
      std::fputs(guide::ansi_frame(guide::render_lines(s, a.guide, vi, w, h - 1), clear).c_str(),
                 stdout);
    } else {
      for (const auto &l : guide::event_lines(prev ? &*prev : nullptr, s, a.guide))
        std::printf("%s\n", l.c_str());
    }
    std::fflush(stdout);
    prev = s;
    return s;
  };
  transport::RecordOptions ro;
  ro.duration_s = std::min(a.duration_s + 5.0, 24.0 * 3600);  // wall-clock guard
  ro.compensated = false;
  auto last = std::chrono::steady_clock::now();
  bool target_stop = false;
  ro.on_sample = [&](const Sample &x) {
    g.push(x);
    if (x.t_s >= a.duration_s) return false;
    const auto now = std::chrono::steady_clock::now();
    if (now - last >= std::chrono::milliseconds(200)) {
      last = now;
      const guide::Snapshot s = refresh();
      if (s.n_jumps > 0) return false;  // the session is spoiled: stop and say so
      if (s.step == guide::Step::Done) {
        target_stop = true;
        return false;
      }
    }
    return true;
  };
  transport::Recording r;
  try {
    r = transport::record_stream(transport::parse_port_uri(a.port), ro);
  } catch (...) {
    if (tty) std::fputs("\n", stdout);
    throw;
  }
  const guide::Snapshot last_s = refresh();
  // The verdict of the whole recording, as `strapcal inspect` gives it for the file.
  const fit::Verdict v = g.finish();
  {
    OutputTransaction outputs;
    write_session_csv(
        a.out, r.main,
        "strapcal record --guide from " + a.port + ", raw, " + std::to_string(r.rate_hz) + " Hz");
    outputs.commit();
  }
  std::printf("\nrecorded %zu samples at %u Hz to %s (%s)\n", r.main.samples.size(), r.rate_hz,
              a.out.c_str(), target_stop ? "target met" : "end of --duration");
  std::fputs(fit::verdict_text(v).c_str(), stdout);
  if (last_s.n_jumps > 0)
    throw Error(ErrorCode::Transport,
                guide::jump_line(last_s).substr(2) + ": " + a.out +
                    " holds the samples recorded until it stopped; check the link (bus load, "
                    "adapter) and record "
                    "again (the verdict above is of a broken stream, not of the poses)");
  if (r.restarted)
    throw Error(ErrorCode::Transport,
                "the device's sample stream restarted during the recording: " + a.out +
                    " ends before the restart; record again");
  if (!v.target_met) {
    std::string why;
    for (const auto &m : v.missing) why += (why.empty() ? "" : "; ") + m;
    throw Error(ErrorCode::NotObservable, "the session did not meet its target in " +
                                              std::to_string(static_cast<long>(a.duration_s)) +
                                              " s: " + why + " (" + a.out +
                                              " was written: strapcal inspect shows it)");
  }
  std::string cmd = "strapcal fit " + a.out + " --out " + params_name(a.out);
  if (a.guide.verdict.gyr_lsb_rad_s > 0) {
    char b[64];
    std::snprintf(b, sizeof b, " --gyr-lsb %.9g", a.guide.verdict.gyr_lsb_rad_s);
    cmd += b;
  }
  std::printf("next: %s\n", cmd.c_str());
  std::printf("      (add --lat DEG --alt M, or --g MPS2, for your site)\n");
}

}  // namespace sc::cli
