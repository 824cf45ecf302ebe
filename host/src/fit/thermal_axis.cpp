// strapcal host — thermal ramps, one axis at a time: the noise model by restricted maximum
// likelihood, the temperature-weighted fit with its sandwich covariance, cross-validation by
// held-out temperature bins, the heating/cooling comparison and the lag (thermal.hpp).
#include <algorithm>
#include <cmath>
#include <limits>

#include "fit/thermal_detail.hpp"
#include "fit/thermal_sensor.hpp"

namespace sc::fit::thermal_detail {

using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

std::vector<int> pick(const std::vector<Obs> &obs, const Frame &fr, int fold_out, bool all) {
  std::vector<int> idx;
  for (std::size_t i = 0; i < obs.size(); ++i) {
    const Obs &o = obs[i];
    if (!all && !selected(fr, o)) continue;
    if (fold_out >= 0 && o.fold == fold_out) continue;
    idx.push_back(static_cast<int>(i));
  }
  return idx;
}

// Columns: one constant per ramp, c1..ck; split: then the heating offset h and e1..ek (the
// heating curve is the cooling curve plus D(T) = h + sum e_k dT^k).
MatrixXd design(const std::vector<Obs> &obs, const std::vector<int> &idx, int nramps, int k,
                bool split) {
  const int p = nramps + k + (split ? 1 + k : 0);
  MatrixXd A = MatrixXd::Zero(static_cast<int>(idx.size()), p);
  for (std::size_t r = 0; r < idx.size(); ++r) {
    const Obs &o = obs[static_cast<std::size_t>(idx[r])];
    const int i = static_cast<int>(r);
    A(i, o.ramp) = 1;
    for (int q = 1; q <= k; ++q) A(i, nramps + q - 1) = o.P[q];
    if (split && o.heating) {
      A(i, nramps + k) = 1;
      for (int q = 1; q <= k; ++q) A(i, nramps + k + q) = o.P[q];
    }
  }
  return A;
}

VectorXd values(const std::vector<Obs> &obs, const std::vector<int> &idx, int c) {
  VectorXd y(static_cast<int>(idx.size()));
  for (std::size_t r = 0; r < idx.size(); ++r)
    y[static_cast<int>(r)] = obs[static_cast<std::size_t>(idx[r])].y[c];
  return y;
}

VectorXd weights(const std::vector<Obs> &obs, const std::vector<int> &idx) {
  VectorXd w(static_cast<int>(idx.size()));
  for (std::size_t r = 0; r < idx.size(); ++r)
    w[static_cast<int>(r)] = obs[static_cast<std::size_t>(idx[r])].w;
  return w;
}

// Sigma_ij = delta_ij (white^2 / n_i + f^2) + [same ramp] K^2 min(t_i, t_j).
MatrixXd sigma(const std::vector<Obs> &obs, const std::vector<int> &a, const std::vector<int> &b,
               const AxisNoise &nz) {
  MatrixXd S(static_cast<int>(a.size()), static_cast<int>(b.size()));
  const double w2 = nz.white_sigma * nz.white_sigma;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Obs &oi = obs[static_cast<std::size_t>(a[i])];
    for (std::size_t j = 0; j < b.size(); ++j) {
      const Obs &oj = obs[static_cast<std::size_t>(b[j])];
      double v = oi.ramp == oj.ramp ? nz.K2 * std::min(oi.t, oj.t) : 0.0;
      if (a[i] == b[j]) v += w2 / oi.n + nz.f2;
      S(static_cast<int>(i), static_cast<int>(j)) = v;
    }
  }
  return S;
}

// The weighted estimator's matrix B = (A'WA)^+ A'W (beta = B y).
MatrixXd estimator(const MatrixXd &A, const VectorXd &w) {
  const MatrixXd AtW = A.transpose() * w.asDiagonal();
  const MatrixXd N = AtW * A;
  return N.completeOrthogonalDecomposition().pseudoInverse() * AtW;
}

