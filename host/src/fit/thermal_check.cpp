// strapcal host — a calibration checked on a thermal ramp (thermal.hpp, check_on_ramp).
#include <cmath>
#include <map>

#include <Eigen/Dense>

#include "fit/evaluate.hpp"
#include "fit/thermal.hpp"

namespace sc::fit {

RampCheck check_on_ramp(const Session &ramp, const sc_params_t &p_in, double g_mps2) {
  const sc_params_t p = params_for_session(p_in, ramp);
  struct Bin {
    Eigen::Vector3d a = Eigen::Vector3d::Zero(), w = Eigen::Vector3d::Zero();
    double n = 0;
  };
  std::map<long, Bin> bins;
  for (const Sample &x : ramp.samples) {
    double a[3], w[3];
    sc_ref_compensate(&p, x.acc, x.gyr, x.temp_degc, a, w);
    Bin &b = bins[static_cast<long>(std::floor(x.temp_degc))];
    b.a += Eigen::Vector3d(a[0], a[1], a[2]);
    b.w += Eigen::Vector3d(w[0], w[1], w[2]);
    b.n += 1;
  }
  RampCheck c;
  Eigen::Vector3d wm = Eigen::Vector3d::Zero();
  for (auto &kv : bins) {
    kv.second.a /= kv.second.n;
    kv.second.w /= kv.second.n;
    wm += kv.second.w;
  }
  c.bins = bins.size();
  if (bins.empty()) return c;
  wm /= static_cast<double>(bins.size());
  double sa = 0, sg = 0;
  for (const auto &kv : bins) {
    sa += std::pow(kv.second.a.norm() - g_mps2, 2);
    sg += (kv.second.w - wm).squaredNorm();
  }
  c.acc_g_rms_mps2 = std::sqrt(sa / static_cast<double>(bins.size()));
  c.gyr_spread_rms_rad_s = std::sqrt(sg / static_cast<double>(bins.size()));
  return c;
}

}  // namespace sc::fit
