// strapcal host — coarse ellipsoid fit |m (x - b)| = 1 of static-interval means (detect.hpp).
//
// 1. Centre and scale the points (y = (x - c) / s, c their mean, s their rms distance from it) so
//    that counts with a large offset are as well conditioned as m/s^2.
// 2. Algebraic fit: y^T A y + 2 q^T y = 1, nine linear unknowns (A symmetric), least squares by
//    a rank-revealing QR; A must be positive definite. Centre u = -A^-1 q, and
//    (y - u)^T A (y - u) = 1 + u^T A u = rho, so m_y = sqrt(A / rho) (symmetric square root).
// Weights (optional, relative, e.g. the sample counts) apply to both steps.
// 3. Gauss-Newton on r_k = |m_y (y_k - u)| - 1 over (u, the six terms of the symmetric m_y),
//    at most 10 steps, a step kept only when it lowers the sum of squares.
// 4. Back to input units: b = c + s u, m = m_y / s.
#include <cmath>

#include "fit/detect.hpp"

namespace sc::fit {
namespace {

constexpr int kSym[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};

Eigen::Matrix3d sym_from(const Eigen::Matrix<double, 9, 1> &p) {
  Eigen::Matrix3d m;
  for (int e = 0; e < 6; ++e) m(kSym[e][0], kSym[e][1]) = m(kSym[e][1], kSym[e][0]) = p[3 + e];
  return m;
}

double ssr(const std::vector<Eigen::Vector3d> &y, const std::vector<double> &w,
           const Eigen::Vector3d &u, const Eigen::Matrix3d &m) {
  double s = 0;
  for (std::size_t k = 0; k < y.size(); ++k) {
    const double r = (m * (y[k] - u)).norm() - 1;
    s += w[k] * r * r;
  }
  return s;
}

}  // namespace

CoarseEllipsoid coarse_ellipsoid(const std::vector<Eigen::Vector3d> &means,
                                 const std::vector<double> &weights) {
  CoarseEllipsoid e;
  e.n = means.size();
  if (means.size() < 9) return e;
  std::vector<double> w(means.size(), 1.0);
  if (!weights.empty()) {
    if (weights.size() != means.size()) return e;
    double sw = 0;
    for (double x : weights) sw += x;
    if (!(sw > 0)) return e;
    for (std::size_t k = 0; k < w.size(); ++k)
      w[k] = weights[k] * static_cast<double>(w.size()) / sw;  // mean weight 1
  }
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto &x : means) c += x;
  c /= static_cast<double>(means.size());
  double s = 0;
  for (const auto &x : means) s += (x - c).squaredNorm();
  s = std::sqrt(s / static_cast<double>(means.size()));
  if (!(s > 0) || !std::isfinite(s)) return e;
  std::vector<Eigen::Vector3d> y;
  y.reserve(means.size());
  for (const auto &x : means) y.push_back((x - c) / s);

  const auto n = static_cast<Eigen::Index>(y.size());
  Eigen::MatrixXd D(n, 9);
  Eigen::VectorXd rhs(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const Eigen::Vector3d &p = y[static_cast<std::size_t>(k)];
    const double sw = std::sqrt(w[static_cast<std::size_t>(k)]);
    D.row(k) << p[0] * p[0], p[1] * p[1], p[2] * p[2], 2 * p[0] * p[1], 2 * p[0] * p[2],
        2 * p[1] * p[2], 2 * p[0], 2 * p[1], 2 * p[2];
    D.row(k) *= sw;
    rhs[k] = sw;
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(D);
  qr.setThreshold(1e-9);
  if (qr.rank() < 9) return e;
  const Eigen::VectorXd sol = qr.solve(rhs);
  Eigen::Matrix3d A;
  A << sol[0], sol[3], sol[4], sol[3], sol[1], sol[5], sol[4], sol[5], sol[2];
  const Eigen::Vector3d q(sol[6], sol[7], sol[8]);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(A);
  if (!(es.eigenvalues()[0] > 0)) return e;
  const Eigen::Vector3d u0 = -A.ldlt().solve(q);
  const double rho = 1 + u0.dot(A * u0);
  if (!(rho > 0)) return e;
  Eigen::Matrix3d m0 = es.eigenvectors() * (es.eigenvalues() / rho).cwiseSqrt().asDiagonal() *
                       es.eigenvectors().transpose();

  // Gauss-Newton: parameters (u, m_y symmetric).
  Eigen::Matrix<double, 9, 1> p;
  p.head<3>() = u0;
  for (int k = 0; k < 6; ++k) p[3 + k] = m0(kSym[k][0], kSym[k][1]);
  double cost = ssr(y, w, u0, m0);
  for (int it = 0; it < 10; ++it) {
    const Eigen::Vector3d u = p.head<3>();
    const Eigen::Matrix3d m = sym_from(p);
    Eigen::Matrix<double, 9, 9> JtJ = Eigen::Matrix<double, 9, 9>::Zero();
    Eigen::Matrix<double, 9, 1> Jtr = Eigen::Matrix<double, 9, 1>::Zero();
    for (std::size_t k = 0; k < y.size(); ++k) {
      const Eigen::Vector3d dlt = y[k] - u;
      const Eigen::Vector3d vv = m * dlt;
      const double nv = vv.norm();
      if (!(nv > 0)) continue;
      const Eigen::Vector3d nh = vv / nv;
      Eigen::Matrix<double, 9, 1> j;
      j.head<3>() = -(m.transpose() * nh);
      for (int t = 0; t < 6; ++t) {
        const int a = kSym[t][0], b = kSym[t][1];
        j[3 + t] = a == b ? nh[a] * dlt[a] : nh[a] * dlt[b] + nh[b] * dlt[a];
      }
      JtJ += w[k] * j * j.transpose();
      Jtr += w[k] * j * (nv - 1);
    }
    const Eigen::Matrix<double, 9, 1> step = JtJ.ldlt().solve(-Jtr);
    if (!step.allFinite()) break;
    const Eigen::Matrix<double, 9, 1> p1 = p + step;
    const double c1 = ssr(y, w, p1.head<3>(), sym_from(p1));
    if (!(c1 < cost)) break;
    const bool small = step.norm() < 1e-12 * (1 + p.norm());
    p = p1;
    cost = c1;
    if (small) break;
  }
  const Eigen::Matrix3d my = sym_from(p);
  e.bias = c + s * p.head<3>();
  e.m = my / s;
  e.rms_rel = e.n > 9 ? std::sqrt(cost / static_cast<double>(e.n - 9)) : 0.0;
  e.ok = e.bias.allFinite() && e.m.allFinite();
  return e;
}

}  // namespace sc::fit
