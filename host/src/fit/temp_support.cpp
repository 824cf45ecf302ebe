// strapcal host — temperature support of a session (see temp_support.hpp).
#include "io/constants.hpp"
#include "fit/temp_support.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

namespace sc::fit {

int distinct_directions(const std::vector<Eigen::Vector3d> &dirs, double *min_moment) {
  std::vector<Eigen::Vector3d> u;
  const double cos10 = std::cos(10.0 * kPi / 180.0);
  for (const auto &d : dirs) {
    bool dup = false;
    for (const auto &e : u)
      if (d.dot(e) > cos10) {
        dup = true;
        break;
      }
    if (!dup) u.push_back(d);
  }
  if (min_moment) {
    Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
    for (const auto &d : u) S += d * d.transpose();
    *min_moment =
        u.empty()
            ? 0.0
            : Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(S / static_cast<double>(u.size()))
                  .eigenvalues()[0];
  }
  return static_cast<int>(u.size());
}

TempSupport temp_support(const std::vector<double> &temps,
                         const std::vector<Eigen::Vector3d> &dirs) {
  TempSupport ts;
  std::vector<std::size_t> idx(temps.size());
  std::iota(idx.begin(), idx.end(), std::size_t{0});
  std::sort(idx.begin(), idx.end(),
            [&](std::size_t a, std::size_t b) { return temps[a] < temps[b]; });
  // Greedy bins of kTempBinDegc from the coldest chunk; the diverse ones, by mean temperature.
  std::vector<double> diverse;
  for (std::size_t i = 0; i < idx.size();) {
    const double t0 = temps[idx[i]];
    std::size_t j = i;
    std::vector<Eigen::Vector3d> d;
    double st = 0;
    while (j < idx.size() && temps[idx[j]] <= t0 + kTempBinDegc) {
      d.push_back(dirs[idx[j]]);
      st += temps[idx[j]];
      ++j;
    }
    double mm = 0;
    if (distinct_directions(d, &mm) >= kBinMinDirections && mm >= 0.02)
      diverse.push_back(st / static_cast<double>(j - i));
    i = j;
  }
  // Count supported bins at least kTempBinDegc apart (a plateau split by a bin edge counts once).
  for (double t : diverse)
    if (ts.bin_temp_degc.empty() || t - ts.bin_temp_degc.back() >= kTempBinDegc)
      ts.bin_temp_degc.push_back(t);
  ts.supported_bins = static_cast<int>(ts.bin_temp_degc.size());
  ts.max_order = std::clamp(ts.supported_bins - 1, 0, 3);
  ts.summary = std::to_string(ts.supported_bins) + " temperature bin" +
               (ts.supported_bins == 1 ? "" : "s") + " with diverse poses";
  if (!ts.bin_temp_degc.empty()) {
    ts.summary += " (";
    for (std::size_t k = 0; k < ts.bin_temp_degc.size(); ++k) {
      char b[32];
      std::snprintf(b, sizeof b, "%s%.1f", k ? ", " : "", ts.bin_temp_degc[k]);
      ts.summary += b;
    }
    ts.summary += " degC)";
  }
  return ts;
}

}  // namespace sc::fit
