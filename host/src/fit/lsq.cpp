// strapcal host — weighted nonlinear least squares (see lsq.hpp).
//
// Why this combination:
// - The problems are sums of squares of whitened residuals with analytic Jacobians, so the
//   gradient of f = |r|^2 is exact and cheap: 2 J^T r. NLopt's LD_LBFGS (limited-memory BFGS) is
//   the gradient method of NLopt that needs no bounds and no constraints, is robust far from the
//   optimum (line search, no matrix inversion) and converges superlinearly; SLSQP would add
//   nothing (no constraints) and derivative-free methods waste the analytic gradient.
// - L-BFGS stops on a relative change of f; the final digits and the covariance come from
//   Gauss-Newton steps (exact J^T J curvature for a least-squares problem) solved by SVD of the
//   column-scaled Jacobian, with step halving so a step never increases f.
// - Scaling: the variables are z_j = x_j * d_j with d_j the norm of column j of J at x0, so every
//   column of the scaled Jacobian has unit length (Jacobi preconditioning). This makes the
//   L-BFGS metric and the SVD rank test independent of the units (a temperature coefficient in
//   m/s^2/degC^3 and a matrix entry near 1 become comparable).
// - Covariance: cov = s^2 (J^T J)^-1 = s^2 D^-1 V S^-2 V^T D^-1 with s^2 = chi2 / (n - p) when
//   the residual variance is estimated from the data. Rank: singular values below
//   1e-10 * s_max count as zero; a rank-deficient problem is reported (full_rank = false),
//   its covariance has +inf on the unobservable directions' variables.
#include "fit/lsq.hpp"

#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <memory>
#include <type_traits>

#include "io/error.hpp"

