// strapcal host — fit engine: whether the accelerometer's second-order nonlinearity K2 is
// observable from the session's poses (see engine.hpp, docs/fit.md "Accelerometer K2").
#include "fit/engine.hpp"

namespace sc::fit::detail {

namespace {

// 1 mg/g^2 in 1/(m/s^2).
constexpr double kMgPerG2 = 1e-3 / kStandardGravity_mps2;
// K2 is fitted only when the poses determine every axis's K2 to this 1-sigma or better: half of
// the typical MEMS part's upper figure (0.1..1 mg/g^2). A sigma above it cannot tell a typical
// part's K2 from none, and the term would only add its variance to the biases and scales.
constexpr double kK2MaxSigma = 0.5 * kMgPerG2;

}  // namespace

// On the scalar method's |a| = g, K2 adds -K2_i g^2 c_i^3 to a pose whose gravity has direction
// cosine c_i on axis i, the bias c_i and the scale c_i^2: with poses only along the axes (c_i in
// {-1, 0, 1}) c^3 = c, K2 is the bias; it needs tilted poses (corners, edges). Decided once,
// with white noise only, on the richest supported temperature model (then the constant one);
// the temperature order is chosen after, with K2 in every candidate when it is observable here.
bool Engine::acc_k2_observable() {
  std::string why;
  // The richest temperature model the poses support first (on a thermal session the constant
  // model leaves the drift in the residuals and its scaled sigmas), then the constant one.
  for (int kb : {temp_cap, 0}) {
    const AccModel m{kb, std::min(kb, 2), true};
    double worst = 0;
    if (chunks.size() <= static_cast<std::size_t>(m.np())) {
      why = "more parameters than static chunks";
      continue;
    }
    const double keep = acc_floor2;
    acc_floor2 = 0;
    LsqOptions lo;
    lo.use_nlopt = false;
    const LsqResult r = solve_lsq(acc_problem(m), acc_x0(m), lo);
    acc_floor2 = keep;
    if (!r.full_rank) {
      why = "rank " + std::to_string(r.rank) + " of " + std::to_string(m.np());
      continue;
    }
    for (int i = 0; i < 3; ++i)
      worst = std::max(worst, std::sqrt(std::max(0.0, r.cov(m.k2_col() + i, m.k2_col() + i))));
    if (worst <= kK2MaxSigma) return true;
    why = "its 1-sigma would be " + text::printf_line("%.3g mg/g^2", worst / kMgPerG2) +
          ", more than " + text::printf_line("%.2g mg/g^2", kK2MaxSigma / kMgPerG2);
    if (kb == 0) break;
  }
  res.warnings.push_back(
      "accelerometer K2 (second-order nonlinearity): 3 terms held at 0, not observable from "
      "these poses (" +
      why +
      "): K2 needs poses whose gravity is tilted from the sensing axes (corners, edges), "
      "not only the six faces; a K2 the unit has stays in the biases and scales");
  return false;
}

// Observable is not enough: a unit without K2 gets an estimated K2 whose noise makes a second
// session worse. At the chosen temperature order the model without K2 is fitted too, and both
// are scored on held-out rests; K2 stays only when the model without it is not within the
// score's sampling spread (sqrt(2/n) relative, the rule of the temperature order) of the model
// with it. The folds hold about two rests each (dealt by temperature like the order's four):
// with four folds on an 18-rest plan a refit of 13-14 rests for 12 or more terms is too weak
// to score a K2 model (scores of 1400-2600 where the model needs K2; docs/fit.md).
Engine::K2Verdict Engine::acc_k2_pays(const AccModel &with, const VectorXd &x_with,
                                      const std::vector<int> &fold4, int folds4) {
  K2Verdict v;
  const AccModel without{with.kb, with.ks, false};
  LsqOptions lo;
  lo.use_nlopt = true;
  v.without = solve_lsq(acc_problem(without), acc_x0(without), lo);
  if (!v.without.full_rank) return v;  // the model without K2 is not determined: K2 stays
  v.cv_without4 = acc_cv(without, v.without.x, fold4, folds4);
  v.folds = std::max(folds4, static_cast<int>(ints.size() / 2));
  const std::vector<int> fold = interval_folds(v.folds);
  v.cv_with = acc_cv(with, x_with, fold, v.folds);
  v.cv_without = acc_cv(without, v.without.x, fold, v.folds);
  const double spread = std::sqrt(2.0 / std::max<double>(1.0, static_cast<double>(ints.size())));
  v.keep = !(v.cv_without <= v.cv_with * (1 + spread));
  return v;
}

}  // namespace sc::fit::detail
