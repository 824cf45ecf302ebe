// strapcal host — what no export target carries of the nonlinear terms (export.hpp,
// nonlinear_notes; docs/export.md "Nonlinear terms").
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "io/constants.hpp"
#include "export/export.hpp"
#include "io/printf.hpp"

namespace sc::exporter {

double acc_full_scale_mps2(const sc_params_t &p) {
  const double sat = p.acc.sat_counts > 0 ? p.acc.sat_counts : SC_SAT_COUNTS_DEFAULT;
  return sat * p.acc.lsb_weight;
}

double k2_max_abs(const sc_params_t &p) {
  double v = 0;
  for (int i = 0; i < 3; ++i) v = std::max(v, std::fabs(p.acc_k2_s2_per_m[i]));
  return v;
}

// max over gyro axes of max_{|f| = 1} |G2_i q(f)|: the spectral radius of the symmetric form
// with G2_i's squares on the diagonal and half its cross products off it.
double g2_max_gain(const sc_params_t &p) {
  double v = 0;
  for (int i = 0; i < 3; ++i) {
    const double *c = p.g_sens2_rad_s_per_mps2sq[i];
    Eigen::Matrix3d Q;
    Q << c[0], c[3] / 2, c[4] / 2, c[3] / 2, c[1], c[5] / 2, c[4] / 2, c[5] / 2, c[2];
    const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(Q).eigenvalues();
    v = std::max(v, ev.cwiseAbs().maxCoeff());
  }
  return v;
}

std::vector<std::string> nonlinear_notes(const sc_params_t &p, const std::string &target) {
  std::vector<std::string> w;
  const double fs = acc_full_scale_mps2(p);
  const double k2 = k2_max_abs(p);
  if (k2 > 0)
    w.push_back(
        target + " has no accelerometer nonlinearity term: K2 (largest |K2| " +
        text::printf_line(
            "%.3g mg/g^2) is left out; it leaves up to %.3g mg at 1 g along an axis "
            "and %.3g mg at the full scale",
            k2 * kStandardGravity_mps2 * 1e3,
            k2 * kStandardGravity_mps2 * kStandardGravity_mps2 / kStandardGravity_mps2 * 1e3,
            k2 * fs * fs / kStandardGravity_mps2 * 1e3) +
        text::printf_line(" (%.3g g; about %.3g m/s^2 and %.3g m/s^2)", fs / kStandardGravity_mps2,
                          k2 * kStandardGravity_mps2 * kStandardGravity_mps2, k2 * fs * fs));
  const double g2 = g2_max_gain(p);
  if (g2 > 0) {
    const double dph = 180.0 / kPi * 3600.0;
    w.push_back(
        target + " has no quadratic gyro g-sensitivity: G2 is left out; it leaves up to " +
        text::printf_line("%.3g deg/h at 1 g and %.3g deg/s at the accelerometer full scale "
                          "(%.3g g), worst gyro axis and direction",
                          g2 * kStandardGravity_mps2 * kStandardGravity_mps2 * dph,
                          g2 * fs * fs * 180.0 / kPi, fs / kStandardGravity_mps2));
  }
  return w;
}

}  // namespace sc::exporter
