#include "report/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <sstream>

#include "io/error.hpp"
#include "io/files.hpp"
#include "report/gnuplot.hpp"
#include "report/plots.hpp"
#include "sc/host_version.hpp"
#include "report/html.hpp"
#include "io/printf.hpp"

namespace sc::report {

namespace {

const char *kAxisColour[3] = {"#d62728", "#2ca02c", "#1f77b4"};
const char *kAxisName[3] = {"x", "y", "z"};

// Data value for gnuplot: NaN is written as "nan" (set datafile missing 'nan').
std::string gv(double v) {
  if (!std::isfinite(v)) return "nan";
  char b[40];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

// |v| for a log axis; exact zeros are missing points rather than a made-up floor.
double logv(double v) { return v == 0 ? NAN : std::fabs(v); }

const char *kCommon =
    "set datafile missing 'nan'\n"
    "set grid lc rgb '#d0d0d0'\n"
    "set key outside right top vertical box\n"
    "set border lw 1\n";

std::string poses_plot(Gnuplot &gp, const std::vector<StaticPose> &poses) {
  std::ostringstream d;
  for (const auto &p : poses)
    d << p.index << " " << gv(logv(p.g_err_before_mps2)) << " " << gv(logv(p.g_err_after_mps2))
      << " " << gv(p.temp_degc) << "\n";
  const std::string f = gp.data("poses.dat", d.str());
  std::ostringstream c;
  c << kCommon << "set title 'Gravity-magnitude error of each static pose'\n"
    << "set xlabel 'static pose'\nset ylabel '| |a| - g |  (m/s^2)'\n"
    << "set logscale y\nset format y '10^{%L}'\n"
    << "set y2label 'temperature (degC)'\nset y2tics\nset ytics nomirror\n"
    << "plot " << f
    << " using 1:2 with linespoints pt 7 ps 0.8 lc rgb '#ff7f0e' title 'before (nominal "
       "weights)', "
    << f << " using 1:3 with linespoints pt 5 ps 0.8 lc rgb '#1f77b4' title 'after the fit', " << f
    << " using 1:4 axes x1y2 with points pt 1 ps 0.6 lc rgb '#7f7f7f' title 'temperature'\n";
  return gp.svg(c.str());
}

std::string motions_plot(Gnuplot &gp, const std::vector<Motion> &motions) {
  std::ostringstream d;
  for (const auto &m : motions)
    d << m.index << " " << gv(logv(m.dir_err_before_deg)) << " " << gv(logv(m.dir_err_after_deg))
      << "\n";
  const std::string f = gp.data("motions.dat", d.str());
  std::ostringstream c;
  c << kCommon << "set title 'Gravity-direction error after each motion'\n"
    << "set xlabel 'motion'\nset ylabel 'angle (deg)'\n"
    << "set logscale y\nset format y '10^{%L}'\n"
    << "plot " << f
    << " using 1:2 with linespoints pt 7 ps 0.8 lc rgb '#ff7f0e' title 'before (nominal "
       "weights)', "
    << f << " using 1:3 with linespoints pt 5 ps 0.8 lc rgb '#1f77b4' title 'after the fit'\n";
  return gp.svg(c.str());
}

bool has_points(const TempDependence &t) {
  for (const auto &a : t.axes)
    if (!a.temp_degc.empty()) return true;
  return false;
}

std::string temp_plot(Gnuplot &gp, const TempDependence &t, int n) {
  std::ostringstream c;
  c << kCommon << "set title " << gp_quote(t.title + " against temperature") << "\n"
    << "set xlabel 'temperature (degC)'\nset ylabel " << gp_quote(t.title + " (" + t.unit + ")")
    << "\nset key outside right top\n";
  std::vector<std::string> items;
  double lo = t.t_min_degc, hi = t.t_max_degc;
  for (const auto &a : t.axes)
    for (double T : a.temp_degc)
      if (std::isfinite(T)) lo = std::min(lo, T), hi = std::max(hi, T);
  c << "set xrange [" << gv(lo - 2) << ":" << gv(hi + 2) << "]\n";
  c << "set arrow from " << gv(t.t_ref_degc) << ", graph 0 to " << gv(t.t_ref_degc)
    << ", graph 1 nohead dt 3 lc rgb '#999999'\n";
  for (int k = 0; k < 3; ++k) {
    const auto &a = t.axes[static_cast<std::size_t>(k)];
    if (!a.temp_degc.empty()) {
      std::ostringstream d;
      for (std::size_t i = 0; i < a.temp_degc.size() && i < a.value.size(); ++i)
        d << gv(a.temp_degc[i]) << " " << gv(a.value[i]) << "\n";
      const std::string f = gp.data("temp" + std::to_string(n) + kAxisName[k] + ".dat", d.str());
      items.push_back(f + " using 1:2 with points pt 7 ps 0.7 lc rgb '" + kAxisColour[k] +
                      "' title '" + kAxisName[k] + " data'");
    }
    if (!a.coeffs.empty()) {
      std::ostringstream fx;
      fx << "(0";
      for (std::size_t j = 0; j < a.coeffs.size(); ++j)
        fx << " + (" << gv(a.coeffs[j]) << ")*(x-(" << gv(t.t_ref_degc) << "))**" << j;
      fx << ")";
      items.push_back("[" + gv(t.t_min_degc) + ":" + gv(t.t_max_degc) + "] " + fx.str() +
                      " with lines lw 2 lc rgb '" + kAxisColour[k] + "' title '" + kAxisName[k] +
                      " fit'");
    }
  }
  if (items.empty()) return "";
  c << "plot ";
  // Data first: a function with its own sampling range "[a:b] f(x)" may not come first (it
  // would read as the plot's global range), unless it carries the keyword "sample".
  std::stable_partition(items.begin(), items.end(),
                        [](const std::string &it) { return it.empty() || it[0] != '['; });
  if (items[0][0] == '[') items[0] = "sample " + items[0];
  for (std::size_t i = 0; i < items.size(); ++i) c << (i ? ", " : "") << items[i];
  c << "\n";
  return gp.svg(c.str());
}

// A thermal ramp axis: heating and cooling runs, the single fitted curve, and the held-out
// residuals on the right-hand axis.
std::string thermal_plot(Gnuplot &gp, const ThermalRampAxis &a, int n) {
  std::ostringstream c;
  c << kCommon << "set title " << gp_quote(a.title + " against temperature (thermal ramps)")
    << "\nset xlabel 'temperature (degC)'\nset ylabel " << gp_quote("change (" + a.unit + ")")
    << "\nset y2label " << gp_quote("held-out residual (" + a.unit + ")")
    << "\nset ytics nomirror\nset y2tics\nset key outside right top\n";
  c << "set xrange [" << gv(a.t_min_degc - 2) << ":" << gv(a.t_max_degc + 2) << "]\n";
  std::vector<std::string> items;
  auto series = [&](const std::vector<double> &T, const std::vector<double> &v,
                    const std::string &file, const std::string &style) {
    if (T.empty()) return;
    std::ostringstream d;
    for (std::size_t i = 0; i < T.size() && i < v.size(); ++i)
      d << gv(T[i]) << " " << gv(v[i]) << "\n";
    items.push_back(gp.data(file + std::to_string(n) + ".dat", d.str()) + " " + style);
  };
  series(a.heat_temp_degc, a.heat_value, "heat",
         "using 1:2 axes x1y1 with points pt 7 ps 0.5 lc rgb '#d62728' title 'heating'");
  series(a.cool_temp_degc, a.cool_value, "cool",
         "using 1:2 axes x1y1 with points pt 7 ps 0.5 lc rgb '#1f77b4' title 'cooling'");
  series(a.heldout_temp_degc, a.heldout_resid, "heldout",
         "using 1:2 axes x1y2 with points pt 1 ps 0.5 lc rgb '#888888' title 'held-out residual'");
  if (items.empty()) return "";
  if (!a.coeffs.empty()) {
    std::ostringstream fx;
    fx << "(0";
    for (std::size_t j = 1; j < a.coeffs.size(); ++j)
      fx << " + (" << gv(a.coeffs[j]) << ")*(x-(" << gv(a.t_ref_degc) << "))**" << j;
    fx << ")";
    items.push_back("[" + gv(a.t_min_degc) + ":" + gv(a.t_max_degc) + "] " + fx.str() +
                    " axes x1y1 with lines lw 2 lc rgb '#222222' title 'fitted curve'");
  }
  c << "plot ";
  for (std::size_t i = 0; i < items.size(); ++i) c << (i ? ", " : "") << items[i];
  c << "\n";
  return gp.svg(c.str());
}

void figure(std::ostringstream &h, const std::string &name, const std::string &svg_doc,
            const std::string &caption) {
  h << "<figure class=\"plot\" data-plot=\"" << html_escape(name) << "\">\n"
    << inline_svg(svg_doc, name + "_") << "\n<figcaption>" << html_escape(caption)
    << "</figcaption></figure>\n";
}

void not_available(std::ostringstream &h, const std::string &what) {
  h << "<p class=\"na\">Not available: " << html_escape(what) << "</p>\n";
}

std::string now_utc() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[40];
  std::strftime(b, sizeof b, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return b;
}

const char *kStyle = R"(
body { font-family: sans-serif; margin: 2em auto; max-width: 1000px; color: #222; }
h1 { font-size: 1.6em; } h2 { border-bottom: 1px solid #ccc; padding-bottom: 0.2em; }
table { border-collapse: collapse; margin: 0.5em 0; }
td, th { border: 1px solid #ccc; padding: 0.2em 0.6em; text-align: left; }
td.num { text-align: right; font-family: monospace; }
figure.plot { margin: 1em 0; } figure.plot svg { width: 100%; height: auto; }
figcaption { font-size: 0.9em; color: #555; }
.warn { background: #fff4e0; border-left: 4px solid #f0a000; padding: 0.4em 0.8em; }
.na { color: #888; font-style: italic; }
.notfound { color: #888; }
)";

// The Allan section: the plots of both triads and the table of the fitted noise terms.
void allan_section(std::ostringstream &h, Gnuplot &gp,
                   const std::optional<sc::noise::AllanResult> &allan) {
  h << "<h2 id=\"allan\">Noise (Allan deviation)</h2>\n";
  if (!allan) {
    not_available(h, "no Allan analysis given (strapcal allan)");
  } else {
    const auto &a = *allan;
    h << "<p>" << html_escape(a.source) << ": " << a.n_samples << " samples at "
      << text::g(a.rate_hz, 6, "n/a") << " Hz. Intervals: " << html_escape(a.edf_method)
      << ".</p>\n";
    for (const char *triad : {"acc", "gyr"}) {
      const std::string cmd = allan_plot_commands(gp, a, triad);
      if (cmd.empty()) continue;
      figure(h, std::string("allan_") + triad, gp.svg(cmd, 900, 520),
             std::string(triad[0] == 'a' ? "Accelerometer" : "Gyroscope") +
                 ": overlapping Allan deviation with its confidence intervals (points) and the "
                 "fitted IEEE Std 952 noise terms (dashed lines).");
    }
    h << "<table class=\"terms\">\n<tr><th>axis</th><th>term</th><th>value</th><th>interval</th>"
         "<th>unit</th><th>note</th></tr>\n";
    const char *names[5] = {"quantization Q", "random walk N (ARW/VRW)", "bias instability B",
                            "rate random walk K", "rate ramp R"};
    for (const auto &cv : a.curves) {
      const sc::noise::NoiseTerm *ts[5] = {&cv.terms.quantization, &cv.terms.random_walk,
                                           &cv.terms.bias_instability, &cv.terms.rate_random_walk,
                                           &cv.terms.rate_ramp};
      for (int k = 0; k < 5; ++k) {
        const auto &t = *ts[k];
        h << "<tr" << (t.found ? "" : " class=\"notfound\"") << "><td>" << html_escape(cv.name)
          << "</td><td>" << names[k] << "</td><td class=\"num\">"
          << (t.found ? text::g(t.value, 4, "n/a") : "not found") << "</td><td class=\"num\">"
          << (std::isfinite(t.lo) ? text::g(t.lo, 3, "n/a") + " .. " + text::g(t.hi, 3, "n/a") : "")
          << "</td><td>" << html_escape(t.unit) << "</td><td>" << html_escape(t.note)
          << "</td></tr>\n";
      }
    }
    h << "</table>\n";
  }
}

// The rate table's gyro terms beside the hand turns' (only when a comparison was given).
void comparison_section(std::ostringstream &h, const ReportInput &in) {
  if (in.gyro_comparison.empty()) return;
  h << "<h2 id=\"rate-table\">Rate table against hand turns</h2>\n<p>"
    << html_escape(in.comparison_note) << "</p>\n";
  h << "<table class=\"params compare\">\n<tr><th>gyro term</th><th>rate table</th>"
       "<th>1-sigma</th><th>hand turns</th><th>1-sigma</th><th>sigma ratio</th>"
       "<th>unit</th></tr>\n";
  for (const auto &c : in.gyro_comparison)
    h << "<tr><td>" << html_escape(c.name) << "</td><td class=\"num\">"
      << text::g(c.value, 8, "n/a") << "</td><td class=\"num\">" << text::g(c.sigma, 3, "n/a")
      << "</td><td class=\"num\">" << text::g(c.hand_value, 8, "n/a") << "</td><td class=\"num\">"
      << text::g(c.hand_sigma, 3, "n/a") << "</td><td class=\"num\">"
      << (c.sigma > 0 ? text::g(c.hand_sigma / c.sigma, 3, "n/a") : std::string("n/a"))
      << "</td><td>" << html_escape(c.unit) << "</td></tr>\n";
  h << "</table>\n";
}

}  // namespace

std::string render_report(const ReportInput &in) {
  Gnuplot gp;
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>"
    << html_escape(in.title) << "</title>\n<style>" << kStyle << "</style>\n</head>\n<body>\n";
  h << "<h1>" << html_escape(in.title) << "</h1>\n<table class=\"meta\">\n";
  auto row = [&](const std::string &k, const std::string &v) {
    h << "<tr><th>" << html_escape(k) << "</th><td>" << html_escape(v) << "</td></tr>\n";
  };
  row("sensor serial", in.serial.empty() ? "(none)" : in.serial);
  row("session", in.session_source.empty() ? "(none)" : in.session_source);
  row("tool",
      "strapcal " + (in.tool_version.empty() ? std::string(sc::kToolVersion) : in.tool_version));
  row("generated", now_utc());
  for (const auto &kv : in.summary) row(kv.first, kv.second);
  h << "</table>\n";

  h << "<h2 id=\"warnings\">Warnings</h2>\n";
  if (in.warnings.empty()) {
    h << "<p>None.</p>\n";
  } else {
    h << "<div class=\"warn\"><ul>\n";
    for (const auto &w : in.warnings) h << "<li>" << html_escape(w) << "</li>\n";
    h << "</ul></div>\n";
  }

  h << "<h2 id=\"poses\">Static poses</h2>\n";
  if (in.poses.empty())
    not_available(h, "no static poses in the input");
  else
    figure(h, "poses", poses_plot(gp, in.poses),
           "Magnitude of the specific force minus local gravity in each static pose, with the "
           "nominal weights only (before) and with the fitted model (after); grey: temperature.");

  h << "<h2 id=\"motions\">Motions</h2>\n";
  if (in.motions.empty())
    not_available(h, "no motions in the input");
  else
    figure(h, "motions", motions_plot(gp, in.motions),
           "Angle between the gravity direction measured in the next pose and the one carried "
           "through the motion by the integrated gyro rate.");

  h << "<h2 id=\"temperature\">Temperature dependence</h2>\n";
  int tn = 0;
  for (const auto &t : in.temperature) {
    const std::string svg = temp_plot(gp, t, tn);
    const std::string name = "temp" + std::to_string(tn++);
    if (svg.empty())
      not_available(h, t.title + ": no data");
    else
      figure(
          h, name, svg,
          t.title + ": " +
              (has_points(t)
                   ? (t.points_note.empty() ? std::string("points: measured") : t.points_note) +
                         "; "
                   : std::string()) +
              "lines: the fitted polynomial about T_ref = " + text::fixed(t.t_ref_degc, 1, "n/a") +
              " degC over the calibrated range " + text::fixed(t.t_min_degc, 1, "n/a") + ".." +
              text::fixed(t.t_max_degc, 1, "n/a") + " degC.");
  }
  if (in.temperature.empty()) not_available(h, "no temperature terms in the input");
  if (!in.thermal.empty()) {
    h << "<h2 id=\"thermal\">Thermal ramps</h2>\n";
    int k = 0;
    for (const auto &a : in.thermal) {
      const std::string svg = thermal_plot(gp, a, k);
      const std::string name = "thermal" + std::to_string(k++);
      if (svg.empty())
        not_available(h, a.title + ": no data");
      else
        figure(h, name, svg,
               a.title +
                   ": the ramps' runs by leg (each minus its ramp's constant), the curve "
                   "the firmware gets about T_ref = " +
                   text::fixed(a.t_ref_degc, 1, "n/a") +
                   " degC, and each run's residual when its temperature bin was held out. " +
                   a.caption);
    }
  }

  allan_section(h, gp, in.allan);
  comparison_section(h, in);

  h << "<h2 id=\"params\">Parameters</h2>\n";
  if (in.params.empty()) {
    not_available(h, "no parameter table in the input");
  } else {
    h << "<table class=\"params\">\n<tr><th>parameter</th><th>value</th><th>1-sigma</th>"
         "<th>unit</th></tr>\n";
    for (const auto &p : in.params)
      h << "<tr><td>" << html_escape(p.name) << "</td><td class=\"num\">"
        << text::g(p.value, 8, "n/a") << "</td><td class=\"num\">"
        << (std::isfinite(p.sigma) && p.sigma >= 0 ? text::g(p.sigma, 3, "n/a") : "n/a")
        << "</td><td>" << html_escape(p.unit) << "</td></tr>\n";
    h << "</table>\n";
  }
  h << "</body>\n</html>\n";
  return h.str();
}

void write_report(const std::string &path, const ReportInput &in) {
  const std::string html = render_report(in);
  write_file_atomic(path, html);
}

}  // namespace sc::report
