// Benchmark of the thermal-ramp fit (fit/thermal.hpp) on the simulator, over seeds:
//   thermal_heldout_residual_ratio   held-out rms residual of the cubic over its noise floor,
//                                    mean over axes and seeds (cubic true bias; target <= 1.5)
//   thermal_hysteresis_z_rms         (fitted leg difference - true hysteresis) / sigma, rms
//                                    over axes and seeds (target 0.7..1.4)
//   thermal_lag60_gyro_residual_*    a bias lagging the reading by 60 s on a 1.5 degC/min
//                                    cycle: the gyro's residual (rms of 60 s means, worst axis)
//                                    when the curve is applied to the reading as the firmware
//                                    does today, and to the lag-filtered reading
// Each seed draws its own unit (sim::random_unit), orientation and noise.
#include <cmath>
#include <cstdio>
#include <vector>

#include "fit/thermal.hpp"
#include "fit/thermal_sensor.hpp"
#include "sim/sim.hpp"

namespace {

sc::sim::SimResult ramp(std::uint64_t seed, const sc::sim::Config &base) {
  sc::sim::RampOptions ro;
  ro.kind = "cycle";
  ro.seed = seed;
  sc::sim::Config cfg = base;
  cfg.seed = seed;
  cfg.rate_hz = 10;
  return sc::sim::simulate(sc::sim::random_unit(seed), sc::sim::ramp_plan(ro), cfg);
}

// rms over 60 s blocks of the mean of (reading - k - change(T)), worst gyro axis, deg/h.
double lag_residual_dph(const sc::sim::SimResult &r, const sc::fit::ThermalFit &f,
                        const std::vector<double> &T) {
  double worst = 0;
  for (int c = 3; c < 6; ++c) {
    const auto &ax = f.axis[c];
    std::vector<double> blocks;
    double s = 0, n = 0, t0 = 0;
    for (std::size_t i = 0; i < r.session.samples.size(); ++i) {
      const auto &x = r.session.samples[i];
      s += x.gyr[c - 3] - ax.change(std::clamp(T[i], f.t_min_degc, f.t_max_degc), f.t_ref_degc);
      n += 1;
      if (x.t_s - t0 >= 60.0) {
        blocks.push_back(s / n);
        s = n = 0;
        t0 = x.t_s;
      }
    }
    double m = 0;
    for (double b : blocks) m += b / static_cast<double>(blocks.size());
    double v = 0;
    for (double b : blocks) v += (b - m) * (b - m) / static_cast<double>(blocks.size());
    worst = std::max(worst, std::sqrt(v) * r.truth.gyr.lsb_weight * 180 / M_PI * 3600);
  }
  return worst;
}

}  // namespace

int main() {
  constexpr int kSeeds = 16;
  double ratio = 0;
  int nr = 0;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const auto r = ramp(static_cast<std::uint64_t>(seed) + 500, sc::sim::Config{});
    const auto f = sc::fit::fit_thermal({&r.session}, sc::fit::ThermalOptions{});
    for (const auto &ax : f.axis) {
      ratio += ax.heldout_rms[3] / ax.heldout_floor[3];
      ++nr;
    }
  }
  std::printf("BENCH thermal_heldout_residual_ratio %.3f\n", ratio / nr);

  sc::sim::Config hc;
  const double h_acc = 0.01, h_gyr = 150.0 * M_PI / 180.0 / 3600.0;
  for (int i = 0; i < 3; ++i) {
    hc.thermal.acc_hysteresis_mps2[i] = h_acc;
    hc.thermal.gyr_hysteresis_rad_s[i] = -h_gyr;
  }
  double z2 = 0;
  int nz = 0;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const auto r = ramp(static_cast<std::uint64_t>(seed) + 600, hc);
    sc::fit::ThermalOptions o;
    o.lag = 0;
    const auto f = sc::fit::fit_thermal({&r.session}, o);
    for (int c = 0; c < 6; ++c) {
      const double h = c < 3 ? h_acc / r.truth.acc.lsb_weight : -h_gyr / r.truth.gyr.lsb_weight;
      const double z = (f.axis[c].leg_diff - h) / f.axis[c].leg_diff_sigma;
      z2 += z * z;
      ++nz;
    }
  }
  std::printf("BENCH thermal_hysteresis_z_rms %.3f\n", std::sqrt(z2 / nz));

  sc::sim::Config lc;
  lc.thermal.bias_lag_s = 60.0;
  const auto r = ramp(700, lc);
  const auto f = sc::fit::fit_thermal({&r.session}, sc::fit::ThermalOptions{});
  std::vector<double> t, T;
  for (const auto &x : r.session.samples) {
    t.push_back(x.t_s);
    T.push_back(x.temp_degc);
  }
  const std::vector<double> Tf = sc::fit::thermal_detail::lag_filter(t, T, f.temp.lag_s);
  std::printf("BENCH thermal_lag60_estimated_s %.1f\n", f.temp.lag_s);
  std::printf("BENCH thermal_lag60_gyro_residual_unfiltered_dph %.2f\n", lag_residual_dph(r, f, T));
  std::printf("BENCH thermal_lag60_gyro_residual_filtered_dph %.2f\n", lag_residual_dph(r, f, Tf));
  return 0;
}
