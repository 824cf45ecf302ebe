#include "report/plots.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <vector>

#include "io/error.hpp"
#include "io/files.hpp"

namespace sc::report {

namespace {
const char *kAxisColour[3] = {"#d62728", "#2ca02c", "#1f77b4"};

std::string gv(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}
}  // namespace

std::string allan_plot_commands(Gnuplot &gp, const sc::noise::AllanResult &r,
                                const std::string &triad) {
  std::vector<std::string> items;
  std::string unit;
  double tmin = INFINITY, tmax = 0;
  for (const auto &c : r.curves)
    for (const auto &p : c.points)
      if (c.name.rfind(triad, 0) == 0)
        tmin = std::min(tmin, p.tau_s), tmax = std::max(tmax, p.tau_s);
  for (const auto &c : r.curves) {
    if (c.name.rfind(triad, 0) != 0 || c.points.empty()) continue;
    const int axis = c.name.back() - 'x';
    const char *col = kAxisColour[axis >= 0 && axis < 3 ? axis : 0];
    unit = c.unit;
    std::ostringstream d;
    for (const auto &p : c.points)
      if (p.adev > 0)
        d << gv(p.tau_s) << " " << gv(p.adev) << " " << gv(p.lo) << " " << gv(p.hi) << "\n";
    const std::string f = gp.data("allan_" + c.name + ".dat", d.str());
    items.push_back(f + " using 1:2:3:4 with yerrorlines pt 7 ps 0.6 lc rgb '" + col + "' title '" +
                    c.name + "' noenhanced");
    const auto &t = c.terms;
    const std::string rng = "[" + gv(tmin) + ":" + gv(tmax) + "] ";
    auto line = [&](const sc::noise::NoiseTerm &nt, const std::string &expr, const char *sym) {
      if (!nt.found || !std::isfinite(nt.value)) return;
      items.push_back(rng + expr + " with lines dt 2 lw 1.5 lc rgb '" + col + "' title '" + c.name +
                      " " + sym + " = " + gv(nt.value) + "' noenhanced");
    };
    line(t.quantization, "sqrt(3)*" + gv(t.quantization.value) + "/x", "Q");
    line(t.random_walk, gv(t.random_walk.value) + "/sqrt(x)", "N");
    line(t.bias_instability, "0*x + 0.664*" + gv(t.bias_instability.value), "B");
    line(t.rate_random_walk, gv(t.rate_random_walk.value) + "*sqrt(x/3.0)", "K");
    line(t.rate_ramp, gv(t.rate_ramp.value) + "*x/sqrt(2.0)", "R");
  }
  if (items.empty()) return "";
  std::ostringstream c;
  c << "reset\nset datafile missing 'nan'\nset grid xtics ytics mxtics mytics lc rgb '#e0e0e0'\n"
    << "set logscale xy\nset format x '10^{%L}'\nset format y '10^{%L}'\n"
    << "set key outside right top font ',9'\n"
    << "set title "
    << gp_quote(std::string(triad == "acc" ? "Accelerometer" : "Gyroscope") + " Allan deviation")
    << "\nset xlabel 'tau (s)'\nset ylabel " << gp_quote("Allan deviation (" + unit + ")")
    << "\nplot ";
  // Data first: a function with its own sampling range "[a:b] f(x)" may not come first (it
  // would read as the plot's global range), unless it carries the keyword "sample".
  std::stable_partition(items.begin(), items.end(),
                        [](const std::string &it) { return it.empty() || it[0] != '['; });
  if (items[0][0] == '[') items[0] = "sample " + items[0];
  for (std::size_t i = 0; i < items.size(); ++i) c << (i ? ", \\\n  " : "") << items[i];
  c << "\n";
  return c.str();
}

void write_allan_svg(const std::string &path, const sc::noise::AllanResult &r) {
  Gnuplot gp;
  const std::string a = allan_plot_commands(gp, r, "acc");
  const std::string g = allan_plot_commands(gp, r, "gyr");
  if (a.empty() && g.empty()) throw Error("no Allan curves to plot");
  const int panels = (a.empty() ? 0 : 1) + (g.empty() ? 0 : 1);
  std::string cmd =
      "set multiplot layout " + std::to_string(panels) + ",1\n" + a + g + "unset multiplot\n";
  write_file_atomic(path, gp.svg(cmd, 1000, 520 * panels));
}

}  // namespace sc::report
