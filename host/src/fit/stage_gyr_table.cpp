// strapcal host — the rate-table fit (table.hpp; docs/fit.md, "Rate-table method").
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>
#include <vector>

#include "io/constants.hpp"
#include "fit/context.hpp"
#include "fit/table.hpp"
#include "fit/table_detail.hpp"
#include "io/error.hpp"
#include "io/params_json.hpp"
#include "io/session_csv.hpp"
#include "io/printf.hpp"

namespace sc::fit {

using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;
using table_detail::estimate;
using table_detail::floor_for;
using table_detail::Inputs;
using table_detail::Model;
using table_detail::Output;
using table_detail::pack;
using table_detail::Win;

namespace {

constexpr double kAllanFloorPerB = 0.664;   // IEEE Std 952: Allan floor of a flicker B
constexpr double kCommonFloorFactor = 2.0;  // as fit/engine.hpp (docs/fit.md)

}  // namespace

bool has_table_log(const Session &s) {
  if (s.table.empty() || s.table.size() != s.samples.size()) return false;
  for (const auto &t : s.table)
    if (t.rate_dps != 0 && (t.axis[0] != 0 || t.axis[1] != 0 || t.axis[2] != 0)) return true;
  return false;
}

namespace {

// What the steps below share once the windows are weighted: the session, the options, gravity,
// the windows in physical units, their count weights and white noise.
struct Prepared {
  Prepared(const Session &session, const FitOptions &options, FitContext context)
      : s(session), opt(options), ctx(std::move(context)), g(ctx.g_mps2) {}
  const Session &s;
  const FitOptions &opt;
  const FitContext ctx;  // gravity, latitude, temperatures, given weights (fit/context.hpp)
  double g;
  int M = 0;                   // mountings
  std::vector<Vector3d> axes;  // per mounting, as logged
  std::vector<Win> rests, spins;
  double wa = 0, wg = 0;      // count weights
  double va = 0, vg = 0;      // white variance per sample (mean over the axes)
  std::vector<double> n_acc;  // per mounting: samples of its rests
};

// The floors (variances): acc per mounting fa2, spin to spin fs2, the rate vectors' direction
// fn2, mounting to mounting fc2, and the Allan floors under them.
struct Floors {
  double fa_min = 0, fg_min = 0;
  double fa2 = 0, fs2 = 0, fn2 = 0, fc2 = 0;
};

// The median sample period (of at most about 5000 steps).
double median_dt_s(const std::vector<Sample> &v) {
  const std::size_t N = v.size();
  std::vector<double> dts;
  for (std::size_t i = 1; i < N; i += std::max<std::size_t>(1, N / 5000))
    dts.push_back(v[i].t_s - v[i - 1].t_s);
  std::nth_element(dts.begin(), dts.begin() + std::ptrdiff_t(dts.size() / 2), dts.end());
  return dts.empty() ? 0.01 : dts[dts.size() / 2];
}

// Per mounting: a rest and two distinct rates; at least 4 mountings.
void check_mountings(const Session &s, const table_detail::Windows &W) {
  const int M = static_cast<int>(W.axes.size());
  for (int k = 0; k < M; ++k) {
    bool rest = false;
    std::vector<double> rates;
    for (const auto &w : W.rests) rest = rest || w.mount == k;
    for (const auto &w : W.spins)
      if (w.mount == k && std::find(rates.begin(), rates.end(), w.rate_rad_s) == rates.end())
        rates.push_back(w.rate_rad_s);
    const Vector3d &a = W.axes[std::size_t(k)];
    const std::string ax = "(" + text::printf_line("%g", a[0]) + ", " +
                           text::printf_line("%g", a[1]) + ", " + text::printf_line("%g", a[2]) +
                           ")";
    if (!rest)
      throw Error(ErrorCode::NotObservable,
                  s.source + ": rate-table log: mounting " + ax + " has no rest");
    if (rates.size() < 2)
      throw Error(ErrorCode::NotObservable, s.source + ": rate-table log: mounting " + ax +
                                                " needs spins at two distinct rates");
  }
  if (M < 4)
    throw Error(ErrorCode::NotObservable,
                s.source + ": rate-table log: " + std::to_string(M) +
                    " mountings; the six-position accelerometer and the gyro matrix need at "
                    "least 4 (each body axis along the table axis both ways: 6)");
}

// The count weights (given, of the unit: the context's; or from the first rest and the table's
// rates), applied to the windows' means.
void weigh_windows(Prepared &P, FitResult &res) {
  double wa = P.ctx.acc_weight_mps2;
  double wg = P.ctx.gyr_weight_rad_s;
  if (!(wa > 0)) {
    wa = P.g / P.rests.front().xa.norm();
    res.warnings.push_back(
        "accelerometer count weight not given (--acc-lsb): taken from the "
        "first rest as g/|r| = " +
        text::printf_line("%.6g m/s^2 per count", wa) + "; M_a is relative to it");
  }
  if (!(wg > 0)) {
    std::vector<double> k;
    k.reserve(P.spins.size());
    for (const auto &w : P.spins) k.push_back(std::fabs(w.rate_rad_s) / w.xg.norm());
    std::nth_element(k.begin(), k.begin() + std::ptrdiff_t(k.size() / 2), k.end());
    wg = k[k.size() / 2];
    res.warnings.push_back(
        "gyro count weight not given (--gyr-lsb): taken from the table's "
        "rates as " +
        text::printf_line("%.6g rad/s per count", wg) + "; M_g is relative to it");
  }
  for (auto &w : P.rests) {
    w.xa *= wa;
    w.xg *= wg;
  }
  for (auto &w : P.spins) {
    w.xa *= wa;
    w.xg *= wg;
  }
  P.wa = wa;
  P.wg = wg;
}

// White noise per sample, pooled over the rests (each rest's mean removed).
void pooled_rest_noise(Prepared &P, FitResult &res) {
  const auto &v = P.s.samples;
  double dof = 0;
  Vector3d va3 = Vector3d::Zero(), vg3 = Vector3d::Zero();
  for (const auto &w : P.rests) {
    for (std::size_t i = w.first; i < w.last; ++i) {
      const Vector3d a = Vector3d(v[i].acc[0], v[i].acc[1], v[i].acc[2]) * P.wa - w.xa;
      const Vector3d r = Vector3d(v[i].gyr[0], v[i].gyr[1], v[i].gyr[2]) * P.wg - w.xg;
      va3 += a.cwiseAbs2();
      vg3 += r.cwiseAbs2();
    }
    dof += w.n - 1;
  }
  va3 /= dof;
  vg3 /= dof;
  P.va = va3.mean();
  P.vg = vg3.mean();
  for (int i = 0; i < 3; ++i) {
    res.acc_noise_mps2[i] = std::sqrt(va3[i]);
    res.gyr_noise_rad_s[i] = std::sqrt(vg3[i]);
  }
  res.noise_from = "table rests";
}

// The model's structure and first weights (white noise only), and the estimator's inputs.
void build_model(Prepared &P, Model &m, Inputs &in, FitResult &res) {
  const int M = P.M;
  m.n_mount = M;
  m.g = P.g;
  for (const auto &a : P.axes) m.u.push_back(a.normalized());
  in.xa.assign(std::size_t(M), Vector3d::Zero());
  P.n_acc.assign(std::size_t(M), 0.0);
  for (const auto &w : P.rests) {
    in.xa[std::size_t(w.mount)] += w.n * w.xa;
    P.n_acc[std::size_t(w.mount)] += w.n;
  }
  for (int k = 0; k < M; ++k) in.xa[std::size_t(k)] /= P.n_acc[std::size_t(k)];
  for (const auto &w : P.spins) {
    in.y.push_back(w.xg);
    m.spin_mount.push_back(w.mount);
    m.spin_rate.push_back(w.rate_rad_s);
  }
  in.delta.assign(std::size_t(M), Vector3d::Zero());
  const TableGeometry &tg = P.s.table_geom;
  const bool lev = std::isfinite(tg.axis_elevation_deg) && tg.axis_elevation_deg == 90.0;
  const bool dir =
      lev || (std::isfinite(tg.axis_elevation_deg) && std::isfinite(tg.axis_heading_deg));
  if (dir && P.ctx.has_lat) {  // --lat, else the log's table_lat_deg
    const double lat = P.ctx.lat_deg;
    const double e = tg.axis_elevation_deg * kRadPerDeg,
                 h = lev ? 0.0 : tg.axis_heading_deg * kRadPerDeg;
    m.omega_known = true;
    m.omega = kEarthRate_rad_s * (std::cos(e) * std::cos(h) * std::cos(lat * kRadPerDeg) +
                                  std::sin(e) * std::sin(lat * kRadPerDeg));
  } else {
    m.w_omega = 3.0 / (kEarthRate_rad_s * kEarthRate_rad_s);
    res.warnings.push_back(
        "the Earth rate along the table axis is not known (the log states no levelled table or "
        "no latitude): it is one unknown bounded by the Earth rate; the gyro bias comes from the "
        "+- mounting symmetry, and the g-sensitivity's part along A n_m is uncertain by about "
        "W / g");
  }
  for (int k = 0; k < M; ++k) m.w_acc.push_back(1.0 / (P.va / P.n_acc[std::size_t(k)]));
  for (const auto &w : P.spins) m.w_y.push_back(1.0 / (P.vg / w.n));
  m.w_d.assign(std::size_t(M), 1.0);
  m.w_c.assign(std::size_t(M), 1.0);
}

// The estimate at the weights of the floors f: the acc and spin weights first, then the step 1b
// and step 2 weights from the variances that depend on w_y only.
Output solve_weighted(const Prepared &P, const Floors &f, const Inputs &in, Model &m) {
  const int M = P.M;
  for (int k = 0; k < M; ++k)
    m.w_acc[std::size_t(k)] = 1.0 / (P.va / P.n_acc[std::size_t(k)] + f.fa2);
  for (std::size_t j = 0; j < P.spins.size(); ++j) m.w_y[j] = 1.0 / (P.vg / P.spins[j].n + f.fs2);
  Output o = estimate(in, m, true);  // var_d, var_c depend on w_y only
  for (int k = 0; k < M; ++k) {
    m.w_d[std::size_t(k)] = 1.0 / (o.var_d[std::size_t(k)] + f.fn2);
    m.w_c[std::size_t(k)] = 1.0 / (o.var_c[std::size_t(k)] + f.fc2);
  }
  return estimate(in, m, true);
}

// The floor of whitened residuals rw (3 per item q / 3) with white variance white(item) and
// weight weight(item), for n_dof degrees of freedom.
template <class White, class Weight>
double floor_of(const VectorXd &rw, White white, Weight weight, int n_dof) {
  std::vector<double> r, w;
  for (Eigen::Index q = 0; q < rw.size(); ++q) {
    r.push_back(rw(q) / std::sqrt(weight(int(q / 3))));
    w.push_back(white(int(q / 3)));
  }
  return floor_for(r, w, n_dof);
}

// Floors: the acc per-mounting floor fa2, the spin-to-spin gyro floor fs2, the rate vectors'
// direction floor fn2 (step 1b: what the table axes n_k from the accelerometer leave) and the
// mounting-to-mounting gyro floor fc2, each from its step's residuals (chi2 = dof), the gyro
// ones at least the bias instability's Allan floor when it is given. They set the weights;
// the covariance comes from the inputs' variances through the estimator. Returns the estimate at
// the final floors.
Output solve_with_floors(const Prepared &P, Floors &f, const Inputs &in, Model &m, FitResult &res) {
  const int M = P.M;
  f.fa_min = std::pow(kAllanFloorPerB * P.opt.acc_bias_instability_mps2, 2);
  f.fg_min = std::pow(kAllanFloorPerB * P.opt.gyr_bias_instability_rad_s, 2);
  f.fa2 = f.fa_min;
  f.fs2 = f.fg_min;
  f.fn2 = 0;
  f.fc2 = f.fg_min;
  Output o;
  try {
    o = solve_weighted(P, f, in, m);
  } catch (const Error &e) {
    if (e.code() != ErrorCode::NotObservable) throw;
    m.fit_g = false;  // fewer mountings than G needs: bias only
    o = solve_weighted(P, f, in, m);
    res.warnings.push_back("gyro g-sensitivity: 9 terms held at 0 (nominal): " + std::to_string(M) +
                           " mountings do not determine it (6 do)");
  }
  const int p_c_data = o.p_c - (m.omega_known ? 0 : 1);
  for (int pass = 0; pass < 3; ++pass) {
    f.fa2 = std::max(f.fa_min, floor_of(
                                   o.r_acc, [&](int k) { return P.va / P.n_acc[std::size_t(k)]; },
                                   [&](int k) { return m.w_acc[std::size_t(k)]; }, 3 * M - 12));
    f.fs2 = std::max(f.fg_min, floor_of(
                                   o.r_y, [&](int j) { return P.vg / P.spins[std::size_t(j)].n; },
                                   [&](int j) { return m.w_y[std::size_t(j)]; },
                                   3 * int(P.spins.size()) - o.p_y));
    f.fn2 = floor_of(
        o.r_d, [&](int k) { return o.var_d[std::size_t(k)]; },
        [&](int k) { return m.w_d[std::size_t(k)]; }, 3 * M - 9);
    f.fc2 = std::max(f.fg_min, floor_of(
                                   o.r_c, [&](int k) { return o.var_c[std::size_t(k)]; },
                                   [&](int k) { return m.w_c[std::size_t(k)]; }, 3 * M - p_c_data));
    o = solve_weighted(P, f, in, m);
  }
  return o;
}

// Covariance: J S J^T over every input, J by central differences (in is perturbed and restored).
MatrixXd table_covariance(const Prepared &P, const Floors &f, Inputs &in, const Model &m,
                          FitResult &res) {
  const int M = P.M;
  std::vector<double> var;  // input variances, in the order of the loop below
  std::vector<double *> slot;
  for (int k = 0; k < M; ++k)
    for (int i = 0; i < 3; ++i) {
      slot.push_back(&in.xa[std::size_t(k)][i]);
      var.push_back(P.va / P.n_acc[std::size_t(k)] + f.fa2);
    }
  for (std::size_t j = 0; j < P.spins.size(); ++j)
    for (int i = 0; i < 3; ++i) {
      slot.push_back(&in.y[j][i]);
      var.push_back(P.vg / P.spins[j].n + f.fs2);
    }
  for (int k = 0; k < M; ++k)
    for (int i = 0; i < 3; ++i) {
      slot.push_back(&in.delta[std::size_t(k)][i]);
      var.push_back(f.fc2);
    }
  // The session-common gyro offset: a session shorter than the bias instability's correlation
  // times sits off the long-term bias as a whole; the scalar method's convention (fit/engine.hpp,
  // kCommonFloorFactor): variance 2 f^2 of the mounting-to-mounting floor, at least the Allan
  // floor (0.664 B)^2 when B is given.
  for (int i = 0; i < 3; ++i) {
    slot.push_back(&in.common[i]);
    var.push_back(std::max(kCommonFloorFactor * f.fc2, f.fg_min));
  }
  const TableGeometry &tg = P.s.table_geom;
  const double acc_ppm = std::isfinite(tg.rate_accuracy_ppm) ? tg.rate_accuracy_ppm : 0.0;
  slot.push_back(&in.eps);
  var.push_back(std::pow(1e-6 * acc_ppm, 2));
  if (!std::isfinite(tg.rate_accuracy_ppm))
    res.warnings.push_back(
        "the table's rate accuracy is not stated (table_rate_accuracy_ppm): the gyro scale "
        "sigmas hold only the noise, not the table's own rate error");
  if (!m.omega_known) {
    slot.push_back(&in.omega_obs);
    var.push_back(1.0 / m.w_omega);
  }
  MatrixXd cov = MatrixXd::Zero(30, 30);
  for (std::size_t q = 0; q < slot.size(); ++q) {
    if (!(var[q] > 0)) continue;
    const double h = 0.1 * std::sqrt(var[q]), x0 = *slot[q];
    *slot[q] = x0 + h;
    const VectorXd pp = pack(estimate(in, m, false));
    *slot[q] = x0 - h;
    const VectorXd pm = pack(estimate(in, m, false));
    *slot[q] = x0;
    const VectorXd d = (pp - pm) / (2 * h);
    cov += var[q] * d * d.transpose();
  }
  return cov;
}

// One stage's statistics from its whitened residuals r and p parameters.
void add_stage(FitResult &res, FitStage kind, const char *name, const VectorXd &r, int p,
               double cond, double floor2, const char *unit) {
  StageStats st;
  st.kind = kind;
  st.name = name;
  st.n_residuals = std::size_t(r.size());
  st.n_params = std::size_t(p);
  st.chi2 = r.squaredNorm();
  const double d = double(r.size() - p);
  st.chi2_dof = d > 0 ? st.chi2 / d : 0;
  st.condition = cond;
  st.rank = p;
  st.optimiser = "linear least squares (QR); floor " +
                 text::printf_line("%.3g ", std::sqrt(floor2)) + unit +
                 " (from the residuals: chi2 = dof)";
  res.stages.push_back(st);
}

void add_table_stages(FitResult &res, const Output &o, const Model &m, const Floors &f) {
  const int p_c_data = o.p_c - (m.omega_known ? 0 : 1);
  using S = FitStage;
  add_stage(res, S::Acc, "accelerometer (six-position on the table's rests)", o.r_acc, 12,
            o.cond_acc, f.fa2, "m/s^2");
  add_stage(res, S::Table, "gyro rate table (spins at known rates, per mounting)", o.r_y, o.p_y, 0,
            f.fs2, "rad/s");
  add_stage(res, S::Table, "gyro matrix (rate vectors against the table axes)", o.r_d, 9, o.cond_y,
            f.fn2, "rad");
  add_stage(res, S::Table, "gyro bias and g-sensitivity (mounting offsets)", o.r_c, p_c_data,
            o.cond_c, f.fc2, "rad/s");
}

// Parameters, entries (every term, the fitted ones with their sigma) and the covariance block.
void fill_table_params(FitResult &res, const Prepared &P, const Output &o, const Model &m,
                       const MatrixXd &cov) {
  sc_params_t &p = res.params;
  sc_params_identity(&p, P.wa, P.wg);
  p.t_ref_degc = P.ctx.t_ref_degc;
  p.t_min_degc = P.ctx.t_min_degc;
  p.t_max_degc = P.ctx.t_max_degc;
  for (int i = 0; i < 3; ++i) {
    p.acc.bias[i][0] = o.ba[i];
    p.gyr.bias[i][0] = o.bg[i];
    for (int j = 0; j < 3; ++j) {
      p.acc.m[i][j] = j <= i ? o.L(i, j) : 0.0;
      p.gyr.m[i][j] = o.Mg(i, j);
      p.g_sens_rad_s_per_mps2[i][j] = o.G(i, j);
    }
  }
  std::vector<ParamId> ids;  // the fitted terms in pack() order
  using T = ParamId::Triad;
  using K = ParamId::Kind;
  for (const auto &l : kLower) ids.push_back({T::Acc, K::Matrix, l[0], l[1]});
  for (int i = 0; i < 3; ++i) ids.push_back({T::Acc, K::Bias, i, 0});
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) ids.push_back({T::Gyr, K::Matrix, i, j});
  for (int i = 0; i < 3; ++i) ids.push_back({T::Gyr, K::Bias, i, 0});
  if (m.fit_g)
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) ids.push_back({T::Gyr, K::GSens, i, j});
  const auto n_fit = static_cast<int>(ids.size());
  const char *pw[4] = {"", "/degC", "/degC^2", "/degC^3"};
  auto add = [&](const ParamId &id, const std::string &unit) {
    ParamEntry e;
    e.id = id;
    e.name = id.name();
    e.unit = unit;
    e.value = id.in(p);
    for (std::size_t k = 0; k < ids.size(); ++k)
      if (ids[k].name() == e.name) {
        e.fitted = true;
        e.sigma = std::sqrt(std::max(0.0, cov(Eigen::Index(k), Eigen::Index(k))));
      }
    res.entries.push_back(e);
  };
  for (T t : {T::Acc, T::Gyr}) {
    const std::string unit = t == T::Acc ? "m/s^2" : "rad/s";
    for (int i = 0; i < 3; ++i)
      for (int q = 0; q < 4; ++q) add({t, K::Bias, i, q}, unit + pw[q]);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        if (t == T::Gyr || j <= i)
          add({t, K::Matrix, i, j}, "1");
        else {
          ParamEntry e;  // above the diagonal of M_a: 0 by the body frame's definition
          e.id = {t, K::Matrix, i, j};
          e.name = e.id.name();
          e.unit = "1";
          res.entries.push_back(e);
        }
    for (int i = 0; i < 3; ++i)
      for (int q = 1; q <= 2; ++q) add({t, K::ScaleTc, i, q}, std::string("1") + pw[q]);
  }
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) add({T::Gyr, K::GSens, i, j}, "(rad/s)/(m/s^2)");
  CovarianceBlock b;
  b.kind = FitStage::Table;
  b.stage = "rate table";
  for (const auto &id : ids) b.names.push_back(id.name());
  for (int i = 0; i < n_fit; ++i)
    for (int j = 0; j < n_fit; ++j) b.cov.push_back(cov(i, j));
  res.covariance.push_back(std::move(b));
}