// -2 log of the restricted likelihood of the GLS fit (constant dropped); +inf when singular.
double reml(const MatrixXd &A, const VectorXd &y, const MatrixXd &S) {
  Eigen::LLT<MatrixXd> llt(S);
  if (llt.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
  const MatrixXd LA = llt.matrixL().solve(A);
  const VectorXd Ly = llt.matrixL().solve(y);
  const MatrixXd N = LA.transpose() * LA;
  Eigen::LLT<MatrixXd> ln(N);
  if (ln.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
  const VectorXd beta = ln.solve(LA.transpose() * Ly);
  const VectorXd r = Ly - LA * beta;
  double logdet = 0;
  for (int i = 0; i < S.rows(); ++i) logdet += 2.0 * std::log(llt.matrixL()(i, i));
  for (int i = 0; i < N.rows(); ++i) logdet += 2.0 * std::log(ln.matrixL()(i, i));
  return logdet + r.squaredNorm();
}

// The temperatures both legs cover; false when less than two bins wide.
bool legs_overlap(const std::vector<Obs> &obs, const Frame &fr, double *lo_out, double *hi_out) {
  double hlo = 1e300, hhi = -1e300, clo = 1e300, chi = -1e300;
  for (const Obs &o : obs) {
    if (o.heating) {
      hlo = std::min(hlo, o.temp);
      hhi = std::max(hhi, o.temp);
    } else {
      clo = std::min(clo, o.temp);
      chi = std::max(chi, o.temp);
    }
  }
  const double lo = std::max(hlo, clo), hi = std::min(hhi, chi);
  if (lo_out) *lo_out = lo;
  if (hi_out) *hi_out = hi;
  return hi - lo >= 2.0 * fr.bin;
}

int usable_order(std::size_t nobs, int nramps, int k) {
  while (k > 0 && static_cast<int>(nobs) < nramps + k + 4) --k;
  return k;
}

}  // namespace

AxisNoise estimate_noise(const std::vector<PreparedRamp> &rs, const std::vector<Obs> &obs,
                         const Frame &fr, int c) {
  AxisNoise nz;
  // White: from successive differences of the used samples (slow trends cancel).
  double d2 = 0;
  std::size_t m = 0;
  for (const PreparedRamp &p : rs)
    for (std::size_t i = 1; i < p.t.size(); ++i)
      if (p.used[i] && p.used[i - 1]) {
        const Sample &x1 = p.s->samples[i], &x0 = p.s->samples[i - 1];
        const double a = (c < 3 ? x1.acc : x1.gyr)[c % 3];
        const double b = (c < 3 ? x0.acc : x0.gyr)[c % 3];
        d2 += (a - b) * (a - b);
        ++m;
      }
  nz.white_sigma = m ? std::sqrt(d2 / (2.0 * static_cast<double>(m))) : 0;
  // Floor and random walk: REML on a grid, coordinate-wise, with the cubic curve, separate
  // per leg when both legs cover common temperatures (a hysteresis left in the residuals
  // would otherwise pass for noise and inflate every sigma).
  const bool split = legs_overlap(obs, fr, nullptr, nullptr);
  const std::vector<int> idx = pick(obs, fr, -1, split);
  const int k = usable_order(idx.size(), fr.nramps, 3);
  const MatrixXd A = design(obs, idx, fr.nramps, k, split);
  const VectorXd y = values(obs, idx, c);
  const VectorXd w = weights(obs, idx);
  const VectorXd r = y - A * (estimator(A, w) * y);
  double s2 = 0, ws = 0, tmax = 1;
  for (int i = 0; i < r.size(); ++i) {
    s2 += w[i] * r[i] * r[i];
    ws += w[i];
    tmax = std::max(tmax, obs[static_cast<std::size_t>(idx[static_cast<std::size_t>(i)])].t);
  }
  s2 = ws > 0 ? s2 / ws : 0;
  const double base = std::max(s2, 1e-30);
  std::vector<double> fg{0}, kg{0};
  for (double e = -4; e <= 0.01; e += 0.5) fg.push_back(base * std::pow(10.0, e));
  for (double e = -4; e <= 1.01; e += 0.5) kg.push_back(base / tmax * std::pow(10.0, e));
  auto score = [&](double f2, double K2) {
    AxisNoise t = nz;
    t.f2 = f2;
    t.K2 = K2;
    if (t.white_sigma <= 0 && f2 <= 0 && K2 <= 0) return std::numeric_limits<double>::infinity();
    return reml(A, y, sigma(obs, idx, idx, t));
  };
  double best = score(nz.f2, nz.K2);
  for (int round = 0; round < 2; ++round) {
    for (double K2 : kg) {
      const double v = score(nz.f2, K2);
      if (v < best) {
        best = v;
        nz.K2 = K2;
      }
    }
    for (double f2 : fg) {
      const double v = score(f2, nz.K2);
      if (v < best) {
        best = v;
        nz.f2 = f2;
      }
    }
  }
  return nz;
}

CvScore cross_validate(const std::vector<Obs> &obs, const Frame &fr, const AxisNoise &nz, int c,
                       int order, std::vector<double> *resid) {
  CvScore out;
  if (resid) resid->assign(obs.size(), 0.0);
  double se = 0, sv = 0, sw = 0;
  for (int f = 0; f < kFolds; ++f) {
    const std::vector<int> tr = pick(obs, fr, f, false);
    std::vector<int> ho;
    for (std::size_t i = 0; i < obs.size(); ++i)
      if (selected(fr, obs[i]) && obs[i].fold == f) ho.push_back(static_cast<int>(i));
    if (ho.empty() || tr.empty()) continue;
    const int k = usable_order(tr.size(), fr.nramps, order);
    const MatrixXd At = design(obs, tr, fr.nramps, k, false);
    const MatrixXd Ah = design(obs, ho, fr.nramps, k, false);
    const MatrixXd B = estimator(At, weights(obs, tr));
    const VectorXd e = values(obs, ho, c) - Ah * (B * values(obs, tr, c));
    const MatrixXd M = Ah * B;
    const MatrixXd Stt = sigma(obs, tr, tr, nz), Sth = sigma(obs, tr, ho, nz);
    const MatrixXd Shh = sigma(obs, ho, ho, nz);
    const MatrixXd V = Shh - M * Sth - (M * Sth).transpose() + M * Stt * M.transpose();
    const VectorXd wh = weights(obs, ho);
    for (int i = 0; i < e.size(); ++i) {
      if (resid) (*resid)[static_cast<std::size_t>(ho[static_cast<std::size_t>(i)])] = e[i];
      se += wh[i] * e[i] * e[i];
      sv += wh[i] * std::max(0.0, V(i, i));
      sw += wh[i];
    }
  }
  if (sw > 0) {
    out.rms = std::sqrt(se / sw);
    out.floor = std::sqrt(sv / sw);
  }
  return out;
}

void fit_axis(const std::vector<Obs> &obs, const Frame &fr, const AxisNoise &nz, int c,
              ThermalAxis &ax) {
  const std::vector<int> idx = pick(obs, fr, -1, false);
  ax.order = usable_order(idx.size(), fr.nramps, ax.order);
  const int k = ax.order;
  const MatrixXd A = design(obs, idx, fr.nramps, k, false);
  const VectorXd y = values(obs, idx, c), w = weights(obs, idx);
  const MatrixXd B = estimator(A, w);
  const VectorXd beta = B * y;
  const MatrixXd C = B * sigma(obs, idx, idx, nz) * B.transpose();
  ax.ramp_const.assign(static_cast<std::size_t>(fr.nramps), 0.0);
  for (int r = 0; r < fr.nramps; ++r) ax.ramp_const[static_cast<std::size_t>(r)] = beta[r];
  for (int q = 0; q < 4; ++q) {
    ax.coef[q] = q >= 1 && q <= k ? beta[fr.nramps + q - 1] : 0.0;
    for (int s = 0; s < 4; ++s)
      ax.cov[q][s] =
          q >= 1 && s >= 1 && q <= k && s <= k ? C(fr.nramps + q - 1, fr.nramps + s - 1) : 0.0;
  }
  const VectorXd r = y - A * beta;
  ax.resid_rms = std::sqrt((w.array() * r.array().square()).sum() / w.sum());
}

void compare_legs(const std::vector<Obs> &obs, const Frame &fr, const AxisNoise &nz, int c,
                  ThermalAxis &ax) {
  ax.legs_compared = false;
  double lo = 0, hi = 0;
  if (!legs_overlap(obs, fr, &lo, &hi)) return;
  const std::vector<int> all = pick(obs, fr, -1, true);
  const int k = usable_order(all.size(), fr.nramps, std::max(ax.order, 0));
  const MatrixXd A = design(obs, all, fr.nramps, k, true);
  const VectorXd y = values(obs, all, c), w = weights(obs, all);
  const MatrixXd B = estimator(A, w);
  const VectorXd beta = B * y;
  const MatrixXd C = B * sigma(obs, all, all, nz) * B.transpose();
  // D(T) averaged over a grid of the overlap, and its largest magnitude there.
  const int h0 = fr.nramps + k;
  VectorXd g = VectorXd::Zero(beta.size());
  constexpr int kGrid = 41;
  double dmax = 0;
  for (int i = 0; i < kGrid; ++i) {
    const double dT = lo + (hi - lo) * i / (kGrid - 1) - fr.t_ref;
    double D = beta[h0], p = dT;
    g[h0] += 1.0 / kGrid;
    for (int q = 1; q <= k; ++q, p *= dT) {
      D += beta[h0 + q] * p;
      g[h0 + q] += p / kGrid;
    }
    dmax = std::max(dmax, std::abs(D));
  }
  ax.legs_compared = true;
  ax.leg_diff = g.dot(beta);
  ax.leg_diff_sigma = std::sqrt(std::max(0.0, g.dot(C * g)));
  ax.leg_diff_max = dmax;
  ax.overlap_lo_degc = lo;
  ax.overlap_hi_degc = hi;
  // What the single curve (the one fitted, ax) leaves on each leg: rms of the leg curve minus
  // the single curve (each with its own ramp constants) over that leg's observations.
  double eh = 0, wh = 0, ec = 0, wc = 0;
  const VectorXd split = A * beta;
  for (std::size_t r = 0; r < all.size(); ++r) {
    const Obs &o = obs[static_cast<std::size_t>(all[r])];
    double single = ax.ramp_const[static_cast<std::size_t>(o.ramp)], p = 1;
    for (int q = 1; q <= ax.order; ++q) {
      p = o.P[q];
      single += ax.coef[q] * p;
    }
    const double d = split[static_cast<int>(r)] - single;
    (o.heating ? eh : ec) += o.w * d * d;
    (o.heating ? wh : wc) += o.w;
  }
  ax.single_err_heating = wh > 0 ? std::sqrt(eh / wh) : 0;
  ax.single_err_cooling = wc > 0 ? std::sqrt(ec / wc) : 0;
}

void choose_lag(std::vector<PreparedRamp> &rs, const Frame &fr, const AxisNoise noise[6],
                TempSensorInfo &temp) {
  double dur = 0;
  for (const auto &p : rs) dur = std::max(dur, p.t.back() - p.t.front());
  // Score of a lag: the held-out error of the cubic, summed over the axes in units of each
  // axis's held-out floor without a lag.
  double floor0[6] = {1, 1, 1, 1, 1, 1};
  auto score = [&](double tau, bool set_floor) {
    for (auto &p : rs) p.T_eff = lag_filter(p.t, p.T_read, tau);
    const std::vector<Obs> obs = build_obs(rs, fr);
    double s = 0;
    for (int c = 0; c < 6; ++c) {
      const CvScore cv = cross_validate(obs, fr, noise[c], c, 3);
      if (set_floor) floor0[c] = cv.floor > 0 ? cv.floor : 1.0;
      s += std::pow(cv.rms / floor0[c], 2);
    }
    return s;
  };
  const double s0 = score(0, true);
  const double nobs = static_cast<double>(build_obs(rs, fr).size());
  double best_tau = 0, best = s0;
  std::vector<double> grid;
  for (double tau = 2; tau <= dur / 3.0; tau *= 2) grid.push_back(tau);
  for (double tau : grid) {
    const double v = score(tau, false);
    if (v < best) {
      best = v;
      best_tau = tau;
    }
  }
  if (best_tau > 0) {
    // Golden-section refinement between the neighbours of the best grid point.
    double a = best_tau / 2, b = best_tau * 2;
    const double gr = 0.5 * (std::sqrt(5.0) - 1);
    double x1 = b - gr * (b - a), x2 = a + gr * (b - a);
    double f1 = score(x1, false), f2 = score(x2, false);
    for (int it = 0; it < 8; ++it) {
      if (f1 < f2) {
        b = x2;
        x2 = x1;
        f2 = f1;
        x1 = b - gr * (b - a);
        f1 = score(x1, false);
      } else {
        a = x1;
        x1 = x2;
        f1 = f2;
        x2 = a + gr * (b - a);
        f2 = score(x2, false);
      }
    }
    const double xm = f1 < f2 ? x1 : x2, fm = std::min(f1, f2);
    if (fm < best) {
      best = fm;
      best_tau = xm;
    }
    // Its sigma from the curvature of the score: nobs times the score is a sum of squares in
    // units of the floor (one per held-out observation and axis), ~ min + (tau - tau*)^2 / s^2.
    const double h = 0.2 * best_tau;
    const double sm = score(best_tau - h, false), sp = score(best_tau + h, false);
    const double d2 = (sp - 2 * best + sm) / (h * h);
    temp.lag_sigma_s = d2 > 0 ? std::sqrt(2.0 / (d2 * nobs)) : best_tau;
  }
  // A lag is applied when it lowers the held-out error by 5 % and the likelihood under the
  // noise model (which includes the slow bias noise: a random walk also makes two legs
  // differ by chance) prefers it beyond doubt: -2 log L lower by kLagMinLogLr summed over
  // the axes (one parameter; chi-square 1 dof, p ~ 0.001).
  double lr = 0;
  if (best_tau > 0) {
    auto m2ll = [&](double tau) {
      for (auto &p : rs) p.T_eff = lag_filter(p.t, p.T_read, tau);
      const std::vector<Obs> obs = build_obs(rs, fr);
      const std::vector<int> idx = pick(obs, fr, -1, false);
      const int k = usable_order(idx.size(), fr.nramps, 3);
      const MatrixXd A = design(obs, idx, fr.nramps, k, false);
      double v = 0;
      for (int c = 0; c < 6; ++c) v += reml(A, values(obs, idx, c), sigma(obs, idx, idx, noise[c]));
      return v;
    };
    lr = m2ll(0) - m2ll(best_tau);
  }
  for (auto &p : rs) p.T_eff.clear();
  temp.lag_s = best_tau;
  temp.lag_heldout_gain = s0 > 0 ? 1.0 - best / s0 : 0;
  temp.lag_log_lr = lr;
  temp.lag_applied = best_tau > 0 && temp.lag_heldout_gain > 0.05 && lr > kLagMinLogLr;
}

}  // namespace sc::fit::thermal_detail
