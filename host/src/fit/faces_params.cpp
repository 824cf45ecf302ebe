// strapcal host — the six-face fit's parameters and entries (faces_params.hpp; docs/fit.md,
// "Six-face method").
#include "fit/faces_params.hpp"

#include <algorithm>
#include <cmath>

#include "io/constants.hpp"
#include "io/params_json.hpp"
#include "io/printf.hpp"

namespace sc::fit::faces_detail {
namespace {
constexpr double kMinTempSpanDegc = 2.0;
}  // namespace

void fill_params(FitResult &res, const Solution &x, bool has_temp, const std::string &serial) {
  using Eigen::MatrixXd;
  sc_params_t &p = res.params;
  sc_params_identity(&p, x.wa, x.wg);
  p.t_ref_degc = x.t_ref;
  p.t_min_degc = x.t_min;
  p.t_max_degc = x.t_max;
  for (int i = 0; i < 3; ++i) {
    p.acc.bias[i][0] = x.ba[i];
    p.gyr.bias[i][0] = x.bg[i];
    for (int j = 0; j < 3; ++j) {
      p.acc.m[i][j] = x.L(i, j);
      p.gyr.m[i][j] = x.Mg(i, j);
      p.g_sens_rad_s_per_mps2[i][j] = x.G(i, j);
    }
  }
  // Entries: every term of the model, in the order of fit_session, each with its id (the
  // name is id.name(): callers find terms by the id, e.g. compare_with_truth).
  using PI = ParamId;
  using T = PI::Triad;
  using K = PI::Kind;
  auto add = [&](const PI &id, const std::string &unit, double sigma2, bool fitted) {
    ParamEntry e;
    e.id = id;
    e.name = id.name();
    e.unit = unit;
    e.value = id.in(p);
    e.fitted = fitted;
    e.sigma = fitted ? std::sqrt(std::max(0.0, sigma2)) : 0.0;
    res.entries.push_back(e);
  };
  const char *pw[4] = {"", "/degC", "/degC^2", "/degC^3"};
  auto add_triad = [&](T t, const std::string &unit, const MatrixXd &cov_b, int b_off,
                       const MatrixXd &cov_m, bool lower) {
    for (int i = 0; i < 3; ++i)
      for (int q = 0; q < 4; ++q)
        add({t, K::Bias, i, q}, unit + pw[q], q == 0 ? cov_b(b_off + i, b_off + i) : 0.0, q == 0);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        double v2 = 0;
        bool fitted = true;
        if (lower) {
          fitted = j <= i;
          for (int k = 0; k < 6; ++k)
            if (kLower[k][0] == i && kLower[k][1] == j) v2 = cov_m(3 + k, 3 + k);
        } else {
          v2 = cov_m(3 * i + j, 3 * i + j);
        }
        add({t, K::Matrix, i, j}, "1", v2, fitted);
      }
    for (int i = 0; i < 3; ++i)
      for (int q = 1; q <= 2; ++q) add({t, K::ScaleTc, i, q}, std::string("1") + pw[q], 0, false);
  };
  add_triad(T::Acc, "m/s^2", x.cov_acc, 0, x.cov_acc, true);
  add_triad(T::Gyr, "rad/s", x.cov_gs, 0, x.cov_gm, false);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      add({T::Gyr, K::GSens, i, j}, "(rad/s)/(m/s^2)", x.cov_gs(3 + 3 * i + j, 3 + 3 * i + j),
          x.g_fitted);
  for (int i = 0; i < 3; ++i) {
    add({T::Acc, K::AccK2, i, 0}, "1/(m/s^2)", 0, false);
    for (int k = 0; k < SC_GSENS2_TERMS; ++k)
      add({T::Gyr, K::GSens2, i, k}, "(rad/s)/(m/s^2)^2", 0, false);
  }
  res.warnings.push_back(
      "six-face method: accelerometer K2 (3 terms) and gyro quadratic g-sensitivity G2 (18 "
      "terms) held at 0: on the faces K2 g^2 cannot be told from the bias (a K2 the unit has "
      "is in the biases); record tilted poses and use the scalar method to fit it");
  const bool span = has_temp && res.session_t_max_degc - res.session_t_min_degc >= kMinTempSpanDegc;
  res.warnings.push_back(
      "six-face method: the temperature terms (bias c1..c3, scale s1, s2 of both triads: 30 "
      "terms) are held at 0 (nominal): the six-face method does not determine them" +
      std::string(span ? " (the session spans " +
                             text::printf_line("%.1f degC",
                                               res.session_t_max_degc - res.session_t_min_degc) +
                             "; use the scalar method on a thermal session)"
                       : ""));
  if (!has_temp)
    res.warnings.push_back(
        "the session has no temperature column: the calibration is valid at one temperature, "
        "taken as T_ref = 25 degC");
  set_serial(res.params, serial);
}

}  // namespace sc::fit::faces_detail
