// strapcal host — the lot report of `strapcal batch` (lot_report.hpp). It uses the report's
// gnuplot helpers (gnuplot.hpp) and follows report.cpp's page layout.
#include "report/lot_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <sstream>

#include "io/files.hpp"
#include "report/gnuplot.hpp"
#include "sc/host_version.hpp"
#include "report/html.hpp"
#include "io/printf.hpp"

namespace sc::report {
namespace {

double median(std::vector<double> x) {
  if (x.empty()) return 0;
  std::sort(x.begin(), x.end());
  const std::size_t n = x.size();
  return n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
}

const char *kStyle = R"(
body { font-family: sans-serif; margin: 2em auto; max-width: 1000px; color: #222; }
h1 { font-size: 1.6em; } h2 { border-bottom: 1px solid #ccc; padding-bottom: 0.2em; }
table { border-collapse: collapse; margin: 0.5em 0; }
td, th { border: 1px solid #ccc; padding: 0.2em 0.6em; text-align: left; }
td.num { text-align: right; font-family: monospace; }
figure.plot { margin: 1em 0; } figure.plot svg { width: 100%; height: auto; }
figcaption { font-size: 0.9em; color: #555; }
.fail { background: #fde0e0; } .pass { background: #e6f6e6; }
.warn { background: #fff4e0; border-left: 4px solid #f0a000; padding: 0.4em 0.8em; }
)";

// Whether parameter k is exactly 0 in every fitted unit (held at 0 by the model: nothing to
// plot, e.g. acc.m.i.j above the diagonal, K2 and G2 of a lot fitted without them).
bool always_zero(const LotInput &in, std::size_t k) {
  for (const auto &u : in.units)
    if (u.fitted && u.values[k] != 0) return false;
  return true;
}

// The x axis of a plot over the units: labelled by serial.
std::string unit_axis(const LotInput &in) {
  const double n = static_cast<double>(in.units.size());
  std::string c = "set xlabel 'unit (serial)'\nset xrange [-0.5:" + text::g(n - 0.5, 6) + "]\n";
  if (in.units.size() > 12) c += "set xtics rotate by -60\n";
  return c;
}

// Units (fitted) on x (their serials), one series per parameter ks, (value - offset) * scale,
// with the limits of each drawn as dashed lines.
std::string group_plot(Gnuplot &gp, const LotInput &in, const std::vector<std::size_t> &ks,
                       const std::string &title, const std::string &ylabel, double offset,
                       double scale) {
  std::ostringstream d;
  for (std::size_t u = 0; u < in.units.size(); ++u) {
    if (!in.units[u].fitted) continue;
    d << u;
    for (std::size_t k : ks) d << ' ' << text::g((in.units[u].values[k] - offset) * scale, 12);
    d << " \"" << in.units[u].serial << "\"\n";
  }
  const std::string f = gp.data(
      "group" + std::to_string(ks.front()) + "_" + std::to_string(ks.size()) + ".dat", d.str());
  std::ostringstream c;
  c << "set title " << gp_quote(title) << "\n"
    << unit_axis(in) << "set ylabel " << gp_quote(ylabel)
    << "\nset grid\nset key outside right\nset offsets 0, 0, graph 0.05, graph 0.05\nplot ";
  const std::size_t label_col = ks.size() + 2;
  for (std::size_t i = 0; i < ks.size(); ++i)
    c << (i ? ", " : "") << f << " using 1:" << i + 2
      << (i ? "" : ":xtic(" + std::to_string(label_col) + ")") << " with points pt 7 title "
      << gp_quote(in.params[ks[i]].name);
  std::vector<double> drawn;
  for (std::size_t k : ks)
    for (double lim : {in.params[k].limit_min, in.params[k].limit_max}) {
      if (std::isnan(lim)) continue;
      const double y = (lim - offset) * scale;
      if (std::find(drawn.begin(), drawn.end(), y) != drawn.end()) continue;
      drawn.push_back(y);
      c << ", " << text::g(y, 12) << " with lines dt 2 lw 2 lc rgb '#d62728' title "
        << gp_quote(drawn.size() == 1 ? "limit" : "");
    }
  c << "\n";
  return gp.svg(c.str(), 900, 320);
}

std::string residual_plot(Gnuplot &gp, const LotInput &in) {
  std::ostringstream d;
  for (std::size_t u = 0; u < in.units.size(); ++u)
    if (in.units[u].fitted)
      d << u << ' ' << text::g(in.units[u].g_rms_after_mps2, 9) << " \"" << in.units[u].serial
        << "\"\n";
  const std::string f = gp.data("residual.dat", d.str());
  return gp.svg("set title 'gravity magnitude rms after calibration'\n" + unit_axis(in) +
                    "set ylabel '|a| - g rms (m/s^2)'\nset grid\nset style fill solid 0.6\n"
                    "set boxwidth 0.8\nset yrange [0:*]\nplot " +
                    f + " using 1:2:xtic(3) with boxes notitle\n",
                900, 300);
}

std::string now_utc() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[40];
  std::strftime(b, sizeof b, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return b;
}

}  // namespace

std::vector<std::size_t> lot_outliers(const LotInput &in, std::size_t k) {
  std::vector<double> x;
  std::vector<std::size_t> idx;
  for (std::size_t u = 0; u < in.units.size(); ++u)
    if (in.units[u].fitted) {
      x.push_back(in.units[u].values[k]);
      idx.push_back(u);
    }
  std::vector<std::size_t> out;
  if (x.size() < 3) return out;
  const double med = median(x);
  std::vector<double> dev;
  dev.reserve(x.size());
  for (double v : x) dev.push_back(std::abs(v - med));
  const double mad = 1.4826 * median(dev);
  if (!(mad > 0)) return out;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (std::abs(x[i] - med) / mad > kOutlierRobustZ) out.push_back(idx[i]);
  return out;
}

std::string render_lot_report(const LotInput &in) {
  Gnuplot gp;
  std::ostringstream h;
  std::size_t nfit = 0, npass = 0;
  for (const auto &u : in.units) {
    nfit += u.fitted;
    npass += u.fitted && u.failures.empty();
  }
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>"
    << html_escape(in.title) << "</title>\n<style>" << kStyle << "</style>\n</head>\n<body>\n<h1>"
    << html_escape(in.title) << "</h1>\n<table class=\"meta\">\n";
  auto row = [&](const std::string &k, const std::string &v) {
    h << "<tr><th>" << html_escape(k) << "</th><td>" << html_escape(v) << "</td></tr>\n";
  };
  row("sessions", in.source);
  row("units", std::to_string(in.units.size()) + " (" + std::to_string(nfit) + " fitted, " +
                   std::to_string(npass) + " pass, " + std::to_string(in.units.size() - npass) +
                   " fail)");
  row("limits", in.limits.empty() ? "(none: every fitted unit passes)" : in.limits);
  row("tool", std::string("strapcal ") + sc::kToolVersion);
  row("generated", now_utc());
  h << "</table>\n";

  h << "<h2 id=\"units\">Units</h2>\n<table>\n<tr><th>#</th><th>serial</th><th>session</th>"
       "<th>|a|-g rms after, m/s^2</th><th>direction rms after, deg</th><th>rest rate rms "
       "after, deg/h</th><th>result</th></tr>\n";
  for (std::size_t u = 0; u < in.units.size(); ++u) {
    const auto &x = in.units[u];
    const bool pass = x.fitted && x.failures.empty();
    h << "<tr class=\"" << (pass ? "pass" : "fail") << "\"><td>" << u << "</td><td>"
      << html_escape(x.serial) << "</td><td>" << html_escape(x.session) << "</td>";
    if (x.fitted)
      h << "<td class=\"num\">" << text::g(x.g_rms_after_mps2, 4) << "</td><td class=\"num\">"
        << text::g(x.dir_rms_after_deg, 4) << "</td><td class=\"num\">"
        << text::g(x.rest_rate_rms_after_dph, 4) << "</td>";
    else
      h << "<td colspan=\"3\">not fitted: " << html_escape(x.error) << "</td>";
    std::string res = pass ? "pass" : "FAIL";
    for (const auto &f : x.failures) res += "; " + f;
    h << "<td>" << html_escape(res) << "</td></tr>\n";
  }
  h << "</table>\n";

  h << "<h2 id=\"residuals\">Residual after calibration</h2>\n";
  if (nfit > 0)
    h << "<figure class=\"plot\" data-plot=\"residual\">\n"
      << inline_svg(residual_plot(gp, in), "residual_")
      << "\n<figcaption>|a| - g rms over the static poses of each unit's own session, after "
         "calibration</figcaption></figure>\n";

  h << "<h2 id=\"distributions\">Parameters across the lot</h2>\n";
  // Plots of the groups that matter most in production: the biases, the scale factors (the
  // diagonal of M, minus 1) and the misalignments (its off-diagonal terms).
  struct Group {
    std::string title, prefix, suffix;
    int diag;  // 1: only m.i.i, 0: only m.i.j with i != j, -1: every name
  };
  const std::vector<Group> groups = {{"acc.bias.*.c0", "acc.bias.", ".c0", -1},
                                     {"gyr.bias.*.c0", "gyr.bias.", ".c0", -1},
                                     {"acc scale: acc.m.i.i - 1", "acc.m.", "", 1},
                                     {"gyr scale: gyr.m.i.i - 1", "gyr.m.", "", 1},
                                     {"acc misalignment: acc.m.i.j", "acc.m.", "", 0},
                                     {"gyr misalignment: gyr.m.i.j", "gyr.m.", "", 0}};
  for (const auto &g : groups) {
    std::vector<std::size_t> ks;
    for (std::size_t k = 0; k < in.params.size(); ++k) {
      const auto &n = in.params[k].name;
      if (n.rfind(g.prefix, 0) != 0 || n.size() < g.suffix.size() ||
          n.compare(n.size() - g.suffix.size(), g.suffix.size(), g.suffix) != 0)
        continue;
      // "acc.m.1.0": row and column are the last and third-last characters.
      const bool on_diag = n.size() >= 3 && n[n.size() - 1] == n[n.size() - 3];
      if (g.diag == 1 && !on_diag) continue;
      if (g.diag == 0 && on_diag) continue;
      if (!always_zero(in, k)) ks.push_back(k);
    }
    if (ks.empty() || nfit == 0) continue;
    // The M terms are dimensionless ("1"): plotted in ppm.
    const bool m = g.diag >= 0;
    const std::string ylabel = m ? (g.diag == 1 ? "scale error, ppm" : "misalignment, ppm (urad)")
                                 : "bias (" + in.params[ks[0]].unit + ")";
    h << "<figure class=\"plot\" data-plot=\"" << html_escape(g.title) << "\">\n"
      << inline_svg(group_plot(gp, in, ks, g.title, ylabel, g.diag == 1 ? 1.0 : 0.0, m ? 1e6 : 1.0),
                    "g" + std::to_string(ks[0]) + "_" + std::to_string(g.diag + 1) + "_")
      << "\n<figcaption>" << html_escape(g.title)
      << " of every fitted unit</figcaption></figure>\n";
  }
  h << "<table>\n<tr><th>parameter</th><th>unit</th><th>mean</th><th>std</th><th>min</th>"
       "<th>max</th><th>outliers (robust z &gt; "
    << text::g(kOutlierRobustZ, 3) << ")</th></tr>\n";
  for (std::size_t k = 0; k < in.params.size(); ++k) {
    std::vector<double> x;
    for (const auto &u : in.units)
      if (u.fitted) x.push_back(u.values[k]);
    if (x.empty()) continue;
    double mean = 0;
    for (double v : x) mean += v;
    mean /= static_cast<double>(x.size());
    double ss = 0;
    for (double v : x) ss += (v - mean) * (v - mean);
    const double sd = x.size() > 1 ? std::sqrt(ss / static_cast<double>(x.size() - 1)) : 0;
    if (sd == 0) continue;  // held at the same value in every unit
    std::string outl;
    for (std::size_t u : lot_outliers(in, k))
      outl += (outl.empty() ? "" : ", ") + in.units[u].serial;
    h << "<tr><td>" << html_escape(in.params[k].name) << "</td><td>"
      << html_escape(in.params[k].unit) << "</td><td class=\"num\">" << text::g(mean, 6)
      << "</td><td class=\"num\">" << text::g(sd, 3) << "</td><td class=\"num\">"
      << text::g(*std::min_element(x.begin(), x.end()), 6) << "</td><td class=\"num\">"
      << text::g(*std::max_element(x.begin(), x.end()), 6) << "</td><td>"
      << html_escape(outl.empty() ? "-" : outl) << "</td></tr>\n";
  }
  h << "</table>\n</body>\n</html>\n";
  return h.str();
}

void write_lot_report(const std::string &path, const LotInput &in) {
  write_file_atomic(path, render_lot_report(in));
}

}  // namespace sc::report
