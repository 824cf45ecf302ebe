// strapcal host — the SVG of `strapcal inspect --plot` (gnuplot, report/gnuplot.hpp): gyro and
// accelerometer norms over time with the rests shaded, and the rests' gravity directions on two
// Lambert equal-area hemispheres (+z up on the left, -z up on the right) with the 26 cube
// directions marked covered (filled) or missing (open).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "fit/inspect.hpp"
#include "io/files.hpp"
#include "report/gnuplot.hpp"

namespace sc::fit {
namespace {

std::string gv(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

// Lambert azimuthal equal-area projection about the pole +z (upper) or -z (lower): radius
// 2 sin(theta / 2), theta the angle from the pole; the hemisphere's rim is at sqrt(2). The lower
// hemisphere is seen from below (x mirrored) and shifted right by 3.2.
void project(const Eigen::Vector3d &d, double &px, double &py) {
  const bool upper = d[2] >= 0;
  const double cz = std::clamp(upper ? d[2] : -d[2], -1.0, 1.0);
  const double r = std::sqrt(std::max(0.0, 2 * (1 - cz)));
  const double h = std::hypot(d[0], d[1]);
  const double ux = h > 0 ? d[0] / h : 0, uy = h > 0 ? d[1] / h : 0;
  px = upper ? r * ux : 3.2 - r * ux;
  py = r * uy;
}

}  // namespace

void write_inspect_svg(const std::string &path, const Session &s, const Inspection &in) {
  const Detection &d = in.det;
  const auto &v = s.samples;
  sc::report::Gnuplot gp;
  // Norms, decimated to <= 4000 points per curve (the largest value of each bucket, so that
  // short motions stay visible).
  const std::size_t n = v.size();
  const std::size_t bucket = std::max<std::size_t>(1, n / 4000);
  std::ostringstream nd;
  for (std::size_t b = 0; b < n; b += bucket) {
    double gmax = 0, amax = 0, amin = 1e300;
    for (std::size_t i = b; i < std::min(n, b + bucket); ++i) {
      double g2 = 0;
      for (int a = 0; a < 3; ++a) {
        const double x = v[i].gyr[a] - d.gyr_rest_rate[a];
        g2 += x * x;
      }
      const Eigen::Vector3d acc(v[i].acc[0], v[i].acc[1], v[i].acc[2]);
      const double an =
          d.ellipsoid.ok ? (d.ellipsoid.m * (acc - d.ellipsoid.bias)).norm() : acc.norm();
      gmax = std::max(gmax, std::sqrt(g2));
      amax = std::max(amax, an);
      amin = std::min(amin, an);
    }
    nd << gv(v[b].t_s) << " " << gv(gmax) << " " << gv(amin) << " " << gv(amax) << "\n";
  }
  const std::string nf = gp.data("norms.dat", nd.str());
  std::string rects;
  int obj = 1;
  for (const auto &r : in.rests)
    rects += "set object " + std::to_string(obj++) + " rect from " + gv(r.t_start_s) +
             ", graph 0 to " + gv(r.t_start_s + r.length_s) +
             ", graph 1 fc rgb '#cfe8cf' fs solid 0.6 noborder behind\n";
  const char *gu = s.gyr_unit == GyrUnit::Lsb    ? "lsb"
                   : s.gyr_unit == GyrUnit::RadS ? "rad/s"
                                                 : "deg/s";
  const std::string au = d.ellipsoid.ok                ? "g (coarse ellipsoid)"
                         : s.acc_unit == AccUnit::Lsb  ? "lsb"
                         : s.acc_unit == AccUnit::Mps2 ? "m/s^2"
                                                       : "g";
  std::ostringstream c;
  c << "set multiplot layout 3,1\n";
  c << "reset\nset grid lc rgb '#e0e0e0'\n"
    << rects << "set title 'Gyro rate about the rest rate (rests shaded)'\nset xlabel 't (s)'\n"
    << "set ylabel " << sc::report::gp_quote(std::string("|w - w_rest| (") + gu + ")")
    << "\nset logscale y\nplot " << nf
    << " using 1:($2 > 0 ? $2 : 1/0) with lines lc rgb '#1f77b4' notitle\n";
  c << "reset\nset grid lc rgb '#e0e0e0'\n"
    << rects << "set title 'Accelerometer norm (rests shaded)'\nset xlabel 't (s)'\n"
    << "set ylabel " << sc::report::gp_quote("|a| (" + au + ")") << " noenhanced\nplot " << nf
    << " using 1:3:4 with filledcurves lc rgb '#d62728' notitle\n";
  // Sphere: rests and cube directions.
  std::ostringstream rd, cc, cm;
  for (const auto &r : in.rests) {
    if (!r.gravity.allFinite()) continue;
    double x = 0, y = 0;
    project(r.gravity, x, y);
    rd << gv(x) << " " << gv(y) << "\n";
  }
  for (const auto &cd : in.cube) {
    // A direction on the equator (z = 0) is drawn on both hemispheres.
    for (int hemi = 0; hemi < 2; ++hemi) {
      if ((hemi == 0 && cd.dir[2] < 0) || (hemi == 1 && cd.dir[2] > 0)) continue;
      Eigen::Vector3d dd = cd.dir;
      if (cd.dir[2] == 0) dd[2] = hemi == 0 ? 1e-12 : -1e-12;
      double x = 0, y = 0;
      project(dd, x, y);
      (cd.covered ? cc : cm) << gv(x) << " " << gv(y) << " " << cd.name << "\n";
    }
  }
  // gnuplot refuses an empty data file: a point outside the range stands in.
  auto nonempty = [](const std::string &t) { return t.empty() ? std::string("100 100 -\n") : t; };
  const std::string rf = gp.data("rests.dat", nonempty(rd.str()));
  const std::string cf = gp.data("covered.dat", nonempty(cc.str()));
  const std::string mf = gp.data("missing.dat", nonempty(cm.str()));
  c << "reset\nset size ratio -1\nunset xtics\nunset ytics\nunset border\n"
    << "set title "
    << sc::report::gp_quote(
           "Gravity directions (equal-area; left +z hemisphere, right -z seen from below): " +
           std::to_string(in.n_cube_covered) + " of 26 cube directions covered")
    << " noenhanced\nset xrange [-1.6:4.8]\nset yrange [-1.6:1.6]\n"
    << "set object 101 circle at 0,0 size 1.41421 fs empty border lc rgb '#888888'\n"
    << "set object 102 circle at 3.2,0 size 1.41421 fs empty border lc rgb '#888888'\n"
    << "set label 201 '+z up' at 0,-1.55 center\nset label 202 '-z up' at 3.2,-1.55 center\n"
    << "set key outside right top font ',9'\n"
    << "plot " << cf
    << " using 1:2 with points pt 7 ps 1.6 lc rgb '#2ca02c' title 'cube direction covered', \\\n"
    << "  " << cf << " using 1:2:3 with labels offset 0,1 font ',8' notitle, \\\n"
    << "  " << mf
    << " using 1:2 with points pt 6 ps 1.6 lc rgb '#d62728' title 'cube direction missing', \\\n"
    << "  " << mf << " using 1:2:3 with labels offset 0,1 font ',8' notitle, \\\n"
    << "  " << rf << " using 1:2 with points pt 2 ps 1.2 lc rgb '#1f77b4' title 'rest'\n";
  c << "unset multiplot\n";
  write_file_atomic(path, gp.svg(c.str(), 1000, 1300));
}

}  // namespace sc::fit