// Rests as poses; the gyro at rest after calibration (what `strapcal check` reports).
void add_rest_poses(FitResult &res, const Prepared &P, double t_ref, const Output &o, double fc2) {
  const auto &v = P.s.samples;
  double s2 = 0, mx = 0, v2 = 0;
  for (const auto &w : P.rests) {
    Pose ps;
    ps.first = w.first;
    ps.last = w.last;
    ps.t_start_s = v[w.first].t_s;
    ps.t_end_s = v[w.last - 1].t_s;
    ps.temp_degc = P.s.has_temp ? v[w.first].temp_degc : t_ref;
    const Vector3d a = o.L * (w.xa - o.ba);
    ps.g_err_before_mps2 = w.xa.norm() - P.g;
    ps.g_err_after_mps2 = a.norm() - P.g;
    ps.rest_rate_after_rad_s = (o.Mg * (w.xg - o.bg - o.G * a)).norm();
    s2 += ps.rest_rate_after_rad_s * ps.rest_rate_after_rad_s;
    mx = std::max(mx, ps.rest_rate_after_rad_s);
    v2 += 3.0 * P.vg / w.n + 3.0 * fc2;
    res.poses.push_back(ps);
  }
  const double np = double(P.rests.size());
  res.rest_rate_rms_rad_s = std::sqrt(s2 / np);
  res.rest_rate_max_rad_s = mx;
  res.rest_rate_allowance_rad_s = kEarthRate_rad_s + 3.0 * std::sqrt(v2 / np);
  res.has_initial_rest = false;
  res.window_s = kTableSettleS;
}

}  // namespace

