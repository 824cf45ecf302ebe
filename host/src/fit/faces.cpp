// strapcal host — the six-face protocol fit (faces.hpp; docs/fit.md, "Six-face method").
#include "io/constants.hpp"
#include "fit/faces.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>

#include "fit/context.hpp"
#include "fit/faces_params.hpp"
#include "fit/faces_protocol.hpp"
#include "fit/lsq.hpp"
#include "fit/motion.hpp"
#include "fit/rotation_lower.hpp"
#include "io/error.hpp"
#include "io/params_json.hpp"
#include "io/session_csv.hpp"
#include "io/printf.hpp"

namespace sc::fit {

using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

namespace {

constexpr double kTwoPi = 2 * kPi;

Matrix3d skew(const Vector3d &v) {
  Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

Matrix3d exp_so3(const Vector3d &r) {
  const double a = r.norm();
  if (a < 1e-12) return Matrix3d::Identity() + skew(r);
  return Eigen::AngleAxisd(a, r / a).toRotationMatrix();
}

double rotation_angle_deg(const Matrix3d &R) { return Eigen::AngleAxisd(R).angle() * 180.0 / kPi; }

using faces_detail::Analysis;
using faces_detail::Stat;
using faces_detail::Turn;

struct Engine {
  const Session &s;
  const Detection &det;
  const FitOptions &opt;
  Analysis A;
  FitResult res;
  double wa = 1, wg = 1, g = kStandardGravity_mps2;
  bool has_lat = false;
  double lat_s = 0, lat_c = 0;
  double t_ref = 25, t_min = 25, t_max = 25;
  double dt_med = 0.01;
  std::vector<int> faces;  // static intervals that are faces
  // accelerometer
  Vector3d ba = Vector3d::Zero();
  Matrix3d L = Matrix3d::Identity(), Q = Matrix3d::Identity();
  MatrixXd cov_acc;  // (b 3, L 6, rho 3)
  double acc_floor2 = 0;
  // gyro
  Vector3d bg = Vector3d::Zero();
  Matrix3d G = Matrix3d::Zero(), Mg = Matrix3d::Identity();
  MatrixXd cov_gs;  // (b 3, G 9 row-major)
  MatrixXd cov_gm;  // M_g 9 row-major
  double gyr_floor2 = 0;
  bool g_fitted = false;

  Engine(const Session &ss, const Detection &d, const FitOptions &o) : s(ss), det(d), opt(o) {}

  Vector3d acc_of(const Stat &st) const { return wa * st.ra; }
  Vector3d gyr_of(const Stat &st) const { return wg * st.rg; }
  Vector3d ref_of(int face) const {
    Vector3d r = Vector3d::Zero();
    r[face / 2] = face % 2 ? -g : g;
    return r;
  }

  void setup() {
    if (s.samples.size() < 2) throw Error(s.source + ": the session has too few samples");
    A = faces_detail::analyse(s, det);
    if (!A.why.empty())
      throw Error(sc::ErrorCode::NotObservable,
                  s.source + ": not a six-face session: " + A.why +
                      " (see strapcal inspect for what the detector found)");
    // Gravity, latitude, T_ref and the ranges, the given count weights (fit/context.hpp).
    const FitContext ctx = resolve_context(s, opt, FitMethod::Faces);
    record_context(ctx, res);
    g = ctx.g_mps2;
    has_lat = ctx.has_lat;
    if (has_lat) {
      lat_s = std::sin(ctx.lat_deg * kPi / 180.0);
      lat_c = std::cos(ctx.lat_deg * kPi / 180.0);
    }
    t_ref = ctx.t_ref_degc;
    t_min = ctx.t_min_degc;
    t_max = ctx.t_max_degc;
    res.threshold_factor = det.threshold_factor;
    res.window_s = det.window_s;
    res.rate_hz = det.rate_hz;
    res.n_samples = s.samples.size();
    dt_med = det.dt_s > 0 ? det.dt_s : (det.rate_hz > 0 ? 1.0 / det.rate_hz : 0.01);
    for (std::size_t i = 0; i < A.st.size(); ++i)
      if (A.st[i].face >= 0) faces.push_back(static_cast<int>(i));
    if (A.n_other > 0)
      res.warnings.push_back(std::to_string(A.n_other) +
                             " static intervals are not on a face (gravity more than " +
                             text::printf_line("%.0f", kFaceToleranceDeg) +
                             " deg from every axis): not used by the six-face method");
    if (opt.temp_order > 0)
      res.warnings.push_back("--temp-order " + std::to_string(opt.temp_order) +
                             " ignored: the six-face method fits no temperature terms");
    // Weights.
    wa = ctx.acc_weight_mps2;
    if (!(wa > 0)) {  // an `lsb` column without --acc-lsb
      const double m = std::accumulate(faces.begin(), faces.end(), 0.0, [&](double a, int j) {
        return a + (A.st[static_cast<std::size_t>(j)].ra - A.coarse_bias).norm();
      });
      wa = g * static_cast<double>(faces.size()) / m;
      res.warnings.push_back(
          "accelerometer count weight not given (--acc-lsb): taken from the faces as g/|r| = " +
          text::printf_line("%.6g m/s^2 per count", wa) + "; M_a is relative to it");
    }
    wg = ctx.gyr_weight_rad_s;
    if (!(wg > 0)) {  // an `lsb` column without --gyr-lsb
      const double m = std::accumulate(A.turns.begin(), A.turns.end(), 0.0,
                                       [](double a, const Turn &t) { return a + t.v_raw.norm(); });
      wg = kTwoPi * static_cast<double>(A.turns.size()) / m;
      res.warnings.push_back(
          "gyro count weight not given (--gyr-lsb): taken from the turns as 2 pi / |integral| "
          "= " +
          text::printf_line("%.6g rad/s per count", wg) + "; M_g is relative to it");
    }
    for (int k = 0; k < 3; ++k) {
      res.acc_noise_mps2[k] = std::sqrt(det.acc_var[k]) * wa;
      res.gyr_noise_rad_s[k] = std::sqrt(det.gyr_var[k]) * wg;
    }
  }

  // ---------------------------------------------------------------- accelerometer
  // Residuals of the face equations, whitened by sigma^2 = white / N + floor.
  void acc_residuals(const VectorXd &p, const Matrix3d &Q0, VectorXd &r) const {
    const Vector3d b = p.segment<3>(0);
    Matrix3d Lm = Matrix3d::Zero();
    for (int k = 0; k < 6; ++k) Lm(kLower[k][0], kLower[k][1]) = p[3 + k];
    const Matrix3d Qm = exp_so3(p.segment<3>(9)) * Q0;
    r.resize(3 * static_cast<int>(faces.size()));
    for (std::size_t j = 0; j < faces.size(); ++j) {
      const Stat &st = A.st[static_cast<std::size_t>(faces[j])];
      const Vector3d e = Qm * (Lm * (acc_of(st) - b)) - ref_of(st.face);
      for (int i = 0; i < 3; ++i)
        r[3 * static_cast<int>(j) + i] =
            e[i] / std::sqrt(det.acc_var[i] * wa * wa / st.n + acc_floor2);
    }
  }

  void fit_acc() {
    const int nf = static_cast<int>(faces.size());
    // Linear start: M y_j - c = ref_j, 12 unknowns (M row-major, c).
    MatrixXd X = MatrixXd::Zero(3 * nf, 12);
    VectorXd y(3 * nf);
    for (int j = 0; j < nf; ++j) {
      const Stat &st = A.st[static_cast<std::size_t>(faces[static_cast<std::size_t>(j)])];
      const Vector3d a = acc_of(st);
      const Vector3d ref = ref_of(st.face);
      for (int i = 0; i < 3; ++i) {
        for (int q = 0; q < 3; ++q) X(3 * j + i, 3 * i + q) = a[q];
        X(3 * j + i, 9 + i) = -1;
        y[3 * j + i] = ref[i];
      }
    }
    const VectorXd th = X.colPivHouseholderQr().solve(y);
    Matrix3d M;
    for (int i = 0; i < 3; ++i)
      for (int q = 0; q < 3; ++q) M(i, q) = th[3 * i + q];
    if (!(M.determinant() > 0))
      throw Error(sc::ErrorCode::NotObservable,
                  s.source +
                      ": six-face accelerometer fit: the faces give a singular or "
                      "mirrored matrix (are the axes labelled consistently?)");
    const Vector3d b0 = M.inverse() * th.segment<3>(9);
    Matrix3d Q0, L0;
    rotation_times_lower(M, Q0, L0);
    VectorXd p0(12);
    p0.segment<3>(0) = b0;
    for (int k = 0; k < 6; ++k) p0[3 + k] = L0(kLower[k][0], kLower[k][1]);
    p0.segment<3>(9).setZero();

    LsqProblem prob;
    prob.n_res = 3 * nf;
    prob.n_par = 12;
    prob.eval = [&](const VectorXd &p, VectorXd &r, MatrixXd *J) {
      acc_residuals(p, Q0, r);
      if (!J) return;
      J->resize(prob.n_res, 12);
      for (int k = 0; k < 12; ++k) {
        const double h = 1e-6;
        VectorXd pp = p, pm = p, rp, rm;
        pp[k] += h;
        pm[k] -= h;
        acc_residuals(pp, Q0, rp);
        acc_residuals(pm, Q0, rm);
        J->col(k) = (rp - rm) / (2 * h);
      }
    };
    LsqOptions lo;
    lo.use_nlopt = false;
    lo.scale_by_residual = false;
    LsqResult lr = solve_lsq(prob, p0, lo);
    // Face-to-face floor (variance component), then the final fit with it.
    {
      VectorXd r;
      acc_residuals(lr.x, Q0, r);
      double se = 0, sv = 0;
      for (int j = 0; j < nf; ++j) {
        const Stat &st = A.st[static_cast<std::size_t>(faces[static_cast<std::size_t>(j)])];
        for (int i = 0; i < 3; ++i) {
          const double v = det.acc_var[i] * wa * wa / st.n;
          const double e = r[3 * j + i] * std::sqrt(v);
          se += e * e;
          sv += v;
        }
      }
      const double n = 3.0 * nf, p = 12.0;
      acc_floor2 = n > p ? std::max(0.0, (se * n / (n - p) - sv) / n) : 0.0;
      if (acc_floor2 > 0) lr = solve_lsq(prob, lr.x, lo);
    }
    if (!lr.full_rank)
      throw Error(sc::ErrorCode::NotObservable,
                  s.source + ": six-face accelerometer fit is rank-deficient (rank " +
                      std::to_string(lr.rank) + " of 12)");
    ba = lr.x.segment<3>(0);
    L.setZero();
    for (int k = 0; k < 6; ++k) L(kLower[k][0], kLower[k][1]) = lr.x[3 + k];
    Q = exp_so3(lr.x.segment<3>(9)) * Q0;
    cov_acc = lr.cov;
    // The part of the bias drift common to the whole session cannot be told from c0: 2 f^2, the
    // scalar method's convention (docs/fit.md).
    for (int i = 0; i < 3; ++i) cov_acc(i, i) += 2 * acc_floor2;
    StageStats st;
    st.kind = FitStage::Acc;
    st.name = "accelerometer (six faces)";
    st.n_residuals = static_cast<std::size_t>(prob.n_res);
    st.n_params = 12;
    st.chi2 = lr.chi2;
    st.chi2_dof = prob.n_res > 12 ? lr.chi2 / (prob.n_res - 12) : 0;
    st.condition = lr.condition;
    st.rank = lr.rank;
    st.optimiser =
        lr.optimiser + text::printf_line(", face floor %.3g m/s^2", std::sqrt(acc_floor2));
    res.stages.push_back(st);
    const Vector3d rho = Eigen::AngleAxisd(Q).angle() * Eigen::AngleAxisd(Q).axis();
    res.warnings.push_back(
        "six-face method: the box faces are rotated from the sensor body frame by " +
        text::printf_line("%.3f deg", rho.norm() * 180.0 / kPi) +
        " (taken out: M_a is reported in the body-frame convention, M_g in the same frame)");
  }

  // Compensated acceleration of a static interval.
  Vector3d acc_comp(const Stat &st) const { return L * (acc_of(st) - ba); }

  // ---------------------------------------------------------------- gyro at rest
  // Per face (pooled over its static intervals): mean rate, its white variance per axis, the up
  // direction (body), and the Earth-rate covariance.
  void fit_gyr_static() {
    Vector3d xf[6], vf[6], af[6];
    double nf[6] = {0, 0, 0, 0, 0, 0};
    for (int f = 0; f < 6; ++f) xf[f] = af[f] = Vector3d::Zero();
    for (int j : faces) {
      const Stat &st = A.st[static_cast<std::size_t>(j)];
      xf[st.face] += st.n * gyr_of(st);
      af[st.face] += st.n * acc_comp(st);
      nf[st.face] += st.n;
    }
    const double W = kEarthRate_rad_s;
    const Matrix3d Mg_inv = Mg.inverse();
    Matrix3d C[6];
    for (int f = 0; f < 6; ++f) {
      xf[f] /= nf[f];
      af[f] /= nf[f];
      for (int i = 0; i < 3; ++i) vf[f][i] = det.gyr_var[i] * wg * wg / nf[f];
      const Vector3d up = af[f].normalized();
      if (has_lat) {
        xf[f] -= Mg_inv * (W * lat_s * up);  // vertical Earth rate, known
        C[f] = Mg_inv *
               ((W * lat_c) * (W * lat_c) / 2 * (Matrix3d::Identity() - up * up.transpose())) *
               Mg_inv.transpose();
      } else {
        C[f] = Mg_inv * (W * W / 3 * Matrix3d::Identity()) * Mg_inv.transpose();
      }
    }
    // GLS: x_f = b + G a_f, 18 equations, 12 unknowns (b, G row-major); iterate for the floor.
    auto solve = [&](double floor2, VectorXd &x, MatrixXd &cov, double &chi2, VectorXd &e_raw) {
      MatrixXd X = MatrixXd::Zero(18, 12);
      VectorXd y(18);
      MatrixXd Wt = MatrixXd::Zero(18, 18);
      for (int f = 0; f < 6; ++f) {
        for (int i = 0; i < 3; ++i) {
          X(3 * f + i, i) = 1;
          for (int q = 0; q < 3; ++q) X(3 * f + i, 3 + 3 * i + q) = af[f][q];
          y[3 * f + i] = xf[f][i];
        }
        Matrix3d Cf = C[f];
        for (int i = 0; i < 3; ++i) Cf(i, i) += vf[f][i] + floor2;
        const Matrix3d Ci = Cf.inverse();
        Wt.block<3, 3>(3 * f, 3 * f) = Ci;
      }
      const MatrixXd N = X.transpose() * Wt * X;
      cov = N.inverse();
      x = cov * X.transpose() * Wt * y;
      e_raw = y - X * x;
      chi2 = e_raw.dot(Wt * e_raw);
    };
    VectorXd x, e;
    MatrixXd cov;
    double chi2 = 0;
    solve(0, x, cov, chi2, e);
    {
      double sv = 0;
      for (int f = 0; f < 6; ++f) sv += vf[f].sum() + C[f].trace();
      const double n = 18, p = 12;
      gyr_floor2 = std::max(0.0, (e.squaredNorm() * n / (n - p) - sv) / n);
    }
    if (gyr_floor2 > 0) solve(gyr_floor2, x, cov, chi2, e);
    bg = x.segment<3>(0);
    for (int i = 0; i < 3; ++i)
      for (int q = 0; q < 3; ++q) G(i, q) = x[3 + 3 * i + q];
    cov_gs = cov;
    for (int i = 0; i < 3; ++i) cov_gs(i, i) += 2 * gyr_floor2;
    g_fitted = true;
    StageStats st;
    st.kind = FitStage::GyrStatic;
    st.name = "gyro at rest (six faces)";
    st.n_residuals = 18;
    st.n_params = 12;
    st.chi2 = chi2;
    st.chi2_dof = chi2 / 6.0;
    Eigen::JacobiSVD<MatrixXd> sv(cov);
    st.condition = std::sqrt(sv.singularValues()[0] / sv.singularValues()[11]);
    st.rank = 12;
    st.optimiser =
        "linear GLS" + text::printf_line(", face floor %.3g rad/s", std::sqrt(gyr_floor2));
    res.stages.push_back(st);
  }

  // ---------------------------------------------------------------- gyro turns
  // Rotation of the body during turn t relative to its start, from the nominal rates with the
  // local bias removed; returns A = integral (R(t)^T - I) dt (Earth rate at rest -> error of the
  // integrated rate) and the end attitude.
  Matrix3d turn_earth_map(const Turn &t, const Vector3d &lb, const Matrix3d &M,
                          Matrix3d *R_end) const {
    Quat q;
    Matrix3d Am = Matrix3d::Zero();
    auto rate = [&](std::size_t k) {
      const Sample &x = s.samples[k];
      return Vector3d(M * (wg * Vector3d(x.gyr[0], x.gyr[1], x.gyr[2]) - lb));
    };
    Matrix3d Rprev = Matrix3d::Identity();
    for (std::size_t k = t.a; k < t.b; ++k) {
      const double h = s.samples[k + 1].t_s - s.samples[k].t_s;
      const Vector3d w0 = rate(k), w1 = rate(k + 1), wm = 0.5 * (w0 + w1);
      rk4_step(q, w0.data(), wm.data(), w1.data(), h);
      const Matrix3d R = quat_to_matrix(q);
      Am += 0.5 * h * (Rprev.transpose() + R.transpose() - 2 * Matrix3d::Identity());
      Rprev = R;
    }
    if (R_end) *R_end = Rprev;
    return Am;
  }

  // M_g from the integrated turn vectors V (3 x n) and the box rotation (rho about Q).
  Matrix3d mg_of(const MatrixXd &V, const Vector3d &rho) const {
    const int n = static_cast<int>(V.cols());
    MatrixXd T = MatrixXd::Zero(3, n);
    for (int j = 0; j < n; ++j) {
      const Turn &t = A.turns[static_cast<std::size_t>(used_turns[static_cast<std::size_t>(j)])];
      T(t.axis, j) = kTwoPi * t.sign;
    }
    // M_box V = T in least squares: M_box = T V^T (V V^T)^-1.
    const Matrix3d Mbox = T * V.transpose() * (V * V.transpose()).inverse();
    return (exp_so3(rho) * Q).transpose() * Mbox;
  }
  std::vector<int> used_turns;

  void fit_gyr_turns() {
    for (std::size_t j = 0; j < A.turns.size(); ++j)
      if (!A.turns[j].saturated) used_turns.push_back(static_cast<int>(j));
    const std::size_t n_sat = A.turns.size() - used_turns.size();
    if (n_sat > 0)
      res.warnings.push_back(std::to_string(n_sat) +
                             " turns excluded: the gyro saturated during them");
    const int n = static_cast<int>(used_turns.size());
    MatrixXd V(3, n);
    MatrixXd covV = MatrixXd::Zero(3 * n, 3 * n);  // vec(V) column-major: turn j at 3j
    const double W = kEarthRate_rad_s;
    for (int j = 0; j < n; ++j) {
      const Turn &t = A.turns[static_cast<std::size_t>(used_turns[static_cast<std::size_t>(j)])];
      const Stat &p = A.st[static_cast<std::size_t>(t.before)];
      const Stat &q = A.st[static_cast<std::size_t>(t.after)];
      const Vector3d lb = wg * (p.n * p.rg + q.n * q.rg) / (p.n + q.n);
      const Matrix3d Am = turn_earth_map(t, lb, Mg, nullptr);
      Vector3d v = wg * t.v_raw;
      const Vector3d up = acc_comp(p).normalized();
      Matrix3d Ce;
      if (has_lat) {
        v -= Am * (Mg.inverse() * (W * lat_s * up));
        Ce = (W * lat_c) * (W * lat_c) / 2 * (Matrix3d::Identity() - up * up.transpose());
      } else {
        Ce = W * W / 3 * Matrix3d::Identity();
      }
      V.col(j) = v;
      Matrix3d Cv = Am * Ce * Am.transpose();
      for (int i = 0; i < 3; ++i) {
        const double var = det.gyr_var[i] * wg * wg;                 // per sample
        Cv(i, i) += var * dt_med * t.T                               // angle random walk
                    + t.T * t.T * (var / (p.n + q.n) + gyr_floor2);  // local bias
      }
      covV.block<3, 3>(3 * j, 3 * j) = Cv;
    }
    Eigen::JacobiSVD<MatrixXd> svd(V);
    const double smax = svd.singularValues()[0], smin = svd.singularValues()[2];
    if (!(smin > 1e-3 * smax))
      throw Error(
          sc::ErrorCode::NotObservable,
          s.source + ": six-face gyro fit: the turns do not span three axes (rank-deficient)");
    Mg = mg_of(V, Vector3d::Zero());
    // Covariance of M_g (row-major) from V and the box rotation rho, numerically.
    const int nin = 3 * n + 3;
    MatrixXd Jm(9, nin);
    for (int k = 0; k < nin; ++k) {
      MatrixXd Vp = V, Vm = V;
      Vector3d rp = Vector3d::Zero(), rm = Vector3d::Zero();
      const double h = k < 3 * n ? 1e-7 * std::max(1.0, std::fabs(V(k % 3, k / 3))) : 1e-7;
      if (k < 3 * n) {
        Vp(k % 3, k / 3) += h;
        Vm(k % 3, k / 3) -= h;
      } else {
        rp[k - 3 * n] += h;
        rm[k - 3 * n] -= h;
      }
      const Matrix3d d = (mg_of(Vp, rp) - mg_of(Vm, rm)) / (2 * h);
      for (int i = 0; i < 3; ++i)
        for (int q = 0; q < 3; ++q) Jm(3 * i + q, k) = d(i, q);
    }
    MatrixXd Cin = MatrixXd::Zero(nin, nin);
    Cin.topLeftCorner(3 * n, 3 * n) = covV;
    Cin.bottomRightCorner(3, 3) = cov_acc.block<3, 3>(9, 9);
    cov_gm = Jm * Cin * Jm.transpose();
    StageStats st;
    st.kind = FitStage::GyrMotion;
    st.name = "gyro turns (six-face)";
    st.n_residuals = 3 * static_cast<std::size_t>(n);
    st.n_params = 9;
    const Matrix3d Mbox = Q * Mg;
    double chi2 = 0;
    for (int j = 0; j < n; ++j) {
      const Turn &t = A.turns[static_cast<std::size_t>(used_turns[static_cast<std::size_t>(j)])];
      Vector3d ref = Vector3d::Zero();
      ref[t.axis] = kTwoPi * t.sign;
      const Vector3d e = Mbox * V.col(j) - ref;
      chi2 += e.dot(covV.block<3, 3>(3 * j, 3 * j).inverse() * e);
    }
    st.chi2 = chi2;
    st.chi2_dof = n > 3 ? chi2 / (3.0 * n - 9.0) : 0;
    st.condition = smax / smin;
    st.rank = 3 * std::min(3, n);
    st.optimiser = n == 3 ? "exactly determined (3 turns, 9 equations)" : "linear least squares";
    res.stages.push_back(st);
  }

  // ---------------------------------------------------------------- output
  void residuals() {
    for (std::size_t j = 0; j < A.st.size(); ++j) {
      const Stat &st = A.st[j];
      if (st.face < 0) continue;
      Pose p;
      p.first = st.first;
      p.last = st.last;
      p.t_start_s = s.samples[st.first].t_s;
      p.t_end_s = s.samples[st.last - 1].t_s;
      p.temp_degc = st.temp;
      p.g_err_before_mps2 = acc_of(st).norm() - g;
      p.g_err_after_mps2 = acc_comp(st).norm() - g;
      res.poses.push_back(p);
    }
    // Per turn: the rotation left after the full turn (ideally none), with the nominal weights
    // only and with the calibration (global bias and G, not the turn's local bias).
    auto pose_index = [&](std::size_t first) {
      for (std::size_t k = 0; k < res.poses.size(); ++k)
        if (res.poses[k].first == first) return static_cast<int>(k);
      return -1;
    };
    for (int j : used_turns) {
      const Turn &t = A.turns[static_cast<std::size_t>(j)];
      MotionResidual mr;
      mr.from_pose = pose_index(A.st[static_cast<std::size_t>(t.before)].first);
      mr.to_pose = pose_index(A.st[static_cast<std::size_t>(t.after)].first);
      mr.duration_s = t.T;
      Matrix3d R;
      turn_earth_map(t, Vector3d::Zero(), Matrix3d::Identity(), &R);
      mr.dir_err_before_deg = rotation_angle_deg(R);
      const Vector3d lb = bg + G * acc_comp(A.st[static_cast<std::size_t>(t.before)]);
      turn_earth_map(t, lb, Mg, &R);
      mr.dir_err_after_deg = rotation_angle_deg(R);
      res.motions.push_back(mr);
    }
  }

  void fill_params() {
    const faces_detail::Solution x{wa, wg, t_ref, t_min,   t_max,  ba,     L,
                                   bg, G,  Mg,    cov_acc, cov_gs, cov_gm, g_fitted};
    faces_detail::fill_params(res, x, s.has_temp, opt.serial);
  }

  void run() {
    setup();
    fit_acc();
    // First gyro pass with M_g = I (the Earth-rate mapping), turns, then the final static pass.
    fit_gyr_static();
    fit_gyr_turns();
    // The first static pass's statistics give way to the final pass's; the stages in the
    // order accelerometer, gyro at rest, gyro turns.
    const auto first_static =
        std::find_if(res.stages.begin(), res.stages.end(),
                     [](const auto &st) { return st.kind == FitStage::GyrStatic; });
    res.stages.erase(first_static);
    fit_gyr_static();
    std::stable_sort(res.stages.begin(), res.stages.end(),
                     [](const StageStats &a, const StageStats &b) { return a.kind < b.kind; });
    residuals();
    fill_params();
  }
};

}  // namespace

FitResult fit_faces(const Session &s, const Detection &det, const FitOptions &opt) {
  Engine e(s, det, opt);
  e.run();
  return std::move(e.res);
}

}  // namespace sc::fit
