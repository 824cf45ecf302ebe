// strapcal host — the fitting engine (see fit.hpp; method and derivations in docs/fit.md).
#include "fit/fit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "fit/detect.hpp"
#include "fit/lsq.hpp"
#include "fit/motion.hpp"
#include "io/error.hpp"
#include "io/params_json.hpp"
#include "io/session_csv.hpp"

namespace sc::fit {

using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

double normal_gravity_mps2(double lat_deg, double alt_m) {
  // WGS84: g = g_e (1 + k sin^2 phi) / sqrt(1 - e^2 sin^2 phi), free-air -3.086e-6 /m.
  const double s2 = std::pow(std::sin(lat_deg * M_PI / 180.0), 2);
  const double ge = 9.7803253359, k = 0.00193185265241, e2 = 0.00669437999013;
  return ge * (1 + k * s2) / std::sqrt(1 - e2 * s2) - 3.086e-6 * alt_m;
}

namespace {

constexpr const char *kAxis[3] = {"x", "y", "z"};
constexpr double kMinTempSpanDegc = 2.0;  // temperature terms need at least this span
// Variance of the session-common bias offset, in units of the pose-to-pose floor f^2. For a
// flicker-type bias instability the offset of a session-long average from the long-term mean
// has no finite "true" value (it grows with the logarithm of the time span); 2 f^2 is our
// convention: the Allan variance is half the mean square difference of two averages, so an
// offset between the session and the long-term mean is taken as a difference of two
// averages, 2 sigma_A^2 ~ 2 f^2. Checked against the simulator's Gauss-Markov bank
// (tests/unit/test_fit.cpp, recovery tests).
constexpr double kCommonFloorFactor = 2.0;

std::string fmt(const char *f, double a) {
  char b[128];
  std::snprintf(b, sizeof b, f, a);
  return b;
}
std::string fmt2(const char *f, double a, double b2) {
  char b[160];
  std::snprintf(b, sizeof b, f, a, b2);
  return b;
}

// A static chunk: sufficient statistics of <= kChunkS of one static interval.
struct Chunk {
  std::size_t first = 0, last = 0;
  int interval = 0;
  double n = 0;
  Vector3d xa = Vector3d::Zero(), xg = Vector3d::Zero();  // mean nominal (weighted) readings
  double P[4] = {1, 0, 0, 0};                             // mean dT^k
  double temp = 0;
  Vector3d a = Vector3d::Zero();  // compensated acceleration (after the accelerometer stage)
};

struct StaticInt {
  std::size_t first = 0, last = 0;
  int c_begin = 0, c_end = 0;  // chunk range
  double n = 0;
  double temp = 0;
  Vector3d xa = Vector3d::Zero(), xg = Vector3d::Zero();
  double P[4] = {1, 0, 0, 0};
  Vector3d a = Vector3d::Zero();
  Matrix3d R0 = Matrix3d::Identity();  // body-this-pose -> body of its segment's first pose
  int seg = 0;
};

struct MotionData {
  int from = 0, to = 0;
  std::size_t first = 0, last = 0;  // samples [first, last] inclusive
  bool saturated = false;
  double duration = 0;
  // per sample: u (3) = nominal gyro minus bias minus G a, dT, time step to the next sample
  std::vector<double> buf;
  double sigma = 1;  // of one tangent component of the direction residual (rad)
};

double temp_of(const Session &s, const Sample &x, double t_ref) {
  return s.has_temp ? x.temp_degc : t_ref;
}

// Parameter packing of the accelerometer stage: c0 (3), M lower (6), c1..cKb (3 each),
// s1..sKs (3 each).
constexpr int kLower[6][2] = {{0, 0}, {1, 0}, {1, 1}, {2, 0}, {2, 1}, {2, 2}};

struct Engine {
  const Session &s;
  const FitOptions &opt;
  FitResult res;
  Detection det;
  double wa = 1, wg = 1;
  double g = kStandardGravity_mps2;
  double t_ref = 25, t_min = 25, t_max = 25;
  bool temp_span = false;
  double lat_s = 0, lat_c = 0;  // sin, cos of the latitude (if known)
  std::vector<Chunk> chunks;
  std::vector<StaticInt> ints;
  std::vector<MotionData> motions;
  double var_a = 0, var_g = 0;            // mean per-sample noise variance (physical units)
  double acc_floor2 = 0, gyr_floor2 = 0;  // pose-level noise floors (variance components)
  bool have_chain = false;                // StaticInt::R0 / seg valid (after the motion stage)
  int n_seg = 0;
  std::vector<int> seg_first;  // first interval of every chain segment
  // results
  Vector3d acc_c[4];
  Matrix3d Ma = Matrix3d::Identity();
  Vector3d acc_s[3];
  Vector3d gyr_c[4];
  Matrix3d G = Matrix3d::Zero();
  Matrix3d Mg = Matrix3d::Identity();
  Vector3d gyr_s[3];
  bool g_fitted = false;
  MatrixXd cov_acc, cov_gs, cov_gm;
  std::vector<std::string> acc_names, gs_names, gm_names;

  Engine(const Session &ss, const FitOptions &o) : s(ss), opt(o) {
    for (int k = 0; k < 4; ++k) acc_c[k] = gyr_c[k] = Vector3d::Zero();
    for (int k = 0; k < 3; ++k) acc_s[k] = gyr_s[k] = Vector3d::Zero();
  }

  void progress(double f, const char *stage) const {
    if (opt.progress) opt.progress(f, stage);
  }

