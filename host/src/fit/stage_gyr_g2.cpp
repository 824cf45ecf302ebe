// strapcal host — fit engine: the gyro's quadratic g-sensitivity G2 in the static stage, fitted
// only when the data supports it (see engine.hpp, docs/fit.md "Gyro G2").
#include "io/constants.hpp"
#include "fit/engine.hpp"

namespace sc::fit::detail {

namespace {

// 1 (deg/h)/g^2 in (rad/s)/(m/s^2)^2.
constexpr double kDphPerG2 = kPi / 180.0 / 3600.0 / (kStandardGravity_mps2 * kStandardGravity_mps2);

double bic_of(const LsqResult &r, double n, int np) {
  return n * std::log(std::max(r.chi2, 1e-300) / n) + np * std::log(n);
}

}  // namespace

// The G2 columns are added to the chosen model (same temperature order, same whitening: pose
// floor and slow drift); they are kept when the model with them has full rank, every G2 sigma
// is within the plausible range, and its BIC (the criterion of the temperature orders) is lower
// than without them. At rest |a| = g, so ax^2 + ay^2 + az^2 is the same at every pose: the
// isotropic part of G2 is a bias there and cannot be told from b_g. G2 is fitted trace-free
// (per gyro axis the coefficients of the three squares sum to 0: 15 free terms); its isotropic
// part stays in the bias, exact for every specific force of magnitude g.
void Engine::gyr_try_g2(const GyrStaticModel &bm, const LsqResult & /*best*/, bool use_rw,
                        const RwWhitener &rw, GyrStaticModel *out_m, LsqResult *out_r) {
  g2_why.clear();
  g2_note.clear();
  if (!opt.fit_gyr_g2) {
    g2_why = "by option (--no-g2)";
    return;
  }
  if (!bm.with_g) {
    g2_why = "not fitted: the linear g-sensitivity G is itself not determined by these poses";
    return;
  }
  GyrStaticModel m = bm;
  m.with_g2 = true;
  const LinearLs L = use_rw ? rw_system(m, rw) : gyr_static_system(m);
  if (L.y.size() <= m.np()) {
    g2_why = "not observable: fewer rest equations than terms";
    return;
  }
  LsqResult r15 = solve_linear(L);
  if (!r15.full_rank) {
    g2_why = "not observable from these poses (rank " + std::to_string(r15.rank) + " of " +
             std::to_string(r15.x.size()) +
             "): the products a_i a_j need rests at many distinct poses (corners, edges)";
    return;
  }
  // The pose floor was estimated without G2, and a real G2 inflates it: re-estimated with G2
  // (two iterations, as in fit_gyr_static), and the model without G2 refitted with that same
  // floor, so that the BIC compares like with like. Restored when G2 is not kept.
  const double floor_keep = gyr_floor2;
  RwWhitener rw2;
  auto system = [&](const GyrStaticModel &mm) {
    return use_rw ? rw_system(mm, rw2) : gyr_static_system(mm);
  };
  for (int it = 0; it < 2 && r15.full_rank; ++it) {
    gyr_floor2 = gyr_floor_estimate(m, r15.x);
    if (use_rw) rw2 = rw_whitener(gyr_drift);
    r15 = solve_linear(system(m));
  }
  const LsqResult without = solve_linear(system(bm));
  auto reject = [&](const std::string &why) {
    gyr_floor2 = floor_keep;
    g2_why = why;
  };
  if (!r15.full_rank || !without.full_rank)
    return reject(
        "not observable from these poses (rank deficient with the re-estimated pose "
        "floor)");
  // Expanded to the 18 terms of sc/params.h: per axis G2 = (p0, p1, -(p0 + p1), p2, p3, p4).
  const int c0 = m.g2_col(), n15 = static_cast<int>(r15.x.size());
  MatrixXd T = MatrixXd::Zero(n15 + 3, n15);
  for (int k = 0; k < c0; ++k) T(k, k) = 1;
  for (int i = 0; i < 3; ++i) {
    const int o = c0 + 6 * i, p = c0 + 5 * i;
    T(o + 0, p + 0) = 1;
    T(o + 1, p + 1) = 1;
    T(o + 2, p + 0) = T(o + 2, p + 1) = -1;
    for (int k = 0; k < 3; ++k) T(o + 3 + k, p + 2 + k) = 1;
  }
  for (int k = c0 + 15; k < n15; ++k) T(k + 3, k) = 1;
  LsqResult r = r15;
  r.x = T * r15.x;
  r.cov = T * r15.cov * T.transpose();
  m.g2_expanded = true;
  double smax = 0;
  for (int k = 0; k < 18; ++k)
    smax = std::max(smax, std::sqrt(std::max(0.0, r.cov(m.g2_col() + k, m.g2_col() + k))));
  if (smax > plausible_range("gyr.g_sens2.0.0"))
    return reject("not determined by these poses (1-sigma up to " +
                  text::printf_line("%.3g (deg/h)/g^2", smax / kDphPerG2) +
                  " against a plausible range of " +
                  text::printf_line("%.3g", plausible_range("gyr.g_sens2.0.0") / kDphPerG2) + ")");
  const double n = static_cast<double>(L.y.size());
  const double b0 = bic_of(without, n, bm.np()), b1 = bic_of(r, n, bm.np() + 15);
  g2_note = "; G2 by BIC {without " + text::printf_line("%.1f", b0) + ", with " +
            text::printf_line("%.1f", b1) + "}";
  if (b1 < b0) {
    *out_m = m;
    *out_r = r;
    return;
  }
  reject("not supported by the data (BIC " + text::printf_line("%.1f", b1) + " with it against " +
         text::printf_line("%.1f", b0) + " without; its 1-sigma up to " +
         text::printf_line("%.3g (deg/h)/g^2", smax / kDphPerG2) + ")");
}

}  // namespace sc::fit::detail
