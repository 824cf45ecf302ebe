// strapcal host — weighted nonlinear least squares for the fit stages: NLopt LD_LBFGS on the
// column-scaled problem, Gauss-Newton refinement, and the covariance from the Jacobian at the
// optimum (rank-checked SVD). docs/fit.md, "Optimiser".
#pragma once

#include <Eigen/Dense>
#include <functional>
#include <string>

namespace sc::fit {

struct LsqProblem {
  int n_res = 0;
  int n_par = 0;
  // Whitened residuals r (n_res) at x and, when J != nullptr, their Jacobian (n_res x n_par).
  std::function<void(const Eigen::VectorXd &x, Eigen::VectorXd &r, Eigen::MatrixXd *J)> eval;
};

struct LsqOptions {
  bool use_nlopt = true;  // false: Gauss-Newton only (linear or nearly linear problems)
  int max_gn_iter = 20;
  int nlopt_max_eval = 2000;
  // Residual-variance factor: true scales the covariance by chi2/(n - p) (the usual
  // "sigma^2 (J^T J)^-1" with the variance estimated from the residuals).
  bool scale_by_residual = true;
  // Number of residuals that are priors (not data): not counted as data in n - p.
  int n_prior = 0;
  // false: x, r, chi2 and chi2_dof only (a held-out refit): no decomposition at the optimum,
  // cov empty, rank 0, condition 0, full_rank false.
  bool want_cov = true;
};

struct LsqResult {
  Eigen::VectorXd x;
  Eigen::MatrixXd cov;  // covariance of x (scaled by chi2_dof when requested)
  double chi2 = 0;
  double chi2_dof = 1;
  double condition = 0;  // of the column-scaled Jacobian
  int rank = 0;
  bool full_rank = false;
  std::string optimiser;  // algorithm and the stopping criterion that fired
  Eigen::VectorXd r;      // residuals at x
};

// Minimises |r(x)|^2 from x0. Throws sc::Error (ErrorCode::Internal) if the residuals are not
// finite at x0 or NLopt fails outright (invalid arguments, out of memory, an unexplained forced
// stop; a generic L-BFGS failure or a roundoff limit leaves the work to Gauss-Newton). An exception
// thrown by p.eval reaches the caller unchanged: inside NLopt it is caught, NLopt is stopped,
// and it is rethrown after nlopt_optimize returns (never unwound through NLopt's C frames).
LsqResult solve_lsq(const LsqProblem &p, const Eigen::VectorXd &x0, const LsqOptions &opt);

}  // namespace sc::fit
