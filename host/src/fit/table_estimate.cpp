// strapcal host — the rate-table estimator (table_detail.hpp; docs/fit.md, "Rate-table
// method", steps 2-5).
#include <algorithm>
#include <cmath>
#include <string>

#include "io/constants.hpp"
#include "fit/rotation_lower.hpp"
#include "fit/table_detail.hpp"
#include "io/error.hpp"

namespace sc::fit::table_detail {

namespace {

// Weighted linear least squares on whitened rows; throws NotObservable when rank-deficient.
VectorXd solve_ls(const MatrixXd &X, const VectorXd &y, const char *what, VectorXd *r,
                  MatrixXd *cov, double *cond) {
  Eigen::ColPivHouseholderQR<MatrixXd> qr(X);
  qr.setThreshold(1e-10);
  if (qr.rank() < X.cols())
    throw Error(ErrorCode::NotObservable,
                std::string("rate-table fit: ") + what + " is not determined by these mountings");
  VectorXd th = qr.solve(y);
  if (r) *r = X * th - y;
  if (cov || cond) {
    const MatrixXd N = X.transpose() * X;
    if (cov) *cov = N.ldlt().solve(MatrixXd::Identity(N.rows(), N.cols()));
    if (cond) {
      const VectorXd d = N.diagonal().cwiseSqrt().cwiseInverse();
      Eigen::JacobiSVD<MatrixXd> svd(X * d.asDiagonal());
      const VectorXd &sv = svd.singularValues();
      *cond = sv(sv.size() - 1) > 0 ? sv(0) / sv(sv.size() - 1) : 0;
    }
  }
  return th;
}

}  // namespace

Output estimate(const Inputs &in, const Model &m, bool with_stats) {
  Output o;
  const int M = m.n_mount;
  // Accelerometer: B x_m - c = g u_m, theta = [B row-major, c].
  {
    MatrixXd X = MatrixXd::Zero(3 * M, 12);
    VectorXd y(3 * M);
    for (int k = 0; k < M; ++k) {
      const double sw = std::sqrt(m.w_acc[std::size_t(k)]);
      for (int i = 0; i < 3; ++i) {
        const int row = 3 * k + i;
        for (int j = 0; j < 3; ++j) X(row, 3 * i + j) = sw * in.xa[std::size_t(k)][j];
        X(row, 9 + i) = -sw;
        y(row) = sw * m.g * m.u[std::size_t(k)][i];
      }
    }
    const VectorXd th = solve_ls(X, y, "the accelerometer (six-position)", &o.r_acc, nullptr,
                                 with_stats ? &o.cond_acc : nullptr);
    Matrix3d B;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) B(i, j) = th(3 * i + j);
    Matrix3d Q;
    rotation_times_lower(B, Q, o.L);
    o.ba = B.fullPivLu().solve(Vector3d(th(9), th(10), th(11)));
  }
  o.n.resize(std::size_t(M));
  for (int k = 0; k < M; ++k)
    o.n[std::size_t(k)] = (o.L * (in.xa[std::size_t(k)] - o.ba)).normalized();
  // Gyro step 1a: per mounting k, y_j = d_k r_j (1 + eps) + c_k over its spins (d_k = A n_k,
  // the rate vector per unit table rate; c_k the offset): a straight line per component.
  const int J = static_cast<int>(in.y.size());
  o.d.assign(std::size_t(M), Vector3d::Zero());
  o.c.assign(std::size_t(M), Vector3d::Zero());
  o.var_c.assign(std::size_t(M), 0.0);
  o.var_d.assign(std::size_t(M), 0.0);
  o.r_y = VectorXd::Zero(3 * J);
  o.p_y = 6 * M;
  for (int k = 0; k < M; ++k) {
    double S = 0, Sr = 0, Srr = 0;
    Vector3d Sy = Vector3d::Zero(), Sry = Vector3d::Zero();
    for (int j = 0; j < J; ++j) {
      if (m.spin_mount[std::size_t(j)] != k) continue;
      const double w = m.w_y[std::size_t(j)], r = m.spin_rate[std::size_t(j)] * (1.0 + in.eps);
      S += w;
      Sr += w * r;
      Srr += w * r * r;
      Sy += w * in.y[std::size_t(j)];
      Sry += w * r * in.y[std::size_t(j)];
    }
    const double det = S * Srr - Sr * Sr;
    if (!(det > 1e-12 * S * Srr))
      throw Error(ErrorCode::NotObservable,
                  "rate-table fit: a mounting's spins do not span two distinct rates");
    o.d[std::size_t(k)] = (S * Sry - Sr * Sy) / det;
    o.c[std::size_t(k)] = (Srr * Sy - Sr * Sry) / det;
    o.var_d[std::size_t(k)] = S / det;  // of one component, at these weights
    o.var_c[std::size_t(k)] = Srr / det;
    for (int j = 0; j < J; ++j) {
      if (m.spin_mount[std::size_t(j)] != k) continue;
      const double r = m.spin_rate[std::size_t(j)] * (1.0 + in.eps);
      o.r_y.segment<3>(3 * j) =
          std::sqrt(m.w_y[std::size_t(j)]) *
          (o.d[std::size_t(k)] * r + o.c[std::size_t(k)] - in.y[std::size_t(j)]);
    }
  }
  // Gyro step 1b: d_k = A n_k, theta = A row-major (the table axes n_k from the accelerometer).
  Matrix3d A;
  {
    MatrixXd X = MatrixXd::Zero(3 * M, 9);
    VectorXd y(3 * M);
    for (int k = 0; k < M; ++k) {
      const double sw = std::sqrt(m.w_d[std::size_t(k)]);
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) X(3 * k + i, 3 * i + j) = sw * o.n[std::size_t(k)][j];
        y(3 * k + i) = sw * o.d[std::size_t(k)][i];
      }
    }
    const VectorXd th = solve_ls(X, y, "the gyro matrix (table rates)", &o.r_d, nullptr,
                                 with_stats ? &o.cond_y : nullptr);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) A(i, j) = th(3 * i + j);
    o.Mg = A.inverse();
  }
  // Gyro step 2: c_m + delta_m = b + g G n_m + W_a A n_m, theta = [b, G row-major, (W_a)].
  {
    const int pg = m.fit_g ? 9 : 0;
    const int po = m.omega_known ? 0 : 1;
    o.p_c = 3 + pg + po;
    const int rows = 3 * M + po;
    MatrixXd X = MatrixXd::Zero(rows, o.p_c);
    VectorXd y(rows);
    for (int k = 0; k < M; ++k) {
      const double sw = std::sqrt(m.w_c[std::size_t(k)]);
      const Vector3d an = A * o.n[std::size_t(k)];
      for (int i = 0; i < 3; ++i) {
        const int row = 3 * k + i;
        X(row, i) = sw;
        for (int j = 0; j < pg / 3; ++j) X(row, 3 + 3 * i + j) = sw * m.g * o.n[std::size_t(k)][j];
        double lhs = o.c[std::size_t(k)][i] + in.delta[std::size_t(k)][i] + in.common[i];
        if (m.omega_known)
          lhs -= m.omega * an[i];
        else
          X(row, 3 + pg) = sw * an[i];
        y(row) = sw * lhs;
      }
    }
    if (po) {
      const double sw = std::sqrt(m.w_omega);
      X(3 * M, 3 + pg) = sw;
      y(3 * M) = sw * in.omega_obs;
    }
    const VectorXd th = solve_ls(X, y, "the gyro bias and g-sensitivity", &o.r_c, nullptr,
                                 with_stats ? &o.cond_c : nullptr);
    o.bg = th.head<3>();
    if (m.fit_g)
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) o.G(i, j) = th(3 + 3 * i + j);
    o.omega = m.omega_known ? m.omega : th(3 + pg);
    if (po) o.r_c.conservativeResize(3 * M);  // the prior row is not a residual of the data
  }
  return o;
}

