// strapcal host — fit: the slow drift's whitening by a Kalman filter (drift.hpp).
#include "fit/drift.hpp"

#include "io/printf.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

namespace sc::fit::detail {

std::vector<double> drift_taus(double session_s) {
  std::vector<double> t{kDriftTauMin_s};
  while (t.back() * std::sqrt(10.0) <= session_s) t.push_back(t.back() * std::sqrt(10.0));
  return t;
}

namespace {

double session_length(const DriftChunks &c) { return c.t_s.empty() ? 0.0 : c.t_s.back(); }

}  // namespace

DriftWhitener drift_whitener(const DriftChunks &c, const DriftModel &m) {
  DriftWhitener w;
  w.model = m;
  w.taus = drift_taus(session_length(c));
  const int nb = static_cast<int>(w.taus.size()), rw = nb, fl = nb + 1, ns = nb + 2;
  w.ns = ns;
  const std::size_t n = c.t_s.size();
  w.phi.assign(n * static_cast<std::size_t>(ns), 1.0);
  w.gain.assign(n * static_cast<std::size_t>(ns), 0.0);
  w.inv_sd.resize(n);
  w.reset.resize(n);
  const double F = m.floor_scale * c.floor_var;
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(ns, ns);  // prior covariance of the states
  Eigen::VectorXd ph(ns), k(ns);
  for (std::size_t i = 0; i < n; ++i) {
    const bool first = i == 0 || c.interval[i] != c.interval[i - 1];
    ph.setOnes();
    if (i == 0) {
      for (int b = 0; b < nb; ++b) P(b, b) = m.comp_var;
      P(rw, rw) = m.K2 * c.t_s[0];
    } else {
      const double dt = c.t_s[i] - c.t_s[i - 1];
      if (!(dt >= 0)) return w;
      for (int b = 0; b < nb; ++b) ph[b] = std::exp(-dt / w.taus[static_cast<std::size_t>(b)]);
      P = ph.asDiagonal() * P * ph.asDiagonal();
      for (int b = 0; b < nb; ++b) P(b, b) += m.comp_var * (1.0 - ph[b] * ph[b]);
      P(rw, rw) += m.K2 * dt;
    }
    if (first) {
      P.row(fl).setZero();
      P.col(fl).setZero();
      P(fl, fl) = F;
    }
    const Eigen::VectorXd P1 = P.rowwise().sum();  // P H^T, H = (1, ..., 1)
    const double S = P1.sum() + c.white_var[i];
    if (!(S > 0)) return w;
    k = P1 / S;
    P -= k * k.transpose() * S;
    for (int j = 0; j < ns; ++j) {
      w.phi[i * static_cast<std::size_t>(ns) + static_cast<std::size_t>(j)] = ph[j];
      w.gain[i * static_cast<std::size_t>(ns) + static_cast<std::size_t>(j)] = k[j];
    }
    w.reset[i] = first ? 1 : 0;
    w.inv_sd[i] = 1.0 / std::sqrt(S);
    w.logdet += std::log(S);
  }
  w.ok = true;
  return w;
}

Eigen::MatrixXd DriftWhitener::whiten(const Eigen::MatrixXd &X) const {
  const Eigen::Index n = X.rows(), m = X.cols();
  Eigen::MatrixXd out(n, m);
  Eigen::MatrixXd st = Eigen::MatrixXd::Zero(ns, m);  // state means, one column per column of X
  Eigen::RowVectorXd e(m);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i) * static_cast<std::size_t>(ns);
    const Eigen::Map<const Eigen::VectorXd> ph(&phi[k], ns), g(&gain[k], ns);
    st = ph.asDiagonal() * st;
    if (reset[static_cast<std::size_t>(i)]) st.row(ns - 1).setZero();
    e = X.row(i) - st.colwise().sum();
    out.row(i) = e * inv_sd[static_cast<std::size_t>(i)];
    st += g * e;
  }
  return out;
}

