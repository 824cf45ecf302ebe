// strapcal host — the detector's saturation flags (detect_detail.hpp; the rule in detect.hpp).
#include <algorithm>
#include <cmath>

#include "fit/detect_detail.hpp"

namespace sc::fit::detect_detail {
namespace {

bool is_rail(double ext, bool lsb, bool high) {
  if (!lsb) return true;
  if (!high && ext == 0) return true;  // offset binary: lower end
  const double m = high ? ext + 1 : -ext;
  if (!(m >= 128)) return false;
  const double l2 = std::log2(m);
  return std::abs(l2 - std::round(l2)) < 1e-12;
}

}  // namespace

void extremes(const std::vector<Sample> &v, double mn[6], double mx[6]) {
  for (int ch = 0; ch < 6; ++ch) mx[ch] = mn[ch] = ch_of(v[0], ch);
  for (const auto &smp : v)
    for (int ch = 0; ch < 6; ++ch) {
      mx[ch] = std::max(mx[ch], ch_of(smp, ch));
      mn[ch] = std::min(mn[ch], ch_of(smp, ch));
    }
}

std::vector<unsigned char> rails(const std::vector<Sample> &v, bool gyro, bool lsb,
                                 const double rest_lo[3], const double rest_hi[3],
                                 const double sig[3], const double mn[3], const double mx[3]) {
  const std::size_t n = v.size();
  std::vector<unsigned char> sat(n, 0);
  auto val = [gyro](const Sample &s, int ax) { return gyro ? s.gyr[ax] : s.acc[ax]; };
  // One pass for the runs at every rail found.
  struct Rail {
    int ax;
    double ext;
    std::size_t run;
  };
  std::vector<Rail> found;
  for (int ax = 0; ax < 3; ++ax)
    for (int hi = 0; hi < 2; ++hi) {
      const double ext = hi ? mx[ax] : mn[ax];
      const double beyond = hi ? ext - rest_hi[ax] : rest_lo[ax] - ext;
      if (beyond > 100 * sig[ax] && is_rail(ext, lsb, hi != 0)) found.push_back({ax, ext, 0});
    }
  if (found.empty()) return sat;
  const std::size_t need = lsb ? 2 : 5;
  for (std::size_t i = 0; i < n; ++i)
    for (auto &r : found) {
      r.run = val(v[i], r.ax) == r.ext ? r.run + 1 : 0;
      if (r.run == need)
        for (std::size_t k = i + 1 - need; k <= i; ++k) sat[k] = 1;
      else if (r.run > need)
        sat[i] = 1;
    }
  return sat;
}

}  // namespace sc::fit::detect_detail
