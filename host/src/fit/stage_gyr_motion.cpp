// strapcal host — fit engine: the gyro motion stage (misalignment and scale) and the attitude chain
// (see engine.hpp, docs/fit.md).
#include <array>

#include "io/constants.hpp"
#include "fit/engine.hpp"

namespace sc::fit::detail {

void Engine::build_motions() {
  progress(0.5, "motions");
  motions.clear();
  const auto &v = s.samples;
  for (std::size_t k = 0; k + 1 < ints.size(); ++k) {
    MotionData md;
    md.from = static_cast<int>(k);
    md.to = static_cast<int>(k + 1);
    md.first = ints[k].last - 1;
    md.last = ints[k + 1].first;
    md.duration = v[md.last].t_s - v[md.first].t_s;
    for (std::size_t i = md.first; i <= md.last; ++i)
      if (det.gyr_saturated[i]) md.saturated = true;
    motions.push_back(std::move(md));
  }
}

// One sample's nominal rate minus the bias polynomial and G a (the motion buffers' u); *dT_out:
// its clamped temperature minus T_ref.
Vector3d Engine::rate_less_bias(const Sample &x, double *dT_out) const {
  const double T = temp_of(s, x, t_ref);
  const double dT = std::clamp(T, t_min, t_max) - t_ref;
  const double P[4] = {1, dT, dT * dT, dT * dT * dT};
  const Vector3d a = acc_apply(Vector3d(x.acc[0], x.acc[1], x.acc[2]) * wa, P);
  const Vector3d b = gyr_c[0] + gyr_c[1] * P[1] + gyr_c[2] * P[2] + gyr_c[3] * P[3];
  *dT_out = dT;
  return Vector3d(x.gyr[0], x.gyr[1], x.gyr[2]) * wg - b - G * a - g2_term(a);
}

// Attitude at one end of a static interval relative to its mean attitude (MotionData::phi_*),
// from the interval's gyro samples (nominal weight, bias and G removed; M_g is applied where
// they are used, in gyr_motion_problem). With phi(t_k) - phi(t_f) = sum_{j<k} w_j h_j
// over samples f..l-1 (N of them): phi(t_{l-1}) - mean_k phi(t_k) = 1/N sum_j w_j h_j (j - f + 1)
// and phi(t_f) - mean_k phi(t_k) = -1/N sum_j w_j h_j (l - 1 - j), j = f..l-2.
// w_j is the rate relative to the Earth-fixed frame: the rest's own constant rate is removed
// first (the Earth rate, which turns the sensor with the Earth and leaves gravity where it is in
// body axes, and what is left of the bias), so only the hand's motion about the mean remains.
// That constant is the Welch-windowed mean (as Chunk::xg): the rectangular mean would carry the
// tremor's (theta_end - theta_begin) / T and remove half of what is measured here.
// Only the last (at the end) or first kRestAttitudeWindow_s (engine.hpp) of a longer rest: over a
// long rest the integral of what is left of the bias (its drift, an unmodelled temperature
// dependence while the session ramps) grows like t^1.5 and swamps the hand's motion (a 1400 s
// ramp rest of a thermal session gave 2-4 deg at its ends); a fixture does not move, a hand's
// wander beyond this is not tremor. The window's mean attitude stands for the rest's.
namespace {

// Both end attitudes (phi at sample f, then at sample l - 1) of the samples f..l-1, in one pass.
void window_ends(const Engine &e, std::size_t f, std::size_t l, Vector3d phi[2]) {
  phi[0] = phi[1] = Vector3d::Zero();
  const auto &v = e.s.samples;
  if (l < f + 2) return;
  const double N = static_cast<double>(l - f);
  std::vector<Vector3d> u_of(l - 1 - f);
  std::vector<double> h_of(l - 1 - f);
  Vector3d mean_u = Vector3d::Zero();
  double sum_w = 0;
  const double n_u = static_cast<double>(l - 1 - f);
  for (std::size_t j = f; j + 1 < l; ++j) {
    double dT = 0;
    const Vector3d u = e.rate_less_bias(v[j], &dT);
    const double h = v[j + 1].t_s - v[j].t_s;
    u_of[j - f] = u;
    h_of[j - f] = h;
    const double i = static_cast<double>(j - f);
    const double w = (i + 1) * (n_u - i);  // Welch window
    mean_u += u * w;
    sum_w += w;
  }
  if (sum_w > 0) mean_u /= sum_w;
  for (int at_end = 0; at_end < 2; ++at_end)
    for (std::size_t j = f; j + 1 < l; ++j) {
      const double k = at_end ? static_cast<double>(j - f + 1) : -static_cast<double>(l - 1 - j);
      phi[at_end] += (u_of[j - f] - mean_u) * (h_of[j - f] * k / N);
    }
}

// Both end attitudes of a rest (phi at its first sample, then at its last; see
// rest_end_attitude): one pass for a rest within the window (each rest ends one motion and
// starts the next, and fill_motion_buffers needs both), one per end's window for a longer one.
void rest_ends(const Engine &e, const StaticInt &si, Vector3d phi[2]) {
  const auto &v = e.s.samples;
  const std::size_t f = si.first, l = si.last;
  if (l < f + 2 || v[l - 1].t_s - v[f].t_s <= kRestAttitudeWindow_s) {
    window_ends(e, f, l, phi);
    return;
  }
  std::size_t lf = l, fl = f;  // the first window ends before lf, the last begins at fl
  while (lf > f + 2 && v[lf - 1].t_s - v[f].t_s > kRestAttitudeWindow_s) --lf;
  while (fl + 2 < l && v[l - 1].t_s - v[fl].t_s > kRestAttitudeWindow_s) ++fl;
  Vector3d first[2], last[2];
  window_ends(e, f, lf, first);
  window_ends(e, fl, l, last);
  phi[0] = first[0];
  phi[1] = last[1];
}

}  // namespace

Vector3d Engine::rest_end_attitude(const StaticInt &si, bool at_end) const {
  Vector3d phi[2];
  rest_ends(*this, si, phi);
  return phi[at_end ? 1 : 0];
}

void Engine::fill_motion_buffers() {
  const auto &v = s.samples;
  std::vector<std::array<Vector3d, 2>> ends(ints.size());
  std::vector<unsigned char> have(ints.size(), 0);
  auto phi = [&](int k, int at_end) {
    const auto i = static_cast<std::size_t>(k);
    if (!have[i]) rest_ends(*this, ints[i], ends[i].data()), have[i] = 1;
    return ends[i][static_cast<std::size_t>(at_end)];
  };
  for (auto &md : motions) {
    md.phi_from = phi(md.from, 1);
    md.phi_to = phi(md.to, 0);
    md.buf.resize(5 * (md.last - md.first + 1));
    for (std::size_t i = md.first; i <= md.last; ++i) {
      double dT = 0;
      const Vector3d u = rate_less_bias(v[i], &dT);
      double *o = &md.buf[5 * (i - md.first)];
      o[0] = u[0];
      o[1] = u[1];
      o[2] = u[2];
      o[3] = dT;
      o[4] = i < md.last ? v[i + 1].t_s - v[i].t_s : 0.0;
    }
  }
}

Matrix3d Engine::integrate(const MotionData &md, const Matrix3d &M, const Vector3d sc[3], int ks,
                           MatrixXd *Jm) const {
  const std::size_t n = md.last - md.first + 1;
  Quat q;
  // The Jacobian is summed in a fixed-size block (3 x at most 15: no dynamic-size column
  // access per sample) and copied out at the end.
  Eigen::Matrix<double, 3, 15> jac = Eigen::Matrix<double, 3, 15>::Zero();
  double w0[3], w1[3], wm[3];
  auto rate = [&](std::size_t i, double *w, Vector3d *uo, Vector3d *So, Vector3d *vo) {
    const double *o = &md.buf[5 * i];
    const Vector3d u(o[0], o[1], o[2]);
    const double dT = o[3];
    Vector3d S = Vector3d::Ones();
    if (ks >= 1) S += sc[1] * dT;
    if (ks >= 2) S += sc[2] * dT * dT;
    const Vector3d vv = M * u;
    const Vector3d ww = S.cwiseProduct(vv);
    w[0] = ww[0];
    w[1] = ww[1];
    w[2] = ww[2];
    if (uo) *uo = u;
    if (So) *So = S;
    if (vo) *vo = vv;
  };
  Vector3d u, S, vv;
  rate(0, w0, &u, &S, &vv);
  for (std::size_t i = 0; i < n; ++i) {
    const double h = md.buf[5 * i + 4];
    if (Jm) {
      const double hp = i > 0 ? md.buf[5 * (i - 1) + 4] : 0.0;
      const double tau = 0.5 * (h + hp);
      const Matrix3d R = quat_to_matrix(q);
      const double dT = md.buf[5 * i + 3];
      for (int k = 0; k < 3; ++k) {
        const Vector3d rk = R.col(k) * tau;
        for (int j = 0; j < 3; ++j) jac.col(3 * k + j) += rk * (S[k] * u[j]);
        double p = 1;
        for (int qq = 1; qq <= ks; ++qq) {
          p *= dT;
          jac.col(9 + 3 * (qq - 1) + k) += rk * (p * vv[k]);
        }
      }
    }
    if (i + 1 == n) break;
    rate(i + 1, w1, &u, &S, &vv);
    for (int k = 0; k < 3; ++k) wm[k] = 0.5 * (w0[k] + w1[k]);
    rk4_step(q, w0, wm, w1, h);
    for (int k = 0; k < 3; ++k) w0[k] = w1[k];
  }
  if (Jm) *Jm = jac.leftCols(9 + 3 * ks);
  return quat_to_matrix(q);
}

void Engine::end_directions(const MotionData &md, const Matrix3d &M, Vector3d &g0,
                            Vector3d &g1) const {
  const Vector3d a0 = ints[static_cast<std::size_t>(md.from)].a.normalized();
  const Vector3d a1 = ints[static_cast<std::size_t>(md.to)].a.normalized();
  // The end attitudes scale with M like the motion itself (they are in the nominal units;
  // their dependence on M is left out of the Jacobian: ~1 mrad times M - I).
  g0 = (a0 - (M * md.phi_from).cross(a0)).normalized();
  g1 = (a1 - (M * md.phi_to).cross(a1)).normalized();
}

Eigen::Matrix<double, 3, 2> Engine::tangent_basis(const Vector3d &n) {
  Vector3d a = std::abs(n[0]) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY();
  Vector3d e1 = (a - n * n.dot(a)).normalized();
  Vector3d e2 = n.cross(e1);
  Eigen::Matrix<double, 3, 2> B;
  B.col(0) = e1;
  B.col(1) = e2;
  return B;
}

std::vector<int> Engine::used_motions() const {
  std::vector<int> u;
  for (std::size_t k = 0; k < motions.size(); ++k)
    if (!motions[k].saturated) u.push_back(static_cast<int>(k));
  return u;
}

LsqProblem Engine::gyr_motion_problem(const GyrMotionModel &m, const std::vector<int> &use) const {
  LsqProblem p;
  p.n_res = 2 * static_cast<int>(use.size());
  p.n_par = m.np();
  p.eval = [this, m, use](const VectorXd &x, VectorXd &r, MatrixXd *J) {
    Matrix3d M;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) M(i, j) = x[3 * i + j];
    Vector3d sc[3] = {Vector3d::Zero(), Vector3d::Zero(), Vector3d::Zero()};
    for (int q = 1; q <= m.ks; ++q) sc[q] = x.segment<3>(9 + 3 * (q - 1));
    r.resize(2 * static_cast<int>(use.size()));
    if (J) J->setZero(r.size(), m.np());
    MatrixXd Jm;
    for (std::size_t k = 0; k < use.size(); ++k) {
      const MotionData &md = motions[static_cast<std::size_t>(use[k])];
      const Matrix3d R = integrate(md, M, sc, m.ks, J ? &Jm : nullptr);
      Vector3d g0, g1;  // at `first`, at `last`
      end_directions(md, M, g0, g1);
      const auto B = tangent_basis(g1);
      const Vector3d pred = R.transpose() * g0;
      const Eigen::Vector2d e = B.transpose() * (pred - g1) / md.sigma;
      r.segment<2>(2 * static_cast<int>(k)) = e;
      if (J) {
        Matrix3d gx;
        gx << 0, -g0[2], g0[1], g0[2], 0, -g0[0], -g0[1], g0[0], 0;
        J->middleRows(2 * static_cast<int>(k), 2) =
            (B.transpose() * R.transpose() * gx * Jm) / md.sigma;
      }
    }
  };
  return p;
}

