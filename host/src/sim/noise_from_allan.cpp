// strapcal host — the simulator's noise model from a measured one (Allan deviation terms).
#include <cmath>
#include <cstddef>

#include "noise/allan.hpp"
#include "sim/sim.hpp"

namespace sc::sim {

NoiseModel noise_from_allan(const sc::noise::NoiseModel &m, const NoiseModel &base) {
  NoiseModel s = base;
  auto val = [](double v) { return std::isfinite(v) ? v : 0.0; };
  for (int a = 0; a < 3; ++a) {
    const auto i = static_cast<std::size_t>(a);
    s.acc.white[a] = val(m.acc_density_mps2[i]);
    s.acc.bias_random_walk[a] = val(m.acc_random_walk_mps2[i]);
    s.acc.bias_instability[a] = val(m.acc_bias_instability_mps2[i]);
    s.gyr.white[a] = val(m.gyr_density_rad_s[i]);
    s.gyr.bias_random_walk[a] = val(m.gyr_random_walk_rad_s[i]);
    s.gyr.bias_instability[a] = val(m.gyr_bias_instability_rad_s[i]);
  }
  return s;
}

}  // namespace sc::sim
