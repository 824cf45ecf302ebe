// strapcal host — the six-face fit's parameters and entries (internal to fit/faces*.cpp).
#pragma once

#include <Eigen/Dense>
#include <string>

#include "fit/fit.hpp"

namespace sc::fit::faces_detail {

// What the six-face stages determined: count weights, temperatures, the terms and their
// covariances (acc: b 3, L 6, rho 3; gyro at rest: b 3, G 9 row-major; M_g 9 row-major).
struct Solution {
  double wa, wg;
  double t_ref, t_min, t_max;
  Eigen::Vector3d ba;
  Eigen::Matrix3d L;
  Eigen::Vector3d bg;
  Eigen::Matrix3d G, Mg;
  Eigen::MatrixXd cov_acc, cov_gs, cov_gm;
  bool g_fitted;
};

// res.params and res.entries (every term of the model, in the order of fit_session, the held
// ones marked), the held terms' warnings and the serial.
void fill_params(FitResult &res, const Solution &x, bool has_temp, const std::string &serial);

}  // namespace sc::fit::faces_detail
