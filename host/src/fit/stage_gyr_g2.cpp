// strapcal host — fit engine: the gyro's quadratic g-sensitivity G2 in the static stage, fitted
// only when the data supports it (see engine.hpp, docs/fit.md "Gyro G2").
#include "fit/engine.hpp"

namespace sc::fit::detail {

namespace {

// 1 (deg/h)/g^2 in (rad/s)/(m/s^2)^2.
constexpr double kDphPerG2 =
    M_PI / 180.0 / 3600.0 / (kStandardGravity_mps2 * kStandardGravity_mps2);

double bic_of(const LsqResult &r, double n, int np) {
  return n * std::log(std::max(r.chi2, 1e-300) / n) + np * std::log(n);
}

}  // namespace

// The 18 G2 columns are added to the chosen model (same temperature order, same whitening:
// pose floor and slow drift); they are kept when the model with them has full rank, every
// G2 sigma is within the plausible range, and its BIC (the criterion of the temperature
// orders) is lower than without them.
void Engine::gyr_try_g2(const GyrStaticModel &bm, const LsqResult &best, bool use_rw,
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
  const LsqResult r = solve_linear(L);
  if (!r.full_rank) {
    g2_why = "not observable from these poses (rank " + std::to_string(r.rank) + " of " +
             std::to_string(r.x.size()) +
             "): the products a_i a_j need rests at many distinct poses (corners, edges)";
    return;
  }
  double smax = 0;
  for (int k = 0; k < 18; ++k)
    smax = std::max(smax, std::sqrt(std::max(0.0, r.cov(m.g2_col() + k, m.g2_col() + k))));
  if (smax > plausible_range("gyr.g_sens2.0.0")) {
    g2_why = "not determined by these poses (1-sigma up to " +
             fmt("%.3g (deg/h)/g^2", smax / kDphPerG2) + " against a plausible range of " +
             fmt("%.3g", plausible_range("gyr.g_sens2.0.0") / kDphPerG2) + ")";
    return;
  }
  const double n = static_cast<double>(L.y.size());
  const double b0 = bic_of(best, n, bm.np()), b1 = bic_of(r, n, m.np());
  g2_note = "; G2 by BIC {without " + fmt("%.1f", b0) + ", with " + fmt("%.1f", b1) + "}";
  if (b1 < b0) {
    *out_m = m;
    *out_r = r;
    return;
  }
  g2_why = "not supported by the data (BIC " + fmt("%.1f", b1) + " with it against " +
           fmt("%.1f", b0) + " without; its 1-sigma up to " +
           fmt("%.3g (deg/h)/g^2", smax / kDphPerG2) + ")";
}

}  // namespace sc::fit::detail
