// strapcal host — the rate-table fit's windows from the log (table_detail.hpp; docs/fit.md,
// "Rate-table method", step 1).
#include <cmath>

#include "io/constants.hpp"
#include "fit/fit.hpp"

#include "fit/table_detail.hpp"

namespace sc::fit::table_detail {

namespace {}  // namespace

Windows table_windows(const Session &s) {
  Windows W;
  const auto &v = s.samples;
  const std::size_t N = v.size();
  std::vector<Vector3d> &axes = W.axes;
  std::vector<Win> &rests = W.rests, &spins = W.spins;
  int &skipped_short = W.skipped_short;
  auto mount_of = [&](const double a[3]) {
    const Vector3d x(a[0], a[1], a[2]);
    for (std::size_t k = 0; k < axes.size(); ++k)
      if ((axes[k] - x).norm() < 1e-6) return static_cast<int>(k);
    axes.push_back(x);
    return static_cast<int>(axes.size() - 1);
  };
  for (std::size_t i = 0; i < N;) {
    const TableSample &t0 = s.table[i];
    std::size_t j = i + 1;
    while (j < N && s.table[j].rate_dps == t0.rate_dps && s.table[j].axis[0] == t0.axis[0] &&
           s.table[j].axis[1] == t0.axis[1] && s.table[j].axis[2] == t0.axis[2])
      ++j;
    const bool mounted = t0.axis[0] != 0 || t0.axis[1] != 0 || t0.axis[2] != 0;
    const double ta = v[i].t_s + kTableSettleS, tb = v[j - 1].t_s - kTableSettleS;
    if (mounted && tb > ta) {
      Win w;
      w.mount = mount_of(t0.axis);
      w.rate_rad_s = t0.rate_dps * kRadPerDeg;
      double from = ta;
      if (t0.rate_dps != 0) {
        const double turn_s = 360.0 / std::fabs(t0.rate_dps);
        w.turns = std::floor((tb - ta) / turn_s);
        from = tb - w.turns * turn_s;
      }
      if (t0.rate_dps != 0 && w.turns < 1) {
        ++skipped_short;
      } else {
        w.first = i;
        while (w.first < j && v[w.first].t_s < from) ++w.first;
        w.last = w.first;
        while (w.last < j && v[w.last].t_s < tb) ++w.last;
        w.n = double(w.last - w.first);
        if (w.n >= 2) (t0.rate_dps == 0 ? rests : spins).push_back(w);
      }
    }
    i = j;
  }
  for (auto *ws : {&rests, &spins})
    for (Win &w : *ws) {
      w.xa = w.xg = Vector3d::Zero();
      for (std::size_t i = w.first; i < w.last; ++i) {
        w.xa += Vector3d(v[i].acc[0], v[i].acc[1], v[i].acc[2]);
        w.xg += Vector3d(v[i].gyr[0], v[i].gyr[1], v[i].gyr[2]);
      }
      w.xa /= w.n;
      w.xg /= w.n;
    }
  return W;
}

}  // namespace sc::fit::table_detail