std::vector<double> Engine::acc_pose_floor2() const {
  const double n = static_cast<double>(ints.size()), p = static_cast<double>(cov_acc.rows());
  const double dof = n > p + 1 ? n / (n - p) : 1.0;
  std::vector<double> f(ints.size(), 0.0);
  for (std::size_t i = 0; i < ints.size(); ++i) {
    double se = 0, sv = 0, m = 0;
    for (const auto &sj : ints) {
      if (std::abs(sj.temp - ints[i].temp) > kPoseFloorBand_degc) continue;
      const double e = sj.a.norm() - g;
      se += e * e;
      sv += var_a / sj.n;
      m += 1;
    }
    f[i] = std::max(0.0, (se * dof - sv) / m);
  }
  return f;
}

void Engine::motion_sigmas() {
  const std::vector<double> pf2 = acc_pose_floor2();
  const double W = kEarthRate_rad_s;
  const double sh2 = opt.has_lat ? 0.5 * W * W * lat_c * lat_c : W * W / 3.0;
  double sb2 = 0;  // gyro bias uncertainty (mean over axes)
  for (int i = 0; i < 3 && i < cov_gs.rows(); ++i) sb2 += cov_gs(i, i) / 3.0;
  for (auto &md : motions) {
    const double n0 = ints[static_cast<std::size_t>(md.from)].n;
    const double n1 = ints[static_cast<std::size_t>(md.to)].n;
    // The white part of the end attitudes phi_from/phi_to: var_g h^2 N / 3 per axis each, N
    // the samples of the window they are integrated over (rest_end_attitude).
    const double nw = kRestAttitudeWindow_s / det.dt_s + 1;
    const double v_ends = var_g * det.dt_s * det.dt_s * (std::min(n0, nw) + std::min(n1, nw)) / 3.0;
    // The end directions also carry what the accelerometer model leaves at a pose beyond the
    // noise (acc_pose_floor2), taken as isotropic: floor / g^2 per tangent axis at each end.
    const double va = var_a * (1.0 / n0 + 1.0 / n1) + pf2[static_cast<std::size_t>(md.from)] +
                      pf2[static_cast<std::size_t>(md.to)];
    const double v = var_g * det.dt_s * md.duration + va / (g * g) + v_ends +
                     (sh2 + sb2) * md.duration * md.duration;
    md.sigma = std::sqrt(v);
  }
}

