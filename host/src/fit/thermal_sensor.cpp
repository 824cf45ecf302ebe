// strapcal host — the temperature reading of a thermal ramp: resolution, update interval, the
// reconstruction of a quantised or held reading, and the first-order lag filter (thermal.hpp).
#include "fit/thermal_sensor.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace sc::fit::thermal_detail {

TempSensorInfo analyse_temp(const std::vector<double> &t, const std::vector<double> &T) {
  TempSensorInfo info;
  const std::size_t n = T.size();
  if (n < 3) return info;
  // Resolution: the smallest step between distinct readings, and whether the readings lie on a
  // grid of that step (at least 99 % within 5 % of a step of a grid point).
  std::vector<double> v(T);
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  double q = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < v.size(); ++i) q = std::min(q, v[i] - v[i - 1]);
  if (!std::isfinite(q) || q <= 0) q = 0;
  info.resolution_degc = q;
  if (q >= kCoarseTempStepDegc) {
    std::size_t on = 0;
    for (double x : T) {
      const double k = (x - v[0]) / q;
      if (std::abs(k - std::nearbyint(k)) < 0.05) ++on;
    }
    info.quantised = static_cast<double>(on) >= 0.99 * static_cast<double>(n);
  }
  // Update interval: the median time between changes of the reading.
  std::vector<double> gaps;
  double last_change = t[0];
  std::size_t changes = 0;
  for (std::size_t i = 1; i < n; ++i)
    if (T[i] != T[i - 1]) {
      gaps.push_back(t[i] - last_change);
      last_change = t[i];
      ++changes;
    }
  const double dt = (t[n - 1] - t[0]) / static_cast<double>(n - 1);
  // A reading updated every U s changes only at update instants: even the shortest gaps
  // between changes are U (a reading that changes by steps of its resolution only has gaps
  // as long as a step takes, but the noise makes some of them one sample). The update
  // interval: the 5th percentile of the gaps.
  if (!gaps.empty()) {
    std::sort(gaps.begin(), gaps.end());
    info.update_s = gaps[gaps.size() / 20];
  }
  // Held: the reading (almost) never changes faster than every 1.5 sample periods. Coarse
  // steps alone do not look held: the noise flips a reading at a step's edge from sample to
  // sample.
  info.held = changes * 2 < n && info.update_s > 1.5 * dt;
  info.reconstructed = info.quantised || info.held;
  char b[256];
  std::snprintf(b, sizeof b, "temperature reading: resolution %.4g degC%s, changes every %.3g s%s",
                q, info.quantised ? " (coarse steps)" : "", info.update_s,
                info.held ? " (held between updates)" : "");
  info.summary = b;
  if (info.reconstructed)
    info.summary += "; reconstructed as a piecewise-linear curve through its changes";
  return info;
}