FitResult fit_rate_table(const Session &s, const FitOptions &opt) {
  if (!has_table_log(s))
    throw Error(ErrorCode::NotObservable, s.source + ": no rate-table log (table_* columns)");
  FitResult res;
  res.method = FitMethod::RateTable;
  // Gravity (--g, --lat/--alt or the log's latitude), T_ref (checked against the session) and
  // the ranges, the given count weights (fit/context.hpp).
  Prepared P(s, opt, resolve_context(s, opt, FitMethod::RateTable));
  record_context(P.ctx, res);
  res.rate_hz = 1.0 / median_dt_s(s.samples);
  res.n_samples = s.samples.size();

  table_detail::Windows W = table_detail::table_windows(s);
  if (W.skipped_short > 0)
    res.warnings.push_back(std::to_string(W.skipped_short) +
                           " spins not used: shorter than one table turn after settling");
  check_mountings(s, W);
  P.M = static_cast<int>(W.axes.size());
  P.axes = std::move(W.axes);
  P.rests = std::move(W.rests);
  P.spins = std::move(W.spins);
  weigh_windows(P, res);
  pooled_rest_noise(P, res);

  Model m;
  Inputs in;
  build_model(P, m, in, res);
  Floors f;
  const Output o = solve_with_floors(P, f, in, m, res);
  const MatrixXd cov = table_covariance(P, f, in, m, res);
  add_table_stages(res, o, m, f);
  fill_table_params(res, P, o, m, cov);
  add_rest_poses(res, P, P.ctx.t_ref_degc, o, f.fc2);

  res.warnings.insert(
      res.warnings.begin(),
      "rate-table method: the session carries a table log (" + std::to_string(P.M) +
          " mountings, " + std::to_string(P.spins.size()) + " spins, " +
          std::to_string(P.rests.size()) +
          " rests): M_g, the gyro bias and G from the known rates" +
          (m.omega_known ? " with the Earth rate along the levelled table's axis" : "") +
          "; M_a and the accelerometer bias from the six-position rests");
  res.warnings.push_back(
      "rate-table method: the temperature terms (bias c1..c3, scale s1, s2 of both triads) are "
      "held at 0 (nominal): the session is at one temperature");
  set_serial(res.params, opt.serial);
  return res;
}

}  // namespace sc::fit