  // ---------------------------------------------------------------- setup
  void setup() {
    if (s.samples.empty()) throw Error(s.source + ": the session has no samples");
    if (opt.g_mps2 > 0) {
      g = opt.g_mps2;
    } else if (opt.has_lat) {
      g = normal_gravity_mps2(opt.lat_deg, opt.alt_m);
    } else {
      g = kStandardGravity_mps2;
      res.warnings.push_back(
          "local gravity not given (--g or --lat/--alt): standard gravity 9.80665 m/s^2 assumed; "
          "an error of dg in g becomes a common scale error dg/g of the accelerometer");
    }
    if (opt.has_lat) {
      lat_s = std::sin(opt.lat_deg * M_PI / 180.0);
      lat_c = std::cos(opt.lat_deg * M_PI / 180.0);
    } else {
      res.warnings.push_back(
          "latitude not given (--lat): the Earth rate (15.04 deg/h) is treated as an unknown "
          "rate of that size at every pose instead of removing its vertical part");
    }
    res.g_mps2 = g;
    progress(0.0, "detecting static intervals");
    det = detect_static(s);
    res.threshold_factor = det.threshold_factor;
    res.window_s = det.window_s;
    res.rate_hz = det.rate_hz;
    res.n_samples = s.samples.size();

    // Temperature range of the session.
    if (s.has_temp) {
      double mn = std::numeric_limits<double>::infinity(), mx = -mn;
      for (const auto &x : s.samples) {
        mn = std::min(mn, x.temp_degc);
        mx = std::max(mx, x.temp_degc);
      }
      if (!std::isfinite(mn) || !std::isfinite(mx))
        throw Error(s.source + ": temperature is not finite");
      t_min = mn;
      t_max = mx;
    } else {
      t_min = t_max = 25.0;
    }
    res.session_t_min_degc = t_min;
    res.session_t_max_degc = t_max;
    temp_span = s.has_temp && (t_max - t_min) >= kMinTempSpanDegc;
    t_ref = std::round(0.5 * (t_min + t_max) * 10.0) / 10.0;
    if (std::isfinite(opt.t_ref_degc)) {
      if (s.has_temp && (opt.t_ref_degc < t_min - 0.5 || opt.t_ref_degc > t_max + 0.5))
        throw Error(s.source + ": reference temperature " + fmt("%.2f degC", opt.t_ref_degc) +
                    " is outside the session's range " + fmt2("%.2f..%.2f degC", t_min, t_max));
      t_ref = opt.t_ref_degc;
    }
    if (t_max - t_min < 1.0) {
      // Calibrated range at least 1 degC wide about the session's temperature; outside it the
      // firmware clamps and flags (never a silent extrapolation).
      const double mid = 0.5 * (t_min + t_max);
      t_min = std::floor((mid - 0.5) * 100.0) / 100.0;
      t_max = std::ceil((mid + 0.5) * 100.0) / 100.0;
    } else {
      t_min = std::floor(t_min * 100.0) / 100.0;
      t_max = std::ceil(t_max * 100.0) / 100.0;
    }
    t_min = std::min(t_min, t_ref);  // a given T_ref up to 0.5 degC outside the data
    t_max = std::max(t_max, t_ref);

    // Weights.
    const auto &rest = det.statics[0];
    if (s.acc_unit == AccUnit::Lsb) {
      if (opt.acc_lsb_mps2 > 0) {
        wa = opt.acc_lsb_mps2;
      } else {
        Vector3d m = Vector3d::Zero();
        for (std::size_t i = rest.first; i < rest.last; ++i)
          m += Vector3d(s.samples[i].acc[0], s.samples[i].acc[1], s.samples[i].acc[2]);
        m /= static_cast<double>(rest.last - rest.first);
        wa = g / m.norm();
        res.warnings.push_back(
            "accelerometer count weight not given (--acc-lsb): taken from the initial rest as "
            "g/|r| = " +
            fmt("%.6g m/s^2 per count", wa) + "; M_a is relative to it");
      }
    } else {
      wa = acc_unit_to_mps2(s.acc_unit);
    }
    if (s.gyr_unit == GyrUnit::Lsb) {
      wg = opt.gyr_lsb_rad_s > 0 ? opt.gyr_lsb_rad_s : 0.0;  // 0: estimated after stage B
    } else {
      wg = gyr_unit_to_rad_s(s.gyr_unit);
    }
    for (int k = 0; k < 3; ++k) {
      res.acc_noise_mps2[k] = std::sqrt(det.acc_var[k]) * wa;
      var_a += det.acc_var[k] * wa * wa / 3.0;
    }
  }

  void build_statics() {
    progress(0.1, "static statistics");
    const std::size_t chunk_len =
        std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(kChunkS * det.rate_hz)));
    for (std::size_t k = 0; k < det.statics.size(); ++k) {
      const auto &iv = det.statics[k];
      StaticInt si;
      si.first = iv.first;
      si.last = iv.last;
      si.c_begin = static_cast<int>(chunks.size());
      const std::size_t len = iv.last - iv.first;
      const std::size_t nch = (len + chunk_len - 1) / chunk_len;
      for (std::size_t c = 0; c < nch; ++c) {
        Chunk ch;
        ch.first = iv.first + c * len / nch;
        ch.last = iv.first + (c + 1) * len / nch;
        ch.interval = static_cast<int>(k);
        Vector3d sa = Vector3d::Zero(), sg = Vector3d::Zero();
        double st = 0, p1 = 0, p2 = 0, p3 = 0;
        for (std::size_t i = ch.first; i < ch.last; ++i) {
          const Sample &x = s.samples[i];
          sa += Vector3d(x.acc[0], x.acc[1], x.acc[2]);
          sg += Vector3d(x.gyr[0], x.gyr[1], x.gyr[2]);
          const double T = temp_of(s, x, t_ref);
          const double dt = std::clamp(T, t_min, t_max) - t_ref;
          st += T;
          p1 += dt;
          p2 += dt * dt;
          p3 += dt * dt * dt;
        }
        ch.n = static_cast<double>(ch.last - ch.first);
        ch.xa = sa * (wa / ch.n);
        ch.xg = sg / ch.n;  // in input units until the gyro weight is known
        ch.temp = st / ch.n;
        ch.P[1] = p1 / ch.n;
        ch.P[2] = p2 / ch.n;
        ch.P[3] = p3 / ch.n;
        chunks.push_back(ch);
      }
      si.c_end = static_cast<int>(chunks.size());
      ints.push_back(si);
    }
  }

  void apply_gyro_weight() {
    for (auto &c : chunks) c.xg *= wg;
    var_g = 0;
    for (int k = 0; k < 3; ++k) {
      res.gyr_noise_rad_s[k] = std::sqrt(det.gyr_var[k]) * wg;
      var_g += det.gyr_var[k] * wg * wg / 3.0;
    }
  }

  void finish_intervals() {
    for (auto &si : ints) {
      si.n = 0;
      si.xa = si.xg = si.a = Vector3d::Zero();
      double T = 0, P[4] = {0, 0, 0, 0};
      for (int c = si.c_begin; c < si.c_end; ++c) {
        const Chunk &ch = chunks[static_cast<std::size_t>(c)];
        si.n += ch.n;
        si.xa += ch.n * ch.xa;
        si.xg += ch.n * ch.xg;
        si.a += ch.n * ch.a;
        T += ch.n * ch.temp;
        for (int k = 1; k < 4; ++k) P[k] += ch.n * ch.P[k];
      }
      si.xa /= si.n;
      si.xg /= si.n;
      si.a /= si.n;
      si.temp = T / si.n;
      for (int k = 1; k < 4; ++k) si.P[k] = P[k] / si.n;
    }
  }