double Engine::estimate_gyro_weight() {
  const std::vector<int> use = used_motions();
  if (use.size() < 3)
    throw Error(sc::ErrorCode::NotObservable,
                s.source +
                    ": too few usable motions to find the gyro count weight; give it "
                    "with --gyr-lsb");
  std::vector<int> sub(use.begin(), use.begin() + std::min<std::size_t>(use.size(), 24));
  for (auto &md : motions) md.sigma = 1.0;
  const GyrMotionModel m{0};
  const LsqProblem p = gyr_motion_problem(m, sub);
  auto cost = [&](double lk) {
    VectorXd x = VectorXd::Zero(9), r;
    x[0] = x[4] = x[8] = std::exp(lk);
    p.eval(x, r, nullptr);
    return r.squaredNorm();
  };
  double best = 0, bc = std::numeric_limits<double>::infinity();
  const double lo = std::log(1e-7), hi = std::log(1.0);
  const int N = 200;
  for (int i = 0; i <= N; ++i) {
    const double lk = lo + (hi - lo) * i / N;
    const double c = cost(lk);
    if (c < bc) {
      bc = c;
      best = lk;
    }
  }
  double a = best - (hi - lo) / N, b = best + (hi - lo) / N;
  const double gr = 0.5 * (std::sqrt(5.0) - 1);
  for (int it = 0; it < 60; ++it) {
    const double c1 = b - gr * (b - a), c2 = a + gr * (b - a);
    if (cost(c1) < cost(c2))
      b = c2;
    else
      a = c1;
  }
  return std::exp(0.5 * (a + b));
}

