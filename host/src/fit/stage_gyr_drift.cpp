// strapcal host — fit engine: the gyro bias's slow drift (model and whitening in
// fit/drift.hpp; docs/fit.md §3 "Slow drift").
#include <limits>
#include <string>

#include "fit/engine.hpp"

namespace sc::fit::detail {

DriftChunks Engine::drift_chunks() const {
  DriftChunks c;
  const double t0 = s.samples.front().t_s;
  for (const Chunk &ch : chunks) {
    c.t_s.push_back(0.5 * (s.samples[ch.first].t_s + s.samples[ch.last - 1].t_s) - t0);
    c.interval.push_back(ch.interval);
    c.white_var.push_back(var_g / ch.ng);
  }
  c.floor_var = gyr_floor2;
  return c;
}

Engine::RwWhitener Engine::rw_whitener(const DriftModel &d) const {
  return drift_whitener(drift_chunks(), d);
}

Engine::LinearLs Engine::rw_system(const GyrStaticModel &m, const RwWhitener &w) const {
  return rw_system(gyr_static_system(m, true), m, w);
}

Engine::LinearLs Engine::rw_system(const LinearLs &raw, const GyrStaticModel &m,
                                   const RwWhitener &w) const {
  const int n = static_cast<int>(chunks.size()), np = static_cast<int>(raw.A.cols());
  LinearLs L;
  L.A.resize(3 * n, np);
  L.y.resize(3 * n);
  for (int ax = 0; ax < 3; ++ax) {
    MatrixXd Ay(n, np + 1);
    for (int c = 0; c < n; ++c) {
      Ay.row(c).head(np) = raw.A.row(3 * c + ax);
      Ay(c, np) = raw.y[3 * c + ax];
    }
    const MatrixXd W = w.whiten(Ay);
    L.A.middleRows(ax * n, n) = W.leftCols(np);
    L.y.segment(ax * n, n) = W.col(np);
  }
  append_lat_prior(m, L);
  return L;
}

// The drift of a session that spans temperature, for the model mm (drift_search, restricted
// maximum likelihood); the whitener of the model chosen.
Engine::RwWhitener Engine::drift_by_reml(const GyrStaticModel &mm) const {
  const LinearLs raw = gyr_static_system(mm, true);
  return drift_search(drift_chunks(), 0.0, [&](const RwWhitener &w) {
    const LinearLs L = rw_system(raw, mm, w);
    return reml_loglik(L.A, L.y, 3.0 * w.logdet);  // the three axes share Sigma
  });
}

Engine::RwWhitener Engine::gyr_choose_drift(const GyrStaticModel &mm) {
  RwWhitener w = drift_by_reml(mm);
  gyr_drift = w.model;
  rw_note =
      "; slow bias drift " + drift_text(gyr_drift, "rad/s") + " (restricted maximum likelihood)";
  return w;
}

// With orders above temp_cap held at 0, the bias polynomial the plateaus support cannot follow
// the higher orders between the plateaus, on the ramps' chunks: the drift chosen for the fitted
// model takes that smooth residual for drift, and its variance then enters the bias sigmas a
// second time (gyr_omitted_cov counts the same orders as what they are). The estimate keeps the
// weights of that drift (they keep the ramps from pulling the fitted orders); its covariance is
// the sandwich under the drift judged with every order the data determine (kb 3):
//   cov = N^-1 (A_w^T L_w^-1 Sigma_3 L_w^-T A_w) N^-1,  N = A_w^T A_w,
// A_w the system whitened by the fit's drift L_w. False when the cubic is not determined.
bool Engine::gyr_sandwich_cov(const GyrStaticModel &bm, const LsqResult &best, const RwWhitener &w,
                              MatrixXd *cov) {
  if (!(best.chi2_dof > 0)) return false;
  GyrStaticModel m3 = bm;
  m3.kb = 3;
  m3.with_g = true;
  m3.with_g2 = m3.g2_expanded = false;
  const LinearLs L3 = gyr_static_system(m3);
  if (L3.y.size() <= m3.np() || !solve_linear(L3).full_rank) return false;
  const RwWhitener t = drift_by_reml(m3);
  const DriftChunks c = drift_chunks();
  const MatrixXd S3 = drift_covariance(c, t.model);
  const MatrixXd X = w.whiten(S3);                       // L_w^-1 Sigma_3
  const MatrixXd M = w.whiten(MatrixXd(X.transpose()));  // L_w^-1 Sigma_3 L_w^-T
  const LinearLs L = rw_system(bm, w);
  const int n = static_cast<int>(chunks.size());
  const Eigen::Index np = L.A.cols();
  if (best.cov.rows() != np) return false;
  MatrixXd meat = MatrixXd::Zero(np, np);
  for (int ax = 0; ax < 3; ++ax) {
    const MatrixXd Aa = L.A.middleRows(ax * n, n);
    meat += Aa.transpose() * M * Aa;
  }
  const Eigen::Index rows = L.A.rows() - 3 * n;  // priors: their own variance
  if (rows > 0) {
    const MatrixXd Ap = L.A.bottomRows(rows);
    meat += Ap.transpose() * Ap;
  }
  const MatrixXd Ninv = best.cov / best.chi2_dof;
  *cov = Ninv * meat * Ninv;
  sandwich_drift = t.model;
  rw_note += "; sigmas under the drift judged with the cubic: " + drift_text(t.model, "rad/s");
  return true;
}

}  // namespace sc::fit::detail