  // ---------------------------------------------------------------- pose diversity
  void check_poses() {
    // Distinct orientations: gravity directions more than 10 degrees apart.
    std::vector<Vector3d> dirs;
    for (const auto &si : ints) {
      const Vector3d d = si.xa.normalized();
      bool dup = false;
      for (const auto &e : dirs)
        if (angle_deg(d, e) < 10.0) dup = true;
      if (!dup) dirs.push_back(d);
    }
    if (dirs.size() < 9)
      throw Error(s.source + ": too few poses: " + std::to_string(dirs.size()) +
                  " distinct static orientations found (" + std::to_string(ints.size()) +
                  " static intervals of >= 1 s); the 9 accelerometer terms need at least 9, "
                  "12 or more are recommended");
    // Diversity: the gravity directions must span 3-D (not all in one plane / cone).
    Matrix3d S = Matrix3d::Zero();
    for (const auto &d : dirs) S += d * d.transpose();
    Eigen::SelfAdjointEigenSolver<Matrix3d> es(S / static_cast<double>(dirs.size()));
    if (es.eigenvalues()[0] < 0.02)
      throw Error(s.source + ": poses not diverse: the gravity directions of the " +
                  std::to_string(dirs.size()) +
                  " poses lie close to one plane (smallest second moment " +
                  fmt("%.3f", es.eigenvalues()[0]) +
                  "); turn the sensor so that every axis points up and down");
  }

  // ---------------------------------------------------------------- accelerometer stage
  struct AccModel {
    int kb = 0, ks = 0;
    int np() const { return 9 + 3 * kb + 3 * ks; }
  };

  void acc_unpack(const AccModel &m, const VectorXd &x, Vector3d c[4], Matrix3d &M,
                  Vector3d sc[3]) const {
    for (int k = 0; k < 4; ++k) c[k] = Vector3d::Zero();
    for (int k = 0; k < 3; ++k) sc[k] = Vector3d::Zero();
    c[0] = x.segment<3>(0);
    M.setZero();
    for (int e = 0; e < 6; ++e) M(kLower[e][0], kLower[e][1]) = x[3 + e];
    for (int k = 1; k <= m.kb; ++k) c[k] = x.segment<3>(9 + 3 * (k - 1));
    for (int k = 1; k <= m.ks; ++k) sc[k] = x.segment<3>(9 + 3 * m.kb + 3 * (k - 1));
  }

  LsqProblem acc_problem(const AccModel &m) const {
    LsqProblem p;
    p.n_res = static_cast<int>(chunks.size());
    p.n_par = m.np();
    p.eval = [this, m](const VectorXd &x, VectorXd &r, MatrixXd *J) {
      Vector3d c[4], sc[3];
      Matrix3d M;
      acc_unpack(m, x, c, M, sc);
      r.resize(static_cast<int>(chunks.size()));
      if (J) J->setZero(static_cast<int>(chunks.size()), m.np());
      std::vector<double> sigs(chunks.size());
      for (std::size_t k = 0; k < chunks.size(); ++k) {
        const Chunk &ch = chunks[k];
        Vector3d b = c[0];
        for (int q = 1; q <= m.kb; ++q) b += c[q] * ch.P[q];
        const Vector3d u = ch.xa - b;
        const Vector3d v = M * u;
        Vector3d S = Vector3d::Ones();
        for (int q = 1; q <= m.ks; ++q) S += sc[q] * ch.P[q];
        const Vector3d a = S.cwiseProduct(v);
        const double na = a.norm();
        const Vector3d nh = a / na;
        const double sig = std::sqrt(nh.cwiseAbs2().dot(Vector3d::Constant(var_a)) / ch.n);
        const int row = static_cast<int>(k);
        sigs[k] = sig;
        r[row] = (na - g) / sig;
        if (!J) continue;
        const Vector3d ns = nh.cwiseProduct(S);     // d|a|/dv
        const Vector3d du = -(M.transpose() * ns);  // d|a|/db
        for (int i = 0; i < 3; ++i) (*J)(row, i) = du[i] / sig;
        for (int e = 0; e < 6; ++e) (*J)(row, 3 + e) = ns[kLower[e][0]] * u[kLower[e][1]] / sig;
        for (int q = 1; q <= m.kb; ++q)
          for (int i = 0; i < 3; ++i) (*J)(row, 9 + 3 * (q - 1) + i) = du[i] * ch.P[q] / sig;
        for (int q = 1; q <= m.ks; ++q)
          for (int i = 0; i < 3; ++i)
            (*J)(row, 9 + 3 * m.kb + 3 * (q - 1) + i) = nh[i] * v[i] * ch.P[q] / sig;
      }
      if (acc_floor2 <= 0) return;
      // Pose-level noise floor f^2 shared by the chunks of one interval: the covariance of the
      // white-whitened residuals of a block is I + f^2 s s^T (s_k = 1/sigma_k); its inverse
      // square root is I - beta u u^T with u = s/|s|, beta = 1 - 1/sqrt(1 + f^2 |s|^2).
      for (const auto &si : ints) {
        const int c0 = si.c_begin, m_ch = si.c_end - si.c_begin;
        VectorXd u(m_ch);
        for (int cc = 0; cc < m_ch; ++cc) u[cc] = 1.0 / sigs[static_cast<std::size_t>(c0 + cc)];
        const double s2 = u.squaredNorm();
        u /= std::sqrt(s2);
        const double beta = 1.0 - 1.0 / std::sqrt(1.0 + acc_floor2 * s2);
        r.segment(c0, m_ch) -= beta * u * u.dot(r.segment(c0, m_ch));
        if (J) J->middleRows(c0, m_ch) -= beta * u * (u.transpose() * J->middleRows(c0, m_ch));
      }
    };
    return p;
  }

  // Pose-level noise floor of the accelerometer (variance-component estimate): the bias
  // instability and random walk make every pose's mean differ from the model by more than the
  // white noise says, the same for all chunks of the pose. From the raw residuals e_k of a fit,
  // per interval the weighted mean e_i and its white variance v_i:
  //   f^2 = max(0, (sum e_i^2 * n / (n - p) - sum v_i) / n)        (n intervals, p parameters)
  double acc_floor_estimate(const AccModel &m, const VectorXd &x) {
    const double keep = acc_floor2;
    acc_floor2 = 0;
    VectorXd r;
    acc_problem(m).eval(x, r, nullptr);
    acc_floor2 = keep;
    double se = 0, sv = 0;
    for (const auto &si : ints) {
      double wsum = 0, esum = 0;
      for (int c = si.c_begin; c < si.c_end; ++c) {
        const Chunk &ch = chunks[static_cast<std::size_t>(c)];
        const double sig2 = var_a / ch.n;
        const double e = r[c] * std::sqrt(sig2);
        wsum += 1.0 / sig2;
        esum += e / sig2;
      }
      const double ei = esum / wsum;
      se += ei * ei;
      sv += 1.0 / wsum;
    }
    const double n = static_cast<double>(ints.size());
    if (n <= m.np() + 1) return 0;
    return std::max(0.0, (se * n / (n - m.np()) - sv) / n);
  }

  VectorXd acc_x0(const AccModel &m) const {
    VectorXd x = VectorXd::Zero(m.np());
    x[3] = x[5] = x[8] = 1.0;
    return x;
  }