std::vector<double> reconstruct_temp(const std::vector<double> &t, const std::vector<double> &T,
                                     const TempSensorInfo &info) {
  if (!info.reconstructed || T.size() < 2) return T;
  // Knots at the instants the reading changes. Quantised: the true temperature crosses the
  // boundary between the two steps there, (old + new) / 2. Held: the new value is the reading
  // taken at that update. Before the first and after the last knot the reading is held.
  std::vector<double> kt, kv;
  for (std::size_t i = 1; i < T.size(); ++i)
    if (T[i] != T[i - 1]) {
      kt.push_back(0.5 * (t[i] + t[i - 1]));
      kv.push_back(info.quantised ? 0.5 * (T[i] + T[i - 1]) : T[i]);
    }
  if (kt.size() < 2) return T;
  // Between two changes much further apart than usual the temperature stood still (a soak, a
  // plateau): the reading there is held at its value, with the ramps into and out of it as
  // long as a usual half gap, instead of one slow slope across the whole plateau.
  {
    std::vector<double> g;
    for (std::size_t i = 1; i < kt.size(); ++i) g.push_back(kt[i] - kt[i - 1]);
    std::nth_element(g.begin(), g.begin() + static_cast<long>(g.size() / 2), g.end());
    const double med = g[g.size() / 2];
    std::vector<double> t2, v2;
    std::size_t j = 1;  // sample index scanning for the held value between knots
    for (std::size_t i = 0; i < kt.size(); ++i) {
      t2.push_back(kt[i]);
      v2.push_back(kv[i]);
      if (i + 1 < kt.size() && kt[i + 1] - kt[i] > 3.0 * med) {
        while (j < t.size() && t[j] <= kt[i]) ++j;
        const double held = j < T.size() ? T[j] : kv[i];
        t2.push_back(kt[i] + 0.5 * med);
        v2.push_back(held);
        t2.push_back(kt[i + 1] - 0.5 * med);
        v2.push_back(held);
      }
    }
    kt.swap(t2);
    kv.swap(v2);
  }
  std::vector<double> out(T.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < T.size(); ++i) {
    if (t[i] <= kt.front()) {
      out[i] = kv.front();
      continue;
    }
    if (t[i] >= kt.back()) {
      out[i] = kv.back();
      continue;
    }
    while (k + 2 < kt.size() && t[i] > kt[k + 1]) ++k;
    const double f = (t[i] - kt[k]) / (kt[k + 1] - kt[k]);
    out[i] = kv[k] + f * (kv[k + 1] - kv[k]);
  }
  return out;
}

std::vector<double> lag_filter(const std::vector<double> &t, const std::vector<double> &T,
                               double tau_s) {
  if (!(tau_s > 0) || T.empty()) return T;
  // Exact discretisation of dT_eff/dt = (T - T_eff) / tau with T linear between samples.
  std::vector<double> out(T.size());
  out[0] = T[0];
  for (std::size_t i = 1; i < T.size(); ++i) {
    const double h = t[i] - t[i - 1];
    const double a = std::exp(-h / tau_s);
    const double slope = h > 0 ? (T[i] - T[i - 1]) / h : 0.0;
    // T_eff(t+h) = T(t+h) - tau slope + a (T_eff(t) - T(t) + tau slope)
    out[i] = T[i] - tau_s * slope + a * (out[i - 1] - T[i - 1] + tau_s * slope);
  }
  return out;
}

std::vector<double> temp_slope(const std::vector<double> &t, const std::vector<double> &T,
                               double half_window_s, std::vector<double> *smoothed) {
  // Least-squares slope over [t - W, t + W] from prefix sums (O(n)).
  const std::size_t n = T.size();
  std::vector<double> St(n + 1, 0), ST(n + 1, 0), Stt(n + 1, 0), StT(n + 1, 0);
  const double t0 = n ? t[0] : 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double x = t[i] - t0;
    St[i + 1] = St[i] + x;
    ST[i + 1] = ST[i] + T[i];
    Stt[i + 1] = Stt[i] + x * x;
    StT[i + 1] = StT[i] + x * T[i];
  }
  std::vector<double> out(n, 0);
  if (smoothed) *smoothed = T;
  std::size_t lo = 0, hi = 0;
  for (std::size_t i = 0; i < n; ++i) {
    while (t[i] - t[lo] > half_window_s) ++lo;
    while (hi < n && t[hi] - t[i] <= half_window_s) ++hi;
    const double m = static_cast<double>(hi - lo);
    if (m < 3) continue;
    const double sx = St[hi] - St[lo], sy = ST[hi] - ST[lo];
    const double sxx = Stt[hi] - Stt[lo], sxy = StT[hi] - StT[lo];
    const double den = m * sxx - sx * sx;
    if (den > 0) {
      out[i] = (m * sxy - sx * sy) / den;
      if (smoothed) (*smoothed)[i] = (sy - out[i] * sx) / m + out[i] * (t[i] - t0);
    }
  }
  return out;
}

}  // namespace sc::fit::thermal_detail