namespace sc::fit {
namespace {

struct NloptCtx {
  const LsqProblem *p;
  const Eigen::VectorXd *d;  // column scales
  Eigen::VectorXd x, r;
  Eigen::MatrixXd J;
  int evals = 0;
  nlopt_opt opt = nullptr;
  std::exception_ptr error;  // thrown by the objective, rethrown after nlopt_optimize
};

// NLopt is C: an exception must not unwind through its frames. The objective catches
// everything, keeps the first exception, asks NLopt to stop and returns; solve_lsq rethrows it
// once nlopt_optimize has returned.
double nlopt_objective(unsigned n, const double *z, double *grad, void *data) {
  auto *c = static_cast<NloptCtx *>(data);
  if (c->error) {  // stopped: NLopt may still call once before it checks the stop flag
    if (grad)
      for (unsigned j = 0; j < n; ++j) grad[j] = 0.0;
    return std::numeric_limits<double>::max();
  }
  try {
    for (unsigned j = 0; j < n; ++j) c->x[j] = z[j] / (*c->d)[j];
    ++c->evals;
    c->p->eval(c->x, c->r, grad ? &c->J : nullptr);
    const double f = c->r.squaredNorm();
    if (grad) {
      const Eigen::VectorXd g = 2.0 * (c->J.transpose() * c->r);
      for (unsigned j = 0; j < n; ++j) grad[j] = g[j] / (*c->d)[j];
    }
    return std::isfinite(f) ? f : std::numeric_limits<double>::max();
  } catch (...) {
    if (!c->error) c->error = std::current_exception();
    nlopt_force_stop(c->opt);
    if (grad)
      for (unsigned j = 0; j < n; ++j) grad[j] = 0.0;
    return std::numeric_limits<double>::max();
  }
}

// Owns an nlopt_opt.
struct NloptDeleter {
  void operator()(nlopt_opt o) const { nlopt_destroy(o); }
};
using NloptHandle = std::unique_ptr<std::remove_pointer_t<nlopt_opt>, NloptDeleter>;

const char *nlopt_reason(nlopt_result r) {
  switch (r) {
    case NLOPT_SUCCESS: return "success";
    case NLOPT_STOPVAL_REACHED: return "stopval reached";
    case NLOPT_FTOL_REACHED: return "ftol_rel 1e-14 reached";
    case NLOPT_XTOL_REACHED: return "xtol_rel 1e-12 reached";
    case NLOPT_MAXEVAL_REACHED: return "maxeval reached";
    case NLOPT_MAXTIME_REACHED: return "maxtime reached";
    case NLOPT_ROUNDOFF_LIMITED: return "roundoff limited";
    case NLOPT_FORCED_STOP: return "forced stop";
    case NLOPT_INVALID_ARGS: return "invalid arguments";
    case NLOPT_OUT_OF_MEMORY: return "out of memory";
    default: return "failure";
  }
}

// The SVD of a tall column-scaled Jacobian (rows >= cols) through its column-pivoted QR, as
// Eigen's JacobiSVD does inside (A / scale) P = Q R, R = U S V^T, but without forming the thin
// U (rows x cols, every Jacobi rotation applied to it: most of a fit's SVD time, issue 30):
// the Gauss-Newton step needs only U^T Q^T r, the covariance only S and V. The singular values
// and V are those of JacobiSVD to rounding; a wide matrix (rows < cols) takes JacobiSVD itself.
class TallSvd {
 public:
  TallSvd(const Eigen::MatrixXd &A, bool want_u) : has_u_(want_u) {
    const Eigen::Index m = A.rows(), n = A.cols();
    tall_ = m >= n && n > 0;
    if (!tall_) {
      full_.compute(A, want_u ? Eigen::ComputeThinU | Eigen::ComputeThinV : Eigen::ComputeThinV);
      s_ = full_.singularValues();
      V_ = full_.matrixV();
      return;
    }
    scale_ = A.cwiseAbs().maxCoeff();
    if (!(scale_ > 0)) scale_ = 1.0;
    qr_.compute(A / scale_);
    const Eigen::MatrixXd R = qr_.matrixQR().topRows(n).triangularView<Eigen::Upper>();
    Eigen::JacobiSVD<Eigen::MatrixXd> sr(
        R, want_u ? Eigen::ComputeFullU | Eigen::ComputeFullV : Eigen::ComputeFullV);
    s_ = sr.singularValues() * scale_;
    V_ = qr_.colsPermutation() * sr.matrixV();
    if (want_u) Ur_ = sr.matrixU();
  }
  bool has_u() const { return has_u_; }
  const Eigen::VectorXd &singular_values() const { return s_; }
  const Eigen::MatrixXd &matrix_v() const { return V_; }
  // The minimum-norm least-squares solution of A z = r, singular values at or below
  // rel_threshold * s_max (JacobiSVD::setThreshold) taken as zero.
  Eigen::VectorXd solve(const Eigen::VectorXd &r, double rel_threshold) {
    if (!tall_) {
      full_.setThreshold(rel_threshold);
      return full_.solve(r);
    }
    const Eigen::Index n = s_.size();
    Eigen::VectorXd qtr = r / scale_;
    qtr.applyOnTheLeft(qr_.householderQ().adjoint());
    Eigen::VectorXd y = Ur_.transpose() * qtr.head(n);
    const double cut = std::max(rel_threshold * s_[0], std::numeric_limits<double>::min());
    for (Eigen::Index i = 0; i < n; ++i) y[i] = s_[i] >= cut ? y[i] / (s_[i] / scale_) : 0.0;
    return V_ * y;
  }