  void fit_acc() {
    progress(0.2, "accelerometer (scalar method)");
    std::vector<AccModel> cands;
    if (opt.temp_order >= 0) {
      if (opt.temp_order > 0 && !temp_span)
        throw Error(s.source + ": --temp-order " + std::to_string(opt.temp_order) +
                    " needs a session that spans temperature (this one spans " +
                    fmt("%.2f degC", res.session_t_max_degc - res.session_t_min_degc) +
                    ", at least " + fmt("%.0f degC", kMinTempSpanDegc) + " needed)");
      cands.push_back({opt.temp_order, std::min(opt.temp_order, 2)});
    } else if (temp_span) {
      for (int k = 0; k <= 3; ++k) cands.push_back({k, std::min(k, 2)});
    } else {
      cands.push_back({0, 0});
    }
    // Pose-level floor from the richest candidate (two variance-component iterations).
    acc_floor2 = 0;
    for (int it = 0; it < 2; ++it) {
      const AccModel &mm = cands.back();
      if (chunks.size() <= static_cast<std::size_t>(mm.np())) break;
      LsqOptions lo;
      const LsqResult r = solve_lsq(acc_problem(mm), acc_x0(mm), lo);
      if (!r.full_rank) break;
      acc_floor2 = acc_floor_estimate(mm, r.x);
    }
    const double n = static_cast<double>(chunks.size());
    double best_bic = std::numeric_limits<double>::infinity();
    LsqResult best;
    AccModel bm;
    std::string bic_note;
    for (const auto &m : cands) {
      if (chunks.size() <= static_cast<std::size_t>(m.np())) continue;
      LsqOptions lo;
      lo.use_nlopt = true;
      LsqResult r = solve_lsq(acc_problem(m), acc_x0(m), lo);
      if (!r.full_rank) {
        if (opt.temp_order >= 0)
          throw Error(s.source +
                      ": the accelerometer model is not observable from these poses "
                      "(rank " +
                      std::to_string(r.rank) + " of " + std::to_string(m.np()) +
                      "); poses not diverse enough at every temperature");
        continue;
      }
      const double bic = n * std::log(std::max(r.chi2, 1e-300) / n) + m.np() * std::log(n);
      bic_note += (bic_note.empty() ? "" : ", ") + std::to_string(m.kb) + ": " + fmt("%.1f", bic);
      if (bic < best_bic) {
        best_bic = bic;
        best = r;
        bm = m;
      }
    }
    if (!std::isfinite(best_bic))
      throw Error(s.source +
                  ": the accelerometer model is not observable from these poses "
                  "(poses not diverse)");
    acc_unpack(bm, best.x, acc_c, Ma, acc_s);
    res.acc_bias_order = bm.kb;
    res.acc_scale_order = bm.ks;
    cov_acc = best.cov;
    // The bias the session sees is the model's c0 plus the bias-instability process averaged
    // over the session. Its pose-to-pose part is the floor f^2; the part common to the whole
    // session cannot be told from c0: added with kCommonFloorFactor * f^2.
    for (int i = 0; i < 3; ++i) cov_acc(i, i) += kCommonFloorFactor * acc_floor2;
    StageStats st;
    st.name = "accelerometer";
    st.n_residuals = chunks.size();
    st.n_params = static_cast<std::size_t>(bm.np());
    st.chi2 = best.chi2;
    st.chi2_dof = best.chi2_dof;
    st.condition = best.condition;
    st.rank = best.rank;
    st.optimiser = best.optimiser;
    if (cands.size() > 1) st.optimiser += "; temperature order by BIC {" + bic_note + "}";
    res.stages.push_back(st);
    // Compensated acceleration of every chunk.
    for (auto &ch : chunks) ch.a = acc_apply(ch.xa, ch.P);
    // names in packing order (for the covariance)
    acc_names.clear();
    for (int i = 0; i < 3; ++i) acc_names.push_back(std::string("acc.bias.") + kAxis[i] + ".c0");
    for (int e = 0; e < 6; ++e)
      acc_names.push_back("acc.m." + std::to_string(kLower[e][0]) + "." +
                          std::to_string(kLower[e][1]));
    for (int q = 1; q <= bm.kb; ++q)
      for (int i = 0; i < 3; ++i)
        acc_names.push_back(std::string("acc.bias.") + kAxis[i] + ".c" + std::to_string(q));
    for (int q = 1; q <= bm.ks; ++q)
      for (int i = 0; i < 3; ++i)
        acc_names.push_back(std::string("acc.scale_tc.") + kAxis[i] + ".s" + std::to_string(q));
  }

  Vector3d acc_apply(const Vector3d &xa, const double P[4]) const {
    Vector3d b = acc_c[0] + acc_c[1] * P[1] + acc_c[2] * P[2] + acc_c[3] * P[3];
    Vector3d S = Vector3d::Ones() + acc_s[1] * P[1] + acc_s[2] * P[2];
    return S.cwiseProduct(Ma * (xa - b));
  }

  // ---------------------------------------------------------------- gyro static stage
  // Mean rate at every static chunk: xg = b(dT) + G a + C^-1 w_earth + noise, C = diag(S) M_g.
  // w_earth = W sin(lat) n_up + (horizontal part, unknown heading). The horizontal part is the
  // same for all chunks of one interval: it enters as correlated noise with covariance
  // (W cos lat)^2 / 2 (I - n n^T) shared by the interval's chunks (GLS with the interval's full
  // covariance, whitened by its Cholesky factor). Without a latitude the whole Earth rate is
  // such noise, W^2/3 I.
  struct GyrStaticModel {
    int kb = 0;
    bool with_g = true;
    int np() const { return 3 * (kb + 1) + (with_g ? 9 : 0); }
  };

  struct LinearLs {
    MatrixXd A;
    VectorXd y;
  };

  // Earth-rate unknowns per chain segment: 2 (horizontal part in the tangent plane of the
  // segment's first pose, latitude known) or 3 (the whole vector, latitude unknown).
  int earth_cols() const { return have_chain ? n_seg * (opt.has_lat ? 2 : 3) : 0; }

