// strapcal host — the detector's gate for every threshold candidate (detect_detail.hpp).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "fit/detect_detail.hpp"

namespace sc::fit::detect_detail {

void GateKeys::finish() {
  const std::size_t n = key.size(), nb = (n + kBlock - 1) / kBlock;
  lo.assign(nb, 0.0F);
  hi.assign(nb, 0.0F);
  for (std::size_t b = 0; b < nb; ++b) {
    const auto first = key.begin() + static_cast<std::ptrdiff_t>(b * kBlock);
    const auto last = key.begin() + static_cast<std::ptrdiff_t>(std::min(n, (b + 1) * kBlock));
    const auto mm = std::minmax_element(first, last);
    lo[b] = *mm.first;
    hi[b] = *mm.second;
  }
}

float gate_key(double sa, double sg, double kg) {
  const auto a = static_cast<float>(sa), g = static_cast<float>(sg);
  const auto kgf = static_cast<float>(kg);
  return g <= kgf && a <= std::numeric_limits<float>::max()
             ? a
             : std::numeric_limits<float>::infinity();
}

// The gate's raw runs at factor k (untrimmed; detect_refine.cpp draws their boundaries).
std::vector<Interval> raw_runs(const GateKeys &g, double k) {
  std::vector<Interval> out;
  const std::size_t n = g.key.size(), B = GateKeys::kBlock;
  const auto ka = static_cast<float>(k);
  bool open = false;
  std::size_t start = 0;
  const auto pass = [&](std::size_t i, bool p) {
    if (p && !open) start = i;
    if (!p && open) out.push_back({start, i});
    open = p;
  };
  for (std::size_t b = 0; b < g.lo.size(); ++b) {
    if (g.hi[b] <= ka || !(g.lo[b] <= ka)) {
      pass(b * B, g.hi[b] <= ka);
      continue;
    }
    for (std::size_t i = b * B, e = std::min(n, i + B); i < e; ++i) pass(i, g.key[i] <= ka);
  }
  if (open) out.push_back({start, n});
  return out;
}

ExactSums::ExactSums(const std::vector<Sample> &v) {
  // |partial sum| <= n * max |x|; both below 2^53 keeps every partial sum an exact integer.
  constexpr double kExact = 9007199254740992.0;  // 2^53
  double mx = 0;
  cum.resize(v.size() / kBlock + 1);
  std::array<double, 6> acc{};
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i % kBlock == 0) cum[i / kBlock] = acc;
    for (int ch = 0; ch < 6; ++ch) {
      const double x = ch < 3 ? v[i].acc[ch] : v[i].gyr[ch - 3];
      // Not an integer below 2^31 (or not finite): the loops stay.
      if (!(std::abs(x) < 2147483648.0) || static_cast<double>(static_cast<std::int32_t>(x)) != x) {
        cum.clear();
        return;
      }
      mx = std::max(mx, std::abs(x));
      acc[static_cast<std::size_t>(ch)] += x;
    }
  }
  if (v.size() % kBlock == 0) cum[v.size() / kBlock] = acc;
  // Twice the bound: AccSums' sums of x - x_0 stay exact too.
  ok = 2 * mx * static_cast<double>(v.size()) < kExact;
  if (!ok) cum.clear();
}

std::array<double, 6> ExactSums::prefix(const std::vector<Sample> &v, std::size_t i) const {
  std::array<double, 6> r = cum[i / kBlock];
  for (std::size_t k = i / kBlock * kBlock; k < i; ++k)
    for (int ch = 0; ch < 6; ++ch)
      r[static_cast<std::size_t>(ch)] += ch < 3 ? v[k].acc[ch] : v[k].gyr[ch - 3];
  return r;
}

void ExactSums::sum(const std::vector<Sample> &v, std::size_t a, std::size_t b,
                    double out[6]) const {
  const std::array<double, 6> pa = prefix(v, a), pb = prefix(v, b);
  for (std::size_t ch = 0; ch < 6; ++ch) out[ch] = pb[ch] - pa[ch];
}

}  // namespace sc::fit::detect_detail
