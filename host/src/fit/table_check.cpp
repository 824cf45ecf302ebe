// strapcal host — check of a calibration on a rate-table session (table.hpp, TableCheck).
#include <algorithm>
#include <cmath>

#include "fit/table.hpp"
#include "fit/table_detail.hpp"

namespace sc::fit {

using table_detail::Vector3d;

namespace {

// Compensated mean of a window: the model applied to the mean counts at the mean temperature
// (whole turns on a levelled table: the specific force is constant, the model's nonlinear
// accelerometer terms see one value).
void compensate_mean(const Session &s, const table_detail::Win &w, const sc_params_t &p,
                     Vector3d &a, Vector3d &g) {
  double T = 0;
  for (std::size_t i = w.first; i < w.last; ++i)
    T += s.has_temp ? s.samples[i].temp_degc : p.t_ref_degc;
  T /= w.n;
  const double ra[3] = {w.xa[0], w.xa[1], w.xa[2]}, rg[3] = {w.xg[0], w.xg[1], w.xg[2]};
  double oa[3], og[3];
  sc_ref_compensate(&p, ra, rg, T, oa, og);
  a = Vector3d(oa[0], oa[1], oa[2]);
  g = Vector3d(og[0], og[1], og[2]);
}

}  // namespace

TableCheck check_rate_table(const Session &s, const sc_params_t &p) {
  TableCheck c;
  if (!has_table_log(s)) return c;
  const table_detail::Windows W = table_detail::table_windows(s);
  const int M = static_cast<int>(W.axes.size());
  std::vector<Vector3d> n(std::size_t(M), Vector3d::Zero());
  for (const auto &w : W.rests) {
    Vector3d a, g;
    compensate_mean(s, w, p, a, g);
    n[std::size_t(w.mount)] += w.n * a;
  }
  double s2 = 0, x2 = 0;
  for (std::size_t i = 0; i < W.spins.size(); ++i) {
    const auto &wp = W.spins[i];
    if (!(wp.rate_rad_s > 0) || n[std::size_t(wp.mount)].norm() == 0) continue;
    for (std::size_t j = 0; j < W.spins.size(); ++j) {
      const auto &wm = W.spins[j];
      if (wm.mount != wp.mount || wm.rate_rad_s != -wp.rate_rad_s) continue;
      const Vector3d u = n[std::size_t(wp.mount)].normalized();
      Vector3d a, gp, gm;
      compensate_mean(s, wp, p, a, gp);
      compensate_mean(s, wm, p, a, gm);
      const Vector3d d = (gp - gm) / (2.0 * wp.rate_rad_s);
      const double se = (d.dot(u) - 1.0) * 1e6, xe = d.cross(u).norm() * 1e3;
      s2 += se * se;
      x2 += xe * xe;
      c.scale_max_ppm = std::max(c.scale_max_ppm, std::fabs(se));
      c.cross_max_mrad = std::max(c.cross_max_mrad, xe);
      ++c.pairs;
      break;
    }
  }
  if (c.pairs > 0) {
    c.scale_rms_ppm = std::sqrt(s2 / c.pairs);
    c.cross_rms_mrad = std::sqrt(x2 / c.pairs);
  }
  return c;
}

}  // namespace sc::fit
