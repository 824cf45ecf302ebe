// strapcal allan SESSION.csv --out ALLAN.csv [--plot ALLAN.svg] [--dense] [session input
// options, cli/session_input.hpp] — noise
// characterisation: overlapping Allan deviation of the six axes and the IEEE 952 terms.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include "io/constants.hpp"
#include "cli/command.hpp"
#include "cli/session_input.hpp"
#include "fit/detect.hpp"
#include "io/error.hpp"
#include "io/files.hpp"
#include "io/params_json.hpp"
#include "io/session_csv.hpp"
#include "noise/allan.hpp"
#include "report/plots.hpp"

namespace {

// Whether the session holds motions (rests and turns) rather than one rest: an Allan curve of
// such a session measures the motions. Two independent signs, either suffices:
//  - the static detector (fit/detect.hpp, no initial rest required) finds rests in two or more
//    orientations, or rests separated by more than max(1 s, 1 % of the session) of motion;
//  - the gyro: some 1 s mean of the rate vector differs from the median of those means by more
//    than kTurnRate_rad_s (a turn; a rest's bias drift stays far below). Needs SI gyro units.
// Returns "" at rest, else what was seen (stored in the Allan CSV as "# motion=").
constexpr double kTurnRate_rad_s = 0.1;  // 5.7 deg/s

std::string session_motion(const sc::Session &s, double gyr_w, std::string *not_checked) {
  std::string out;
  auto add = [&](const std::string &m) { out += (out.empty() ? "" : "; ") + m; };
  const std::size_t n = s.samples.size();
  const double dur = n > 1 ? s.samples.back().t_s - s.samples.front().t_s : 0.0;
  try {
    sc::fit::DetectOptions dopt;
    dopt.require_initial_rest = false;
    const sc::fit::Detection d = sc::fit::detect_static(s, dopt);
    double static_s = 0;
    for (const auto &iv : d.statics) static_s += static_cast<double>(iv.last - iv.first) * d.dt_s;
    const double moving_s = std::max(0.0, dur - static_s);
    char b[200];
    if (d.statics.empty()) {
      add("the static detector finds no rest");
    } else if (d.n_orientations >= 2 ||
               (d.statics.size() >= 2 && moving_s > std::max(1.0, 0.01 * dur))) {
      std::snprintf(b, sizeof b,
                    "%zu rests in %zu orientations with %.1f s of motion between them (static "
                    "detector)",
                    d.statics.size(), d.n_orientations, moving_s);
      add(b);
    }
  } catch (const sc::Error &e) {
    *not_checked = std::string("static detector: ") + e.what();
  }
  double f = 0;
  if (s.gyr_unit == sc::GyrUnit::Lsb)
    f = gyr_w;
  else
    f = sc::gyr_unit_to_rad_s(s.gyr_unit);
  if (f > 0 && dur > 2.0) {
    const std::size_t w = std::max<std::size_t>(
        1, static_cast<std::size_t>(std::lround(static_cast<double>(n - 1) / dur)));
    std::vector<std::array<double, 3>> means;
    for (std::size_t i = 0; i + w <= n; i += w) {
      std::array<double, 3> m{0, 0, 0};
      for (std::size_t k = i; k < i + w; ++k)
        for (int a = 0; a < 3; ++a) m[a] += s.samples[k].gyr[a];
      for (int a = 0; a < 3; ++a) m[a] *= f / static_cast<double>(w);
      means.push_back(m);
    }
    std::array<double, 3> med{};
    for (int a = 0; a < 3; ++a) {
      std::vector<double> v;
      v.reserve(means.size());
      for (const auto &m : means) v.push_back(m[a]);
      std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
      med[a] = v[v.size() / 2];
    }
    double worst = 0;
    for (const auto &m : means)
      worst = std::max(worst, std::hypot(m[0] - med[0], m[1] - med[1], m[2] - med[2]));
    if (worst > kTurnRate_rad_s) {
      char b[120];
      std::snprintf(b, sizeof b, "turns up to %.3g deg/s in 1 s means of the gyro",
                    worst * 180.0 / sc::kPi);
      add(b);
    }
  } else if (f <= 0) {
    if (!not_checked->empty()) *not_checked += "; ";
    *not_checked += "gyro in lsb without a weight: turn check skipped";
  }
  return out;
}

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
  auto r = sc::noise::analyse_session(s, opt, acc_w, gyr_w);
  std::string not_checked;
  r.motion = session_motion(s, gyr_w, &not_checked);
  if (!r.motion.empty())
    std::printf(
        "warning: the session has motions (%s): the Allan deviation then measures the motions, "
        "not only the sensor's noise (random walks orders of magnitude too large); record the "
        "sensor at rest. export --format kalibr refuses this result unless --force\n",
        r.motion.c_str());
  else if (!not_checked.empty())
    std::printf("note: motion check incomplete (%s)\n", not_checked.c_str());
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
          ->check(CLI::ExistingPath);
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