// The output parameters in a fixed order: L lower (6), b_a (3), M_g (9), b_g (3), G (9).
VectorXd pack(const Output &o) {
  VectorXd v(30);
  for (int k = 0; k < 6; ++k) v(k) = o.L(kLower[k][0], kLower[k][1]);
  for (int i = 0; i < 3; ++i) {
    v(6 + i) = o.ba(i);
    v(18 + i) = o.bg(i);
    for (int j = 0; j < 3; ++j) {
      v(9 + 3 * i + j) = o.Mg(i, j);
      v(21 + 3 * i + j) = o.G(i, j);
    }
  }
  return v;
}

// Floor f^2 (a variance added to every residual's white variance) such that the residuals'
// chi2 equals their degrees of freedom; 0 when the white noise explains them. r: residuals in
// physical units, v: their white variances.
double floor_for(const std::vector<double> &r, const std::vector<double> &v, int dof) {
  if (dof <= 0) return 0;
  auto chi2 = [&](double f2) {
    double s = 0;
    for (std::size_t i = 0; i < r.size(); ++i) s += r[i] * r[i] / (v[i] + f2);
    return s;
  };
  if (chi2(0) <= dof) return 0;
  double lo = 0, hi = 1;
  for (double x : r) hi = std::max(hi, x * x);
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (chi2(mid) > dof ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace sc::fit::table_detail