void Engine::fit_gyr_motion() {
  progress(0.6, "gyroscope misalignment and scale (motions)");
  const std::vector<int> use = used_motions();
  const std::size_t n_sat = motions.size() - use.size();
  if (n_sat > 0)
    res.warnings.push_back(std::to_string(n_sat) + " of " + std::to_string(motions.size()) +
                           " motions excluded: the gyro saturated (rotation beyond the rate "
                           "range)");
  std::vector<GyrMotionModel> cands;
  const int kmax = std::min(2, std::max(temp_cap, opt.temp_order));
  for (int k = 0; k <= kmax; ++k)
    if (opt.temp_order < 0 || k == std::min(opt.temp_order, 2)) cands.push_back({k});
  if (cands.empty()) cands.push_back({0});
  if (2 * use.size() <= 9) {
    if (n_sat > 0)
      throw Error(sc::ErrorCode::NotObservable,
                  s.source + ": rotations beyond the gyro's rate range (saturation) in " +
                      std::to_string(n_sat) + " of " + std::to_string(motions.size()) +
                      " motions; too few usable motions remain for M_g (need 5)");
    throw Error(sc::ErrorCode::NotObservable,
                s.source + ": too few motions between poses for the gyro (" +
                    std::to_string(use.size()) + "; need at least 5)");
  }
  double best_bic = std::numeric_limits<double>::infinity();
  LsqResult best;
  GyrMotionModel bm;
  std::string note;
  for (const auto &m : cands) {
    if (2 * use.size() <= static_cast<std::size_t>(m.np())) continue;
    VectorXd x0 = VectorXd::Zero(m.np());
    x0[0] = x0[4] = x0[8] = 1.0;
    LsqOptions lo;
    // Each evaluation integrates every motion; Gauss-Newton with the preintegrated Jacobian
    // converges in 2-4 evaluations where L-BFGS needs dozens (docs/fit.md).
    lo.use_nlopt = false;
    lo.max_gn_iter = 10;
    LsqResult r = solve_lsq(gyr_motion_problem(m, use), x0, lo);
    if (!r.full_rank) continue;
    const double n = 2.0 * use.size();
    const double bic = n * std::log(std::max(r.chi2, 1e-300) / n) + m.np() * std::log(n);
    note +=
        (note.empty() ? "" : ", ") + std::to_string(m.ks) + ": " + text::printf_line("%.1f", bic);
    if (bic < best_bic) {
      best_bic = bic;
      best = r;
      bm = m;
    }
  }
  if (!std::isfinite(best_bic))
    throw Error(sc::ErrorCode::NotObservable,
                s.source +
                    ": the gyro misalignment M_g is not observable: the rotations "
                    "between poses do not turn about all three axes");
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) Mg(i, j) = best.x[3 * i + j];
  for (int q = 0; q < 3; ++q) gyr_s[q] = Vector3d::Zero();
  for (int q = 1; q <= bm.ks; ++q) gyr_s[q] = best.x.segment<3>(9 + 3 * (q - 1));
  res.gyr_scale_order = bm.ks;
  cov_gm = best.cov;
  gm_names.clear();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      gm_names.push_back("gyr.m." + std::to_string(i) + "." + std::to_string(j));
  for (int q = 1; q <= bm.ks; ++q)
    for (int i = 0; i < 3; ++i)
      gm_names.push_back(std::string("gyr.scale_tc.") + kAxis[i] + ".s" + std::to_string(q));
  StageStats st;
  st.kind = FitStage::GyrMotion;
  st.name = "gyroscope motions";
  st.n_residuals = 2 * use.size();
  st.n_params = static_cast<std::size_t>(bm.np());
  st.chi2 = best.chi2;
  st.chi2_dof = best.chi2_dof;
  st.condition = best.condition;
  st.rank = best.rank;
  st.optimiser = best.optimiser;
  if (cands.size() > 1) st.optimiser += "; scale temperature order by BIC {" + note + "}";
  res.stages.push_back(st);
  validate_motions(bm, best.x, use);
  if (best.chi2_dof > kChi2FailFactor) {
    const std::string what =
        "gyroscope motion stage chi2/dof " + text::printf_line("%.3g", best.chi2_dof) +
        ": the integrated gyro does not carry the gravity direction from pose to pose as the "
        "noise allows (timing gaps, rotations beyond the gyro's range, or a wrong "
        "accelerometer model)" +
        (opt.temp_order >= 0 ? ", with --temp-order " + std::to_string(opt.temp_order) + " given"
                             : std::string());
    stage_misfit(what, best.chi2_dof);
  }
}