  LinearLs gyr_static_system(const GyrStaticModel &m, bool raw = false) const {
    const int np = m.np() + earth_cols();
    const int ne = opt.has_lat ? 2 : 3;
    int rows = 0;
    for (const auto &si : ints) rows += 3 * (si.c_end - si.c_begin);
    LinearLs L;
    L.A.setZero(rows, np);
    L.y.setZero(rows);
    const double W = kEarthRate_rad_s;
    int row0 = 0;
    const Matrix3d Cinv = Mg.inverse();
    for (const auto &si : ints) {
      const int m_ch = si.c_end - si.c_begin;
      const int nr = 3 * m_ch;
      MatrixXd A = MatrixXd::Zero(nr, np);
      VectorXd y(nr);
      MatrixXd Sig = MatrixXd::Zero(nr, nr);
      const Vector3d nup = si.a.normalized();
      Matrix3d H = Matrix3d::Zero();
      Eigen::Matrix<double, 3, Eigen::Dynamic> Eb(3, ne);  // body-i directions of the unknowns
      Vector3d earth_known = Vector3d::Zero();
      if (have_chain) {
        // e_i = R0_i^T e_0: the segment's Earth vector carried to pose i by the motions.
        const StaticInt &s0 =
            ints[static_cast<std::size_t>(seg_first[static_cast<std::size_t>(si.seg)])];
        const Vector3d n0 = s0.a.normalized();
        if (opt.has_lat) {
          const auto B0 = tangent_basis(n0);
          Eb = si.R0.transpose() * B0;
          earth_known = (W * lat_s) * nup;
        } else {
          Eb = si.R0.transpose();
        }
      } else if (opt.has_lat) {
        H = 0.5 * W * W * lat_c * lat_c * (Matrix3d::Identity() - nup * nup.transpose());
        earth_known = (W * lat_s) * nup;
      } else {
        H = (W * W / 3.0) * Matrix3d::Identity();
      }
      H += gyr_floor2 * Matrix3d::Identity();
      for (int c = 0; c < m_ch; ++c) {
        const Chunk &ch = chunks[static_cast<std::size_t>(si.c_begin + c)];
        const Vector3d S = Vector3d::Ones() + gyr_s[1] * ch.P[1] + gyr_s[2] * ch.P[2];
        const Matrix3d CS = Cinv * S.cwiseInverse().asDiagonal();  // (diag(S) M_g)^-1
        const Vector3d yy = ch.xg - CS * earth_known;
        Eigen::Matrix<double, 3, Eigen::Dynamic> Ae(3, ne);
        if (have_chain) Ae = CS * Eb;
        for (int i = 0; i < 3; ++i) {
          const int r = 3 * c + i;
          y[r] = yy[i];
          for (int q = 0; q <= m.kb; ++q) A(r, 3 * q + i) = q == 0 ? 1.0 : ch.P[q];
          if (m.with_g)
            for (int j = 0; j < 3; ++j) A(r, 3 * (m.kb + 1) + 3 * i + j) = ch.a[j];
          if (have_chain)
            for (int j = 0; j < ne; ++j) A(r, m.np() + ne * si.seg + j) = Ae(i, j);
          Sig(r, r) += var_g / ch.n;
        }
        for (int c2 = 0; c2 < m_ch; ++c2) Sig.block<3, 3>(3 * c, 3 * c2) += H;
      }
      if (raw) {
        L.A.middleRows(row0, nr) = A;
        L.y.segment(row0, nr) = y;
      } else {
        Eigen::LLT<MatrixXd> llt(Sig);
        L.A.middleRows(row0, nr) = llt.matrixL().solve(A);
        L.y.segment(row0, nr) = llt.matrixL().solve(y);
      }
      row0 += nr;
    }
    return L;
  }

  // Slow bias noise across the whole session (thermal sessions): the gyro bias random walk and
  // the slowest bias-instability components drift over an hour like a temperature trend. Model:
  // per axis, the chunk residuals have covariance
  //   Sigma = diag(var_g / N_c) + f^2 [same interval] + K^2 min(t_c, t_c')
  // (white, pose floor, Wiener process from the session start), the same for the three axes.
  // K^2 by maximum likelihood on a grid: one Cholesky of n_chunks^2
  // per point. The Wiener model over-predicts the drift at the longest lags of a
  // Gauss-Markov-like bias instability, so these sigmas err on the large side (docs/fit.md).
  struct RwWhitener {
    Eigen::LLT<MatrixXd> llt;
    double logdet = 0;
  };

  RwWhitener rw_whitener(double K2, double floor_scale) const {
    const int n = static_cast<int>(chunks.size());
    MatrixXd S = MatrixXd::Zero(n, n);
    const double t0 = s.samples.front().t_s;
    std::vector<double> tc(chunks.size());
    for (std::size_t c = 0; c < chunks.size(); ++c)
      tc[c] = 0.5 * (s.samples[chunks[c].first].t_s + s.samples[chunks[c].last - 1].t_s) - t0;
    for (int i = 0; i < n; ++i) {
      const Chunk &ci = chunks[static_cast<std::size_t>(i)];
      S(i, i) += var_g / ci.n;
      for (int j = 0; j <= i; ++j) {
        const Chunk &cj = chunks[static_cast<std::size_t>(j)];
        double v = K2 * std::min(tc[static_cast<std::size_t>(i)], tc[static_cast<std::size_t>(j)]);
        if (ci.interval == cj.interval) v += floor_scale * gyr_floor2;
        S(i, j) += v;
        if (j != i) S(j, i) += v;
      }
    }
    RwWhitener w;
    w.llt.compute(S);
    const MatrixXd &L = w.llt.matrixLLT();
    for (int i = 0; i < n; ++i) w.logdet += 2.0 * std::log(L(i, i));
    return w;
  }

  LinearLs rw_system(const GyrStaticModel &m, const RwWhitener &w) const {
    const LinearLs raw = gyr_static_system(m, true);
    const int n = static_cast<int>(chunks.size()), np = static_cast<int>(raw.A.cols());
    LinearLs L;
    L.A.resize(3 * n, np);
    L.y.resize(3 * n);
    for (int ax = 0; ax < 3; ++ax) {
      MatrixXd A(n, np);
      VectorXd y(n);
      for (int c = 0; c < n; ++c) {
        A.row(c) = raw.A.row(3 * c + ax);
        y[c] = raw.y[3 * c + ax];
      }
      L.A.middleRows(ax * n, n) = w.llt.matrixL().solve(A);
      L.y.segment(ax * n, n) = w.llt.matrixL().solve(y);
    }
    return L;
  }

  double gyr_rw_K2 = 0;
  std::string rw_note;

  LsqResult solve_linear(const LinearLs &L) const {
    LsqProblem p;
    p.n_res = static_cast<int>(L.y.size());
    p.n_par = static_cast<int>(L.A.cols());
    p.eval = [&L](const VectorXd &x, VectorXd &r, MatrixXd *J) {
      r = L.A * x - L.y;
      if (J) *J = L.A;
    };
    LsqOptions lo;
    lo.use_nlopt = false;
    lo.max_gn_iter = 2;
    LsqResult r = solve_lsq(p, VectorXd::Zero(p.n_par), lo);
    r.optimiser = "linear least squares (GLS, SVD)";
    return r;
  }

