// strapcal host — changes between fits and repeatability (analysis.hpp).
#include "db/analysis.hpp"

#include <algorithm>
#include <cmath>
#include <map>

namespace sc::db {

std::vector<ParamChange> changes(const RunRecord &from, const RunRecord &to) {
  std::map<std::string, const ParamValue *> a;
  for (const auto &p : from.params)
    if (p.fitted && p.sigma) a[p.name] = &p;
  std::vector<ParamChange> out;
  for (const auto &q : to.params) {
    if (!q.fitted || !q.sigma) continue;
    const auto it = a.find(q.name);
    if (it == a.end()) continue;
    const ParamValue &p = *it->second;
    const double s = std::hypot(*p.sigma, *q.sigma);
    if (!(s > 0)) continue;
    ParamChange c;
    c.name = q.name;
    c.unit = q.unit;
    c.from = p.value;
    c.to = q.value;
    c.sigma_combined = s;
    c.z = (q.value - p.value) / s;
    out.push_back(c);
  }
  std::stable_sort(out.begin(), out.end(), [](const ParamChange &x, const ParamChange &y) {
    return std::abs(x.z) > std::abs(y.z);
  });
  return out;
}

std::vector<Repeatability> repeatability(const std::vector<RunRecord> &runs) {
  std::vector<Repeatability> out;
  if (runs.size() < 2) return out;
  // name -> values and sigmas, in the order of the first run's parameters.
  std::vector<std::string> order;
  std::map<std::string, std::vector<std::pair<double, double>>> vals;
  std::map<std::string, std::string> units;
  for (const auto &r : runs)
    for (const auto &p : r.params) {
      if (!p.fitted || !p.sigma) continue;
      if (!vals.count(p.name)) order.push_back(p.name);
      vals[p.name].emplace_back(p.value, *p.sigma);
      units[p.name] = p.unit;
    }
  for (const auto &name : order) {
    const auto &v = vals[name];
    if (v.size() != runs.size()) continue;  // not fitted in every run
    Repeatability r;
    r.name = name;
    r.unit = units[name];
    r.n = v.size();
    double sum = 0, s2 = 0;
    for (const auto &x : v) {
      sum += x.first;
      s2 += x.second * x.second;
    }
    r.mean = sum / static_cast<double>(r.n);
    double ss = 0;
    for (const auto &x : v) ss += (x.first - r.mean) * (x.first - r.mean);
    r.scatter = std::sqrt(ss / static_cast<double>(r.n - 1));
    r.rms_sigma = std::sqrt(s2 / static_cast<double>(r.n));
    if (!(r.rms_sigma > 0)) continue;
    r.ratio = r.scatter / r.rms_sigma;
    out.push_back(r);
  }
  return out;
}

double median_ratio(const std::vector<Repeatability> &r) {
  if (r.empty()) return 0;
  std::vector<double> x;
  x.reserve(r.size());
  for (const auto &e : r) x.push_back(e.ratio);
  std::sort(x.begin(), x.end());
  const std::size_t n = x.size();
  return n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
}

}  // namespace sc::db