Eigen::MatrixXd drift_covariance(const DriftChunks &c, const DriftModel &m) {
  const std::vector<double> taus = drift_taus(session_length(c));
  const auto n = static_cast<Eigen::Index>(c.t_s.size());
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto ki = static_cast<std::size_t>(i);
    S(i, i) += c.white_var[ki];
    for (Eigen::Index j = 0; j <= i; ++j) {
      const auto kj = static_cast<std::size_t>(j);
      const double ti = c.t_s[ki], tj = c.t_s[kj];
      double v = m.K2 * std::min(ti, tj);
      for (const double tau : taus) v += m.comp_var * std::exp(-std::abs(ti - tj) / tau);
      if (c.interval[ki] == c.interval[kj]) v += m.floor_scale * c.floor_var;
      S(i, j) += v;
      if (j != i) S(j, i) += v;
    }
  }
  return S;
}

std::string drift_text(const DriftModel &d, const char *unit) {
  if (d.K2 == 0 && d.comp_var == 0)
    return text::printf_line("none, pose floor x%.2f", d.floor_scale);
  return text::printf_line("random walk K = %.3g %s/sqrt(s), ", std::sqrt(d.K2), unit) +
         text::printf_line("bias-instability components %.3g %s each, ", std::sqrt(d.comp_var),
                           unit) +
         text::printf_line("pose floor x%.2f", d.floor_scale);
}

double reml_loglik(const Eigen::MatrixXd &A, const Eigen::VectorXd &y, double logdet_sigma) {
  const Eigen::Index np = A.cols();
  const Eigen::VectorXd d = A.colwise().norm().transpose();
  for (Eigen::Index k = 0; k < np; ++k)
    if (!(d[k] > 0)) return -std::numeric_limits<double>::infinity();
  const Eigen::MatrixXd As = A * d.cwiseInverse().asDiagonal();
  const Eigen::LLT<Eigen::MatrixXd> llt(As.transpose() * As);
  if (llt.info() != Eigen::Success) return -std::numeric_limits<double>::infinity();
  const Eigen::VectorXd x = llt.solve(As.transpose() * y);
  const double chi2 = (y - As * x).squaredNorm();
  double logdet_n = 0;
  for (Eigen::Index k = 0; k < np; ++k)
    logdet_n += 2.0 * std::log(llt.matrixLLT()(k, k)) + 2.0 * std::log(d[k]);
  return -0.5 * (chi2 + logdet_sigma + logdet_n);
}

namespace {

constexpr double kNone = -100;  // exponent meaning "this term is off"
constexpr double kLogK[] = {kNone, -8.0, -7.5, -7.0, -6.5, -6.0, -5.5, -5.0, -4.5, -4.0};
constexpr double kLogComp[] = {kNone, -7.0, -6.5, -6.0, -5.5, -5.0, -4.5, -4.0, -3.5};
constexpr double kFloorScales[] = {1.0, 0.5, 0.25, 0.1, 0.0};
constexpr double kLogFine = 0.125;

double pow10_or_0(double e) { return e < -50 ? 0.0 : std::pow(10.0, e); }

}  // namespace

DriftWhitener drift_search(const DriftChunks &c, double decade_shift,
                           const std::function<double(const DriftWhitener &)> &loglik) {
  DriftWhitener best;
  double best_ll = -std::numeric_limits<double>::infinity();
  double eK = kNone, eC = kNone, fs = 1.0;
  auto try_model = [&](double ek, double ec, double f) {
    const double K = pow10_or_0(ek), v = pow10_or_0(ec);
    DriftWhitener w = drift_whitener(c, {K * K, v * v, f});
    if (!w.ok) return;
    const double ll = loglik(w);
    if (ll > best_ll) {
      best_ll = ll;
      eK = ek;
      eC = ec;
      fs = f;
      best = std::move(w);
    }
  };
  auto shifted = [decade_shift](double e) { return e < -50 ? e : e + decade_shift; };
  try_model(eK, eC, fs);
  for (int round = 0; round < 2; ++round) {
    for (const double e : kLogK) try_model(shifted(e), eC, fs);
    for (const double e : kLogComp) try_model(eK, shifted(e), fs);
    for (const double f : kFloorScales) try_model(eK, eC, f);
  }
  for (const int d : {-2, -1, 1, 2})
    if (eK > -50) try_model(eK + kLogFine * d, eC, fs);
  for (const int d : {-2, -1, 1, 2})
    if (eC > -50) try_model(eK, eC + kLogFine * d, fs);
  if (!best.ok) best = drift_whitener(c, {});
  return best;
}

}  // namespace sc::fit::detail