  // Pose-level floor of the gyro (as acc_floor_estimate): per interval the N-weighted mean raw
  // residual e_i (3-vector); E|e_i|^2 = 3 var_g / N_i + tr(H_i) + 3 f^2.
  double gyr_floor_estimate(const GyrStaticModel &m, const VectorXd &x) const {
    const LinearLs L = gyr_static_system(m, true);
    const VectorXd e = L.y - L.A * x;
    const double W = kEarthRate_rad_s;
    const double trH = have_chain ? 0.0 : opt.has_lat ? W * W * lat_c * lat_c : W * W;
    double se = 0, sv = 0;
    int row = 0;
    for (const auto &si : ints) {
      Vector3d ei = Vector3d::Zero();
      double n = 0;
      for (int c = si.c_begin; c < si.c_end; ++c, row += 3) {
        const double nc = chunks[static_cast<std::size_t>(c)].n;
        ei += nc * e.segment<3>(row);
        n += nc;
      }
      ei /= n;
      se += ei.squaredNorm();
      sv += 3.0 * var_g / n + trH;
    }
    const double n = static_cast<double>(ints.size());
    const double p = (m.np() + earth_cols()) / 3.0;
    if (n <= p + 1) return 0;
    return std::max(0.0, (se * n / (n - p) - sv) / (3.0 * n));
  }