void Engine::build_chain() {
  n_seg = 1;
  seg_first.assign(1, 0);
  ints[0].R0.setIdentity();
  ints[0].seg = 0;
  for (std::size_t k = 0; k < motions.size(); ++k) {
    StaticInt &nx = ints[k + 1];
    if (motions[k].saturated) {
      nx.R0.setIdentity();
      nx.seg = n_seg++;
      seg_first.push_back(static_cast<int>(k + 1));
    } else {
      nx.R0 = ints[k].R0 * integrate(motions[k], Mg, gyr_s, 2, nullptr);
      nx.seg = ints[k].seg;
    }
  }
  have_chain = true;
}

// Never worse than uncalibrated: K-fold over the motions, M_g refitted without the held-out
// ones by one Gauss-Newton step from the full solution (the problem is nearly linear and the
// held-out motions move it little: the step uses the full fit's Jacobian, no re-integration),
// their predicted gravity-direction error against the one with the nominal weights only (no
// bias removed, M = I). Robust: the medians of the two errors are compared (a fold whose few
// training motions leave M_g poorly determined spoils its held-out motions' rms, not the
// median), on the rests that passed the detector's stationarity test. The fold's step is the
// minimum-norm one (directions its motions do not determine keep the full solution's values).
void Engine::validate_motions(const GyrMotionModel &m, const VectorXd &x_full,
                              const std::vector<int> &use) {
  constexpr int K = 3;
  if (use.size() < 3 * static_cast<std::size_t>(K)) return;
  VectorXd r;
  MatrixXd J;
  gyr_motion_problem(m, use).eval(x_full, r, &J);
  std::vector<double> e_after, e_before;
  const Vector3d zero[3] = {Vector3d::Zero(), Vector3d::Zero(), Vector3d::Zero()};
  const Eigen::Index np = J.cols();
  for (int f = 0; f < K; ++f) {
    std::vector<Eigen::Index> tr, te;
    for (std::size_t k = 0; k < use.size(); ++k)
      (static_cast<int>(k % K) == f ? te : tr).push_back(static_cast<Eigen::Index>(k));
    MatrixXd Jt(2 * static_cast<Eigen::Index>(tr.size()), np);
    VectorXd rt(Jt.rows());
    for (std::size_t q = 0; q < tr.size(); ++q) {
      Jt.middleRows(2 * static_cast<Eigen::Index>(q), 2) = J.middleRows(2 * tr[q], 2);
      rt.segment<2>(2 * static_cast<Eigen::Index>(q)) = r.segment<2>(2 * tr[q]);
    }
    // Minimum-norm step: directions the training motions do not determine (singular values
    // below 1 % of the largest; a few motions of a short session) stay at the full solution,
    // instead of a basic solution's arbitrary large values there.
    Eigen::JacobiSVD<MatrixXd> svd(Jt, Eigen::ComputeThinU | Eigen::ComputeThinV);
    svd.setThreshold(1e-2);
    const VectorXd dx = -svd.solve(rt);
    for (Eigen::Index k : te) {
      const MotionData &md = motions[static_cast<std::size_t>(use[static_cast<std::size_t>(k)])];
      const Eigen::Vector2d e = r.segment<2>(2 * k) + J.middleRows(2 * k, 2) * dx;
      const double ea = e.norm() * md.sigma * 180.0 / kPi;
      MotionData raw = md;
      for (std::size_t i = md.first; i <= md.last; ++i)
        for (int c = 0; c < 3; ++c)
          raw.buf[5 * (i - md.first) + static_cast<std::size_t>(c)] = s.samples[i].gyr[c] * wg;
      const Matrix3d R0 = integrate(raw, Matrix3d::Identity(), zero, 0, nullptr);
      const double eb = angle_deg(R0.transpose() * ints[static_cast<std::size_t>(md.from)].xa,
                                  ints[static_cast<std::size_t>(md.to)].xa);
      e_after.push_back(ea);
      e_before.push_back(eb);
    }
  }
  auto median = [](std::vector<double> x) {
    std::sort(x.begin(), x.end());
    const std::size_t h = x.size() / 2;
    return x.size() % 2 ? x[h] : 0.5 * (x[h - 1] + x[h]);
  };
  validation.motion_heldout_deg = median(e_after);
  validation.motion_uncal_deg = median(e_before);
  if (validation.motion_heldout_deg > validation.motion_uncal_deg) {
    const std::string what =
        "the calibration predicts held-out motions worse than no calibration (gravity "
        "direction after motions " +
        text::printf_line("%.3g deg median", validation.motion_heldout_deg) + " against " +
        text::printf_line("%.3g deg", validation.motion_uncal_deg) + " without it, over " +
        std::to_string(use.size()) + " motions between " + std::to_string(ints.size()) +
        " rests that passed the stationarity test; `strapcal inspect` shows them)";
    if (!opt.force)
      throw Error(sc::ErrorCode::Rejected,
                  s.source + ": " + what + "; nothing written (--force to write it)");
    res.warnings.push_back(what);
  }
}

}  // namespace sc::fit::detail
