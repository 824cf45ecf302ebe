// strapcal host — fit engine: the gyro bias's slow drift (model and whitening in
// fit/drift.hpp; docs/fit.md §3 "Slow drift").
#include <limits>
#include <string>

#include "fit/engine.hpp"

namespace sc::fit::detail {

namespace {

// The drift's search (restricted maximum likelihood, coordinate-wise on grids, then refined):
// K = 10^e rad/s/sqrt(s), each component's sigma 10^e rad/s (e = -100: none), the floor's share.
constexpr double kLogK[] = {-100, -8.0, -7.5, -7.0, -6.5, -6.0, -5.5, -5.0, -4.5, -4.0};
constexpr double kLogComp[] = {-100, -7.0, -6.5, -6.0, -5.5, -5.0, -4.5, -4.0, -3.5};
constexpr double kFloorScales[] = {1.0, 0.5, 0.25, 0.1, 0.0};
constexpr double kLogFine = 0.125;

double pow10_or_0(double e) { return e < -50 ? 0.0 : std::pow(10.0, e); }

// The restricted log-likelihood (up to a constant) of a whitened linear system: the fixed
// effects' information log det(A^T A) counted, so the variance components are not pulled to
// zero by the parameters the fit takes from the same residuals (the bias of plain maximum
// likelihood on short sessions). -inf when A is rank deficient.
double reml_loglik(const Engine::LinearLs &L, double logdet_sigma) {
  const Eigen::Index np = L.A.cols();
  Eigen::VectorXd d = L.A.colwise().norm().transpose();
  for (Eigen::Index k = 0; k < np; ++k)
    if (!(d[k] > 0)) return -std::numeric_limits<double>::infinity();
  const Eigen::MatrixXd As = L.A * d.cwiseInverse().asDiagonal();
  const Eigen::LLT<Eigen::MatrixXd> llt(As.transpose() * As);
  if (llt.info() != Eigen::Success) return -std::numeric_limits<double>::infinity();
  const Eigen::VectorXd x = llt.solve(As.transpose() * L.y);
  const double chi2 = (L.y - As * x).squaredNorm();
  double logdet_n = 0;
  for (Eigen::Index k = 0; k < np; ++k)
    logdet_n += 2.0 * std::log(llt.matrixLLT()(k, k)) + 2.0 * std::log(d[k]);
  return -0.5 * (chi2 + logdet_sigma + logdet_n);
}

}  // namespace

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

// The drift of a session that spans temperature, for the model mm: the rate random walk K, the
// bias-instability components' sigma and the floor's share by restricted maximum likelihood (no
// drift is one of the candidates), coordinate-wise over their grids twice, then each of K and the
// sigma refined by 1/8 decade; the whitener of the model chosen.
Engine::RwWhitener Engine::drift_by_reml(const GyrStaticModel &mm) const {
  const LinearLs raw = gyr_static_system(mm, true);
  const DriftChunks dc = drift_chunks();
  RwWhitener best;
  double best_ll = -std::numeric_limits<double>::infinity();
  double eK = -100, eC = -100, fs = 1.0;
  auto try_model = [&](double ek, double ec, double f) {
    const double K = pow10_or_0(ek), c = pow10_or_0(ec);
    RwWhitener w = drift_whitener(dc, {K * K, c * c, f});
    if (!w.ok) return;
    // The three axes share Sigma: log det counts three times.
    const double ll = reml_loglik(rw_system(raw, mm, w), 3.0 * w.logdet);
    if (ll > best_ll) {
      best_ll = ll;
      eK = ek;
      eC = ec;
      fs = f;
      best = std::move(w);
    }
  };
  try_model(eK, eC, fs);
  for (int round = 0; round < 2; ++round) {
    for (const double e : kLogK) try_model(e, eC, fs);
    for (const double e : kLogComp) try_model(eK, e, fs);
    for (const double f : kFloorScales) try_model(eK, eC, f);
  }
  for (const int d : {-2, -1, 1, 2}) {
    if (eK > -50) try_model(eK + kLogFine * d, eC, fs);
  }
  for (const int d : {-2, -1, 1, 2}) {
    if (eC > -50) try_model(eK, eC + kLogFine * d, fs);
  }
  if (!best.ok) best = drift_whitener(dc, {});
  return best;
}

namespace {

std::string drift_text(const Engine::DriftModel &d) {
  if (d.K2 == 0 && d.comp_var == 0)
    return text::printf_line("none, pose floor x%.2f", d.floor_scale);
  return text::printf_line("random walk K = %.3g rad/s/sqrt(s), ", std::sqrt(d.K2)) +
         text::printf_line("bias-instability components %.3g rad/s each, ",
                           std::sqrt(d.comp_var)) +
         text::printf_line("pose floor x%.2f", d.floor_scale);
}

}  // namespace

Engine::RwWhitener Engine::gyr_choose_drift(const GyrStaticModel &mm) {
  RwWhitener w = drift_by_reml(mm);
  gyr_drift = w.model;
  rw_note = "; slow bias drift " + drift_text(gyr_drift) + " (restricted maximum likelihood)";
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
bool Engine::gyr_sandwich_cov(const GyrStaticModel &bm, const LsqResult &best,
                              const RwWhitener &w, MatrixXd *cov) {
  GyrStaticModel m3 = bm;
  m3.kb = 3;
  m3.with_g = true;
  m3.with_g2 = m3.g2_expanded = false;
  const LinearLs L3 = gyr_static_system(m3);
  if (L3.y.size() <= m3.np() || !solve_linear(L3).full_rank) return false;
  const RwWhitener t = drift_by_reml(m3);
  const DriftChunks c = drift_chunks();
  const MatrixXd S3 = drift_covariance(c, t.model);
  const MatrixXd X = w.whiten(S3);                             // L_w^-1 Sigma_3
  const MatrixXd M = w.whiten(MatrixXd(X.transpose()));        // L_w^-1 Sigma_3 L_w^-T
  const LinearLs L = rw_system(bm, w);
  const int n = static_cast<int>(chunks.size());
  const Eigen::Index np = L.A.cols();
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
  if (!(best.chi2_dof > 0) || best.cov.rows() != np) return false;
  const MatrixXd Ninv = best.cov / best.chi2_dof;
  *cov = Ninv * meat * Ninv;
  sandwich_drift = t.model;
  rw_note += "; sigmas under the drift judged with the cubic: " + drift_text(t.model);
  return true;
}

}  // namespace sc::fit::detail