  void fit_gyr_static(bool final_pass) {
    progress(0.4, "gyroscope bias and g-sensitivity");
    std::vector<GyrStaticModel> cands;
    const int fixed_order = opt.temp_order >= 0 ? opt.temp_order : -1;
    const int kmax = temp_span ? 3 : 0;
    for (int k = 0; k <= kmax; ++k)
      if (fixed_order < 0 || k == fixed_order) cands.push_back({k, true});
    if (cands.empty()) cands.push_back({0, true});
    gyr_floor2 = 0;
    for (int it = 0; it < 2; ++it) {
      const GyrStaticModel &mm = cands.back();
      const LinearLs L = gyr_static_system(mm);
      if (L.y.size() <= mm.np()) break;
      const LsqResult r = solve_linear(L);
      if (!r.full_rank) break;
      gyr_floor2 = gyr_floor_estimate(mm, r.x);
    }
    // Slow drift (final pass of a session that spans temperature): K^2 by maximum likelihood.
    gyr_rw_K2 = 0;
    RwWhitener rw;
    const bool use_rw = final_pass && have_chain && temp_span;
    if (use_rw) {
      const GyrStaticModel &mm = cands.back();
      double best_ll = -std::numeric_limits<double>::infinity(), best_e = -100;
      rw_note.clear();
      double best_fs = 1;
      // K = 10^e rad/s/sqrt(s) (e = -100: no drift); fs scales the pose floor, which is
      // re-estimated jointly (the drift explains part of the pose-to-pose scatter).
      auto try_k = [&](double e, double fs) {
        const double K = e < -50 ? 0.0 : std::pow(10.0, e);
        RwWhitener w = rw_whitener(K * K, fs);
        if (w.llt.info() != Eigen::Success) return;
        const LsqResult r = solve_linear(rw_system(mm, w));
        const double ll = -0.5 * (r.chi2 + 3.0 * w.logdet);
        if (ll > best_ll) {
          best_ll = ll;
          best_e = e;
          best_fs = fs;
          gyr_rw_K2 = K * K;
          rw = std::move(w);
        }
      };
      try_k(-100, 1.0);
      // (A joint grid over the floor's scale was tried: maximum likelihood then drives the floor
      // to 0 on short sessions and the sigmas become optimistic. The floor stays as estimated.)
      for (int i = 0; i <= 8; ++i) try_k(-8.0 + 0.375 * i, 1.0);  // coarse grid
      if (best_e > -50) {
        const double c = best_e, f = best_fs;
        for (int i = -2; i <= 2; ++i)
          if (i != 0) try_k(c + 0.125 * i, f);  // fine about the best
      }
      gyr_floor2 *= best_fs;
      rw_note = "; slow bias drift K = " + fmt("%.3g rad/s/sqrt(s)", std::sqrt(gyr_rw_K2)) +
                " (maximum likelihood)";
    }
    double best_bic = std::numeric_limits<double>::infinity();
    LsqResult best;
    GyrStaticModel bm;
    std::string note;
    for (int pass = 0; pass < 2 && !std::isfinite(best_bic); ++pass) {
      for (auto m : cands) {
        m.with_g = pass == 0;
        const LinearLs L = use_rw ? rw_system(m, rw) : gyr_static_system(m);
        if (L.y.size() <= m.np()) continue;
        LsqResult r = solve_linear(L);
        if (!r.full_rank) continue;
        const double n = static_cast<double>(L.y.size());
        const double bic = n * std::log(std::max(r.chi2, 1e-300) / n) + m.np() * std::log(n);
        note += (note.empty() ? "" : ", ") + std::to_string(m.kb) + ": " + fmt("%.1f", bic);
        if (bic < best_bic) {
          best_bic = bic;
          best = r;
          bm = m;
        }
      }
    }
    if (!std::isfinite(best_bic))
      throw Error(s.source + ": the gyro bias is not observable from the static poses");
    for (int q = 0; q < 4; ++q) gyr_c[q] = Vector3d::Zero();
    for (int q = 0; q <= bm.kb; ++q) gyr_c[q] = best.x.segment<3>(3 * q);
    G.setZero();
    g_fitted = bm.with_g;
    if (bm.with_g)
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) G(i, j) = best.x[3 * (bm.kb + 1) + 3 * i + j];
    res.gyr_bias_order = bm.kb;
    cov_gs = best.cov;
    // As for the accelerometer; with the drift model the session-common offset is part of it.
    if (!use_rw || gyr_rw_K2 == 0)
      for (int i = 0; i < 3; ++i) cov_gs(i, i) += kCommonFloorFactor * gyr_floor2;
    gs_names.clear();
    for (int q = 0; q <= bm.kb; ++q)
      for (int i = 0; i < 3; ++i)
        gs_names.push_back(std::string("gyr.bias.") + kAxis[i] + ".c" + std::to_string(q));
    if (bm.with_g)
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          gs_names.push_back("gyr.g_sens." + std::to_string(i) + "." + std::to_string(j));
    if (final_pass) {
      StageStats st;
      st.name = "gyroscope static";
      st.n_residuals = static_cast<std::size_t>(best.r.size());
      st.n_params = static_cast<std::size_t>(bm.np());
      st.chi2 = best.chi2;
      st.chi2_dof = best.chi2_dof;
      st.condition = best.condition;
      st.rank = best.rank;
      st.optimiser = best.optimiser;
      if (cands.size() > 1) st.optimiser += "; temperature order by BIC {" + note + "}";
      if (use_rw) st.optimiser += rw_note;
      res.stages.push_back(st);
      if (!g_fitted)
        res.warnings.push_back(
            "gyro g-sensitivity G is not observable from these poses: held at 0 (nominal)");
    }
  }

  // ---------------------------------------------------------------- motions
  void build_motions() {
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

  // Fills the per-sample buffers with u = w_g r_g - b(dT) - G a(t) (current stage-B values).
  void fill_motion_buffers() {
    const auto &v = s.samples;
    for (auto &md : motions) {
      md.buf.resize(5 * (md.last - md.first + 1));
      for (std::size_t i = md.first; i <= md.last; ++i) {
        const Sample &x = v[i];
        const double T = temp_of(s, x, t_ref);
        const double dT = std::clamp(T, t_min, t_max) - t_ref;
        const double P[4] = {1, dT, dT * dT, dT * dT * dT};
        const Vector3d a = acc_apply(Vector3d(x.acc[0], x.acc[1], x.acc[2]) * wa, P);
        const Vector3d b = gyr_c[0] + gyr_c[1] * P[1] + gyr_c[2] * P[2] + gyr_c[3] * P[3];
        const Vector3d u = Vector3d(x.gyr[0], x.gyr[1], x.gyr[2]) * wg - b - G * a;
        double *o = &md.buf[5 * (i - md.first)];
        o[0] = u[0];
        o[1] = u[1];
        o[2] = u[2];
        o[3] = dT;
        o[4] = i < md.last ? v[i + 1].t_s - x.t_s : 0.0;
      }
    }
  }

  struct GyrMotionModel {
    int ks = 0;
    int np() const { return 9 + 3 * ks; }
  };

  // Integrates motion md with M, sc; returns the end rotation and optionally the 3 x np
  // sensitivity of the end rotation vector (start frame) to the parameters.
  Matrix3d integrate(const MotionData &md, const Matrix3d &M, const Vector3d sc[3], int ks,
                     MatrixXd *Jm) const {
    const std::size_t n = md.last - md.first + 1;
    Quat q;
    if (Jm) Jm->setZero(3, 9 + 3 * ks);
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
          for (int j = 0; j < 3; ++j) Jm->col(3 * k + j) += rk * (S[k] * u[j]);
          double p = 1;
          for (int qq = 1; qq <= ks; ++qq) {
            p *= dT;
            Jm->col(9 + 3 * (qq - 1) + k) += rk * (p * vv[k]);
          }
        }
      }
      if (i + 1 == n) break;
      rate(i + 1, w1, &u, &S, &vv);
      for (int k = 0; k < 3; ++k) wm[k] = 0.5 * (w0[k] + w1[k]);
      rk4_step(q, w0, wm, w1, h);
      for (int k = 0; k < 3; ++k) w0[k] = w1[k];
    }
    return quat_to_matrix(q);
  }

  static Eigen::Matrix<double, 3, 2> tangent_basis(const Vector3d &n) {
    Vector3d a = std::abs(n[0]) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY();
    Vector3d e1 = (a - n * n.dot(a)).normalized();
    Vector3d e2 = n.cross(e1);
    Eigen::Matrix<double, 3, 2> B;
    B.col(0) = e1;
    B.col(1) = e2;
    return B;
  }

  std::vector<int> used_motions() const {
    std::vector<int> u;
    for (std::size_t k = 0; k < motions.size(); ++k)
      if (!motions[k].saturated) u.push_back(static_cast<int>(k));
    return u;
  }

  LsqProblem gyr_motion_problem(const GyrMotionModel &m, const std::vector<int> &use) const {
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
        const Vector3d g0 = ints[static_cast<std::size_t>(md.from)].a.normalized();
        const Vector3d g1 = ints[static_cast<std::size_t>(md.to)].a.normalized();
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

  void motion_sigmas() {
    const double W = kEarthRate_rad_s;
    const double sh2 = opt.has_lat ? 0.5 * W * W * lat_c * lat_c : W * W / 3.0;
    double sb2 = 0;  // gyro bias uncertainty (mean over axes)
    for (int i = 0; i < 3 && i < cov_gs.rows(); ++i) sb2 += cov_gs(i, i) / 3.0;
    for (auto &md : motions) {
      const double n0 = ints[static_cast<std::size_t>(md.from)].n;
      const double n1 = ints[static_cast<std::size_t>(md.to)].n;
      const double v = var_g * det.dt_s * md.duration + var_a / (g * g) * (1.0 / n0 + 1.0 / n1) +
                       (sh2 + sb2) * md.duration * md.duration;
      md.sigma = std::sqrt(v);
    }
  }

  // Gyro weight from the motions when the counts' weight is unknown: the scalar k that best
  // matches the gravity directions with M = k I (log grid, then golden section).
  double estimate_gyro_weight() {
    const std::vector<int> use = used_motions();
    if (use.size() < 3)
      throw Error(s.source +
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

  void fit_gyr_motion() {
    progress(0.6, "gyroscope misalignment and scale (motions)");
    const std::vector<int> use = used_motions();
    const std::size_t n_sat = motions.size() - use.size();
    if (n_sat > 0)
      res.warnings.push_back(std::to_string(n_sat) + " of " + std::to_string(motions.size()) +
                             " motions excluded: the gyro saturated (rotation beyond the rate "
                             "range)");
    std::vector<GyrMotionModel> cands;
    const int kmax = temp_span ? 2 : 0;
    for (int k = 0; k <= kmax; ++k)
      if (opt.temp_order < 0 || k == std::min(opt.temp_order, 2)) cands.push_back({k});
    if (cands.empty()) cands.push_back({0});
    if (2 * use.size() <= 9) {
      if (n_sat > 0)
        throw Error(s.source + ": rotations beyond the gyro's rate range (saturation) in " +
                    std::to_string(n_sat) + " of " + std::to_string(motions.size()) +
                    " motions; too few usable motions remain for M_g (need 5)");
      throw Error(s.source + ": too few motions between poses for the gyro (" +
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
      note += (note.empty() ? "" : ", ") + std::to_string(m.ks) + ": " + fmt("%.1f", bic);
      if (bic < best_bic) {
        best_bic = bic;
        best = r;
        bm = m;
      }
    }
    if (!std::isfinite(best_bic))
      throw Error(s.source +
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
  }

  // Attitude of every pose relative to the first pose of its chain segment, from the motions
  // integrated with the fitted gyro (rests add no rotation relative to the Earth). A saturated
  // motion breaks the chain: a new segment (with its own Earth-rate unknowns) starts after it.
  void build_chain() {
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

  // ---------------------------------------------------------------- residuals and output
  void residuals() {
    const std::vector<int> use = used_motions();
    Vector3d zero[3] = {Vector3d::Zero(), Vector3d::Zero(), Vector3d::Zero()};
    // "before": nominal weights only: rate = w_g r_g, gravity = w_a r_a.
    std::vector<MotionData> raw = motions;
    for (auto &md : raw)
      for (std::size_t i = md.first; i <= md.last; ++i) {
        double *o = &md.buf[5 * (i - md.first)];
        for (int k = 0; k < 3; ++k) o[k] = s.samples[i].gyr[k] * wg;
      }
    for (std::size_t k = 0; k < ints.size(); ++k) {
      Pose p;
      p.first = ints[k].first;
      p.last = ints[k].last;
      p.t_start_s = s.samples[p.first].t_s;
      p.t_end_s = s.samples[p.last - 1].t_s;
      p.temp_degc = ints[k].temp;
      p.g_err_before_mps2 = ints[k].xa.norm() - g;
      p.g_err_after_mps2 = ints[k].a.norm() - g;
      res.poses.push_back(p);
    }
    for (std::size_t k = 0; k < motions.size(); ++k) {
      const MotionData &md = motions[k];
      MotionResidual mr;
      mr.from_pose = md.from;
      mr.to_pose = md.to;
      mr.duration_s = md.duration;
      mr.used = !md.saturated;
      const Matrix3d R1 = integrate(raw[k], Matrix3d::Identity(), zero, 0, nullptr);
      mr.dir_err_before_deg = angle_deg(R1.transpose() * ints[static_cast<std::size_t>(md.from)].xa,
                                        ints[static_cast<std::size_t>(md.to)].xa);
      const Matrix3d R2 = integrate(md, Mg, gyr_s, 2, nullptr);
      mr.dir_err_after_deg = angle_deg(R2.transpose() * ints[static_cast<std::size_t>(md.from)].a,
                                       ints[static_cast<std::size_t>(md.to)].a);
      res.motions.push_back(mr);
    }
    (void)use;
  }

  void fill_params() {
    sc_params_t &p = res.params;
    sc_params_identity(&p, wa, wg);
    p.t_ref_degc = t_ref;
    p.t_min_degc = t_min;
    p.t_max_degc = t_max;
    for (int i = 0; i < 3; ++i) {
      for (int q = 0; q < 4; ++q) {
        p.acc.bias[i][q] = acc_c[q][i];
        p.gyr.bias[i][q] = gyr_c[q][i];
      }
      for (int q = 0; q < 2; ++q) {
        p.acc.scale_tc[i][q] = acc_s[q + 1][i];
        p.gyr.scale_tc[i][q] = gyr_s[q + 1][i];
      }
      for (int j = 0; j < 3; ++j) {
        p.acc.m[i][j] = Ma(i, j);
        p.gyr.m[i][j] = Mg(i, j);
        p.g_sens_rad_s_per_mps2[i][j] = G(i, j);
      }
    }
    // Entries: every parameter of the model, fitted or held.
    auto add = [&](const std::string &name, const std::string &unit, double *slot) {
      ParamEntry e;
      e.name = name;
      e.unit = unit;
      e.slot = slot;
      e.value = *slot;
      res.entries.push_back(e);
    };
    const char *pw[4] = {"", "/degC", "/degC^2", "/degC^3"};
    // One triad's entries: bias c0..c3, M, scale terms s1, s2.
    auto add_triad = [&](const std::string &name, const std::string &unit, sc_triad_params_t &t) {
      for (int i = 0; i < 3; ++i)
        for (int q = 0; q < 4; ++q)
          add(name + ".bias." + kAxis[i] + ".c" + std::to_string(q), unit + pw[q], &t.bias[i][q]);
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          add(name + ".m." + std::to_string(i) + "." + std::to_string(j), "1", &t.m[i][j]);
      for (int i = 0; i < 3; ++i)
        for (int q = 0; q < 2; ++q)
          add(name + ".scale_tc." + kAxis[i] + ".s" + std::to_string(q + 1),
              std::string("1") + pw[q + 1], &t.scale_tc[i][q]);
    };
    add_triad("acc", "m/s^2", p.acc);
    add_triad("gyr", "rad/s", p.gyr);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        add("gyr.g_sens." + std::to_string(i) + "." + std::to_string(j), "(rad/s)/(m/s^2)",
            &p.g_sens_rad_s_per_mps2[i][j]);
    auto mark = [&](const std::vector<std::string> &names, const MatrixXd &cov) {
      for (std::size_t k = 0; k < names.size(); ++k)
        for (auto &e : res.entries)
          if (e.name == names[k]) {
            e.fitted = true;
            e.sigma = std::sqrt(cov(static_cast<int>(k), static_cast<int>(k)));
          }
    };
    mark(acc_names, cov_acc);
    mark(gs_names, cov_gs);
    mark(gm_names, cov_gm);
    // Held terms: say so, per group.
    auto held = [&](const std::string &prefix, const std::string &what, const std::string &why) {
      std::size_t n = 0;
      for (const auto &e : res.entries)
        if (!e.fitted && e.name.rfind(prefix, 0) == 0) ++n;
      if (n > 0)
        res.warnings.push_back(what + ": " + std::to_string(n) + " terms held at 0 (nominal), " +
                               why);
    };
    const std::string why_t =
        temp_span ? "not supported by the data (order chosen by BIC)"
                  : "the session does not span temperature (" +
                        fmt("%.2f degC", res.session_t_max_degc - res.session_t_min_degc) + ")";
    held("acc.bias", "accelerometer bias temperature terms", why_t);
    held("acc.scale_tc", "accelerometer scale temperature terms", why_t);
    held("gyr.bias", "gyro bias temperature terms", why_t);
    held("gyr.scale_tc", "gyro scale temperature terms", why_t);
    for (auto &e : res.entries) e.value = *e.slot;
    if (!s.has_temp)
      res.warnings.push_back(
          "the session has no temperature column: the calibration is valid at "
          "one temperature, taken as T_ref = 25 degC; range " +
          fmt2("%.2f..%.2f degC", t_min, t_max));
    set_serial(res.params, opt.serial);
  }

  void run() {
    setup();
    build_statics();
    finish_intervals();
    check_poses();
    fit_acc();
    finish_intervals();
    build_motions();
    if (wg == 0) {
      // Unknown gyro count weight: bias and G in counts first, then the weight from motions.
      wg = 1.0;
      apply_gyro_weight();
      fit_gyr_static(false);
      fill_motion_buffers();
      const double k = estimate_gyro_weight();
      for (auto &c : chunks) c.xg *= k;
      wg = k;
      res.warnings.push_back(
          "gyro count weight not given (--gyr-lsb): estimated from the motions "
          "as " +
          fmt("%.6g rad/s per count", wg) + "; M_g is relative to it");
      var_g = 0;
      for (int i = 0; i < 3; ++i) {
        res.gyr_noise_rad_s[i] = std::sqrt(det.gyr_var[i]) * wg;
        var_g += det.gyr_var[i] * wg * wg / 3.0;
      }
    } else {
      apply_gyro_weight();
    }
    finish_intervals();
    fit_gyr_static(false);
    fill_motion_buffers();
    motion_sigmas();
    fit_gyr_motion();
    // Second static pass with the fitted M_g and the Earth rate carried along the poses.
    build_chain();
    fit_gyr_static(true);
    fill_motion_buffers();
    progress(0.9, "residuals");
    residuals();
    fill_params();
    progress(1.0, "done");
  }
};

}  // namespace

FitResult fit_session(const Session &s, const FitOptions &opt) {
  Engine e(s, opt);
  e.run();
  FitResult r = std::move(e.res);
  for (auto &en : r.entries) en.slot = nullptr;
  return r;
}

}  // namespace sc::fit
