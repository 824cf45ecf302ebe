// strapcal host — rests within the overload hold after a saturated input (overload.hpp).
#include "fit/overload.hpp"

#include <limits>

namespace sc::fit {

std::vector<OverloadRest> rests_in_overload_hold(const Session &s, const Detection &det,
                                                 double hold_s) {
  std::vector<OverloadRest> out;
  if (!(hold_s > 0) || (det.n_saturated == 0 && det.n_acc_saturated == 0)) return out;
  const auto &v = s.samples;
  auto sat = [&](std::size_t i) {
    return (i < det.acc_saturated.size() && det.acc_saturated[i]) ||
           (i < det.gyr_saturated.size() && det.gyr_saturated[i]);
  };
  // Time of the latest saturated sample at or before each sample (-inf: none yet).
  std::vector<double> last_sat(v.size(), -std::numeric_limits<double>::infinity());
  double t_last = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (sat(i)) t_last = v[i].t_s;
    last_sat[i] = t_last;
  }
  for (std::size_t k = 0; k < det.statics.size(); ++k) {
    const auto &iv = det.statics[k];
    if (iv.first >= iv.last || iv.last > v.size()) continue;
    // The hold is over at the first sample of the rest past every saturation's hold.
    std::size_t clear = iv.first;
    bool hit = false;
    for (std::size_t i = iv.first; i < iv.last; ++i)
      if (v[i].t_s - last_sat[i] < hold_s) {
        hit = true;
        clear = i + 1;
      }
    if (!hit) continue;
    OverloadRest r;
    r.index = k;
    r.since_s = v[iv.first].t_s - last_sat[iv.first];
    r.clear = clear;
    out.push_back(r);
  }
  return out;
}

}  // namespace sc::fit
