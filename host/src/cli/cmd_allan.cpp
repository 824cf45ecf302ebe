// strapcal allan SESSION.csv --out ALLAN.csv [--plot ALLAN.svg] [--dense] [session input
// options, cli/session_input.hpp] — noise
// characterisation: overlapping Allan deviation of the six axes and the IEEE 952 terms.
#include <cmath>
#include <cstdio>

#include "cli/command.hpp"
#include "cli/session_input.hpp"
#include "io/error.hpp"
#include "io/files.hpp"
#include "io/params_json.hpp"
#include "io/session_csv.hpp"
#include "noise/allan.hpp"
#include "report/plots.hpp"

namespace {

struct Opts {
  std::string session, out, plot, params;
  sc::cli::SessionInput input;
  bool dense = false;
  double acc_lsb = 0, gyr_lsb = 0, confidence = 0.683;
};

void run(const Opts &o) {
  if (!(o.confidence > 0 && o.confidence < 1)) throw sc::Error("--confidence must be in (0, 1)");
  double acc_w = o.acc_lsb, gyr_w = o.gyr_lsb;
  if (!o.params.empty()) {
    const auto pf = sc::load_params_file(o.params);
    if (acc_w <= 0) acc_w = pf.params.acc.lsb_weight;
    if (gyr_w <= 0) gyr_w = pf.params.gyr.lsb_weight;
  }
  std::string summary;
  const sc::Session s = sc::cli::load_session(o.session, o.input, &summary);
  std::fputs(summary.c_str(), stdout);
  if (s.time.gaps > 0)
    std::printf(
        "warning: %zu time gaps (about %zu samples dropped): the Allan deviation assumes uniform "
        "sampling, so taus spanning a gap are slightly biased\n",
        s.time.gaps, s.time.dropped);
  sc::noise::AllanOptions opt;
  opt.spacing = o.dense ? sc::noise::TauSpacing::Dense : sc::noise::TauSpacing::Octave;
  opt.confidence = o.confidence;
  const auto r = sc::noise::analyse_session(s, opt, acc_w, gyr_w);
  // Plot first: a failing gnuplot must not leave a CSV that looks like a complete run.
  if (!o.plot.empty()) sc::report::write_allan_svg(o.plot, r);
  sc::write_file_atomic(o.out, sc::noise::allan_to_csv(r));
  std::printf("%s: %zu samples at %.6g Hz, %zu taus per axis\n", o.session.c_str(), r.n_samples,
              r.rate_hz, r.curves.empty() ? std::size_t{0} : r.curves[0].points.size());
  for (const auto &c : r.curves) {
    const auto &t = c.terms;
    auto show = [](const char *sym, const sc::noise::NoiseTerm &nt) {
      if (nt.found)
        std::printf("  %s %.4g [%.3g..%.3g] %s", sym, nt.value, nt.lo, nt.hi, nt.unit.c_str());
      else
        std::printf("  %s -", sym);
    };
    std::printf("%s (%s):", c.name.c_str(), c.unit.c_str());
    show("N", t.random_walk);
    show("B", t.bias_instability);
    show("K", t.rate_random_walk);
    show("Q", t.quantization);
    show("R", t.rate_ramp);
    std::printf("\n");
  }
  if (r.curves.size() == 6 && (r.curves[0].unit == "lsb" || r.curves[3].unit == "lsb"))
    std::printf(
        "note: lsb columns analysed in lsb; give --params or --acc-lsb-mps2/--gyr-lsb-rad-s "
        "for SI units (needed by the Kalibr export)\n");
  std::printf("wrote %s%s%s\n", o.out.c_str(), o.plot.empty() ? "" : " and ", o.plot.c_str());
}

const sc::cli::Registrar reg{
    "allan", [](CLI::App &app) {
      static Opts o;
      auto *cmd = app.add_subcommand(
          "allan",
          "Overlapping Allan deviation of a (static) session and the IEEE 952 noise terms");
      cmd->add_option("session", o.session,
                      "session CSV, or a recording read with the session input options (sensor "
                      "at rest)")
          ->required()
          ->check(CLI::ExistingFile);
      sc::cli::add_session_input_options(cmd, o.input);
      cmd->add_option("--out", o.out, "Allan CSV to write (docs/allan.md)")->required();
      cmd->add_option("--plot", o.plot, "also write the log-log plot as SVG (needs gnuplot)");
      cmd->add_flag("--dense", o.dense, "8 taus per octave instead of 1");
      cmd->add_option("--params", o.params,
                      "take the nominal lsb weights of lsb columns from this parameter set")
          ->check(CLI::ExistingFile);
      cmd->add_option("--acc-lsb-mps2", o.acc_lsb, "nominal accelerometer weight, m/s^2 per lsb");
      cmd->add_option("--gyr-lsb-rad-s", o.gyr_lsb, "nominal gyro weight, rad/s per lsb");
      cmd->add_option("--confidence", o.confidence,
                      "two-sided level of the intervals (default 0.683 = 1 sigma)");
      cmd->callback([] { run(o); });
    }};

}  // namespace