 private:
  bool has_u_ = false, tall_ = false;
  double scale_ = 1.0;
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr_;
  Eigen::JacobiSVD<Eigen::MatrixXd> full_;
  Eigen::VectorXd s_;
  Eigen::MatrixXd V_, Ur_;
};

}  // namespace

LsqResult solve_lsq(const LsqProblem &p, const Eigen::VectorXd &x0, const LsqOptions &opt) {
  const int n = p.n_par;
  Eigen::VectorXd x = x0, r(p.n_res);
  Eigen::MatrixXd J(p.n_res, n);
  p.eval(x, r, &J);
  if (!r.allFinite() || !J.allFinite())
    throw Error(sc::ErrorCode::Internal, "fit: residuals are not finite at the starting point");
  Eigen::VectorXd d(n);
  for (int j = 0; j < n; ++j) {
    const double cn = J.col(j).norm();
    d[j] = cn > 0 ? cn : 1.0;
  }
  std::string optimiser;
  if (opt.use_nlopt && n > 0) {
    NloptCtx ctx{&p, &d, x, r, J, 0, nullptr, nullptr};
    const NloptHandle o(nlopt_create(NLOPT_LD_LBFGS, static_cast<unsigned>(n)));
    if (!o) throw Error(sc::ErrorCode::Internal, "fit: cannot create the NLopt optimiser");
    ctx.opt = o.get();
    if (nlopt_set_min_objective(o.get(), nlopt_objective, &ctx) < 0 ||
        nlopt_set_ftol_rel(o.get(), 1e-14) < 0 || nlopt_set_xtol_rel(o.get(), 1e-12) < 0 ||
        nlopt_set_maxeval(o.get(), opt.nlopt_max_eval) < 0)
      throw Error(sc::ErrorCode::Internal, "fit: NLopt refused the optimiser settings");
    std::vector<double> z(static_cast<std::size_t>(n));
    for (int j = 0; j < n; ++j) z[static_cast<std::size_t>(j)] = x[j] * d[j];
    double fmin = 0;
    const nlopt_result res = nlopt_optimize(o.get(), z.data(), &fmin);
    if (ctx.error) std::rethrow_exception(ctx.error);
    // Negative results: INVALID_ARGS, OUT_OF_MEMORY and a forced stop that no exception
    // explains are errors. NLOPT_FAILURE (L-BFGS gave up, typically in its line search) and
    // ROUNDOFF_LIMITED are not: Gauss-Newton below continues (from NLopt's point after a
    // roundoff limit, from x0 after a failure), and the optimiser string says which fired.
    // Real sessions do meet NLOPT_FAILURE (e.g. the CLI regression session after 38
    // evaluations): refusing the fit there would refuse fits that converge.
    if (res == NLOPT_INVALID_ARGS || res == NLOPT_OUT_OF_MEMORY || res == NLOPT_FORCED_STOP)
      throw Error(sc::ErrorCode::Internal, std::string("fit: NLopt LD_LBFGS failed (") +
                                               nlopt_reason(res) + ", result " +
                                               std::to_string(static_cast<int>(res)) + " after " +
                                               std::to_string(ctx.evals) + " evaluations)");
    // NLOPT_FAILURE is not the fit's failure: L-BFGS gave up and Gauss-Newton goes on from x0.
    optimiser = res == NLOPT_FAILURE ? "NLopt LD_LBFGS (its line search gave up after " +
                                           std::to_string(ctx.evals) + " evaluations; not used)"
                                     : std::string("NLopt LD_LBFGS (") + nlopt_reason(res) + ", " +
                                           std::to_string(ctx.evals) + " evaluations)";
    if (res > 0 || res == NLOPT_ROUNDOFF_LIMITED) {
      Eigen::VectorXd xn(n);
      for (int j = 0; j < n; ++j) xn[j] = z[static_cast<std::size_t>(j)] / d[j];
      Eigen::VectorXd rn(p.n_res);
      p.eval(xn, rn, nullptr);
      if (rn.allFinite() && rn.squaredNorm() <= r.squaredNorm()) x = xn;
    }
    p.eval(x, r, &J);
  }
  // Gauss-Newton refinement in the scaled variables. The decomposition is kept while the
  // Jacobian stays the same (a linear problem's, or after a refused step): the same bits, once.
  std::unique_ptr<TallSvd> svd;
  Eigen::MatrixXd Js_svd;
  auto decompose = [&](const Eigen::MatrixXd &Js, bool want_u) -> TallSvd & {
    if (!svd || (want_u && !svd->has_u()) || Js_svd.rows() != Js.rows() ||
        Js_svd.cols() != Js.cols() || Js_svd != Js) {
      svd = std::make_unique<TallSvd>(Js, want_u);
      Js_svd = Js;
    }
    return *svd;
  };
  int it = 0;
  for (; it < opt.max_gn_iter; ++it) {
    const Eigen::MatrixXd Js = J * d.cwiseInverse().asDiagonal();
    const Eigen::VectorXd dz = -decompose(Js, true).solve(r, 1e-10);
    const Eigen::VectorXd dx = dz.cwiseQuotient(d);
    const double f0 = r.squaredNorm();
    double step = 1.0;
    bool accepted = false;
    // The full step is tried with its Jacobian (it is usually taken, and the next iteration
    // needs J there); a halved step is tried without. The residuals do not depend on whether J
    // is asked for, so r and J are those of a separate evaluation at the accepted point; a
    // refused step leaves x, r and J as they were.
    Eigen::VectorXd rn(p.n_res);
    Eigen::MatrixXd Jn;
    int taken = -1;
    for (int h = 0; h < 8; ++h, step *= 0.5) {
      const Eigen::VectorXd xn = x + step * dx;
      p.eval(xn, rn, h == 0 ? &Jn : nullptr);
      if (rn.allFinite() && rn.squaredNorm() <= f0 * (1 + 1e-15)) {
        x = xn;
        accepted = true;
        taken = h;
        break;
      }
    }
    if (taken == 0) {
      r.swap(rn);
      J.swap(Jn);
    } else if (accepted) {
      p.eval(x, r, &J);
    }
    if (!accepted || dz.norm() * step < 1e-10 * (1.0 + (x.cwiseProduct(d)).norm())) break;
  }
  if (!optimiser.empty()) optimiser += " + ";
  optimiser += "Gauss-Newton (" + std::to_string(it + 1) + " iterations)";

  LsqResult out;
  out.x = x;
  out.r = r;
  out.chi2 = r.squaredNorm();
  out.optimiser = optimiser;
  const int dof = p.n_res - opt.n_prior - n;
  out.chi2_dof = dof > 0 ? out.chi2 / dof : 1.0;
  if (!opt.want_cov) return out;
  // Singular values and V are the same bits whether or not U was formed.
  const TallSvd &dec = decompose(J * d.cwiseInverse().asDiagonal(), false);
  const Eigen::VectorXd &s = dec.singular_values();
  const double smax = s.size() ? s[0] : 0.0;
  int rank = 0;
  for (int i = 0; i < s.size(); ++i)
    if (s[i] > 1e-10 * smax) ++rank;
  out.rank = rank;
  out.full_rank = rank == n;
  out.condition = (rank == n && n > 0) ? smax / s[n - 1] : std::numeric_limits<double>::infinity();
  const double scale = opt.scale_by_residual ? out.chi2_dof : 1.0;
  Eigen::MatrixXd covz = Eigen::MatrixXd::Zero(n, n);
  const Eigen::MatrixXd &V = dec.matrix_v();
  for (int i = 0; i < rank; ++i) covz += (V.col(i) * V.col(i).transpose()) / (s[i] * s[i]);
  out.cov = scale * (d.cwiseInverse().asDiagonal() * covz * d.cwiseInverse().asDiagonal());
  if (rank < n) {
    // Variables touched by the null space get an infinite variance.
    for (int i = rank; i < n; ++i)
      for (int j = 0; j < n; ++j)
        if (std::abs(V(j, i)) > 1e-6) out.cov(j, j) = std::numeric_limits<double>::infinity();
  }
  return out;
}

}  // namespace sc::fit
