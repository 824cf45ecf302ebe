// strapcal host — the detector's gate for every threshold candidate (detect_detail.hpp).
#include <algorithm>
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

}  // namespace sc::fit::detect_detail
