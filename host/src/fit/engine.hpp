// strapcal host — the fit engine's internal state, shared by its stage units (not an API: use
// fit/fit.hpp). One Engine per fit: setup and static statistics (engine_setup.cpp), the
// accelerometer stage (stage_acc.cpp), the gyro static stage (stage_gyr_static.cpp), the gyro
// motion stage and the attitude chain (stage_gyr_motion.cpp), residuals, parameters and the
// order of the stages (fit.cpp). Method and derivations: docs/fit.md.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "io/constants.hpp"
#include "fit/context.hpp"
#include "fit/detect.hpp"
#include "fit/drift.hpp"
#include "fit/fit.hpp"
#include "fit/lsq.hpp"
#include "fit/motion.hpp"
#include "fit/priors.hpp"
#include "fit/temp_support.hpp"
#include "io/error.hpp"
#include "io/printf.hpp"

namespace sc::fit::detail {

using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

constexpr const char *kAxis[3] = {"x", "y", "z"};
constexpr double kMinTempSpanDegc = 2.0;  // temperature terms need at least this span
// A stage whose chi2/dof exceeds this is a failure, not a result: the model does not describe
// the data (refit simpler, or refuse). Honest stages sit near 1 (the pose floors absorb the
// bias instability); real sessions reach a few.
constexpr double kChi2FailFactor = 30.0;
// Variance of the session-common bias offset, in units of the pose-to-pose floor f^2. For a
// flicker-type bias instability the offset of a session-long average from the long-term mean
// has no finite "true" value (it grows with the logarithm of the time span); 2 f^2 is our
// convention: the Allan variance is half the mean square difference of two averages, so an
// offset between the session and the long-term mean is taken as a difference of two
// averages, 2 sigma_A^2 ~ 2 f^2. Checked against the simulator's Gauss-Markov bank
// (tests/unit/test_fit.cpp, recovery tests).
constexpr double kCommonFloorFactor = 2.0;
// A rest's end attitudes (MotionData::phi_*) are integrated over at most this much of the rest
// at that end (stage_gyr_motion.cpp, rest_end_attitude).
constexpr double kRestAttitudeWindow_s = 10.0;
// Rests within this of one another's temperature share a pose-level accelerometer floor
// (Engine::acc_pose_floor2).
constexpr double kPoseFloorBand_degc = 5.0;
// The Allan deviation floor of a flicker bias instability B (IEEE Std 952): 0.664 B.
constexpr double kAllanFloorPerB = 0.664;

// A static chunk: sufficient statistics of <= kChunkS of one static interval.
struct Chunk {
  std::size_t first = 0, last = 0;
  int interval = 0;
  double n = 0;
  // Mean nominal (weighted) readings. xg is the Welch-windowed mean of the gyro (weights
  // (i+1)(n-i)): the slope of the integrated rate, so a hand's tremor (a bounded angle) barely
  // moves it, while the rectangular mean carries (theta_end - theta_begin) / T in full. ng is its
  // effective sample count (var = var_g / ng, ng = 5/6 n for large n).
  Vector3d xa = Vector3d::Zero(), xg = Vector3d::Zero();
  double ng = 0;
  double P[4] = {1, 0, 0, 0};  // mean dT^k
  double temp = 0;
  Vector3d a = Vector3d::Zero();  // compensated acceleration (after the accelerometer stage)
};

struct StaticInt {
  std::size_t first = 0, last = 0;
  int c_begin = 0, c_end = 0;  // chunk range
  double n = 0;
  double ng = 0;  // effective sample count of xg (see Chunk)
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
  // Attitude at the motion's ends relative to the mean attitude of the adjacent rests (small
  // rotation vectors, body axes, from the rests' own gyro samples): a hand's tremor keeps the
  // sensor moving during a rest, so the attitude at a rest's last sample is not the one its
  // mean gravity direction belongs to. phi_from: rest `from`, at sample `first`; phi_to: rest
  // `to`, at sample `last`. Gravity in body axes at that instant: g - phi x g.
  Vector3d phi_from = Vector3d::Zero(), phi_to = Vector3d::Zero();
  double sigma = 1;  // of one tangent component of the direction residual (rad)
};

inline double temp_of(const Session &s, const Sample &x, double t_ref) {
  return s.has_temp ? x.temp_degc : t_ref;
}

// Parameter packing of the accelerometer stage: c0 (3), M lower (6, kLower order), c1..cKb
// (3 each), s1..sKs (3 each).

struct Engine {
  const Session &s;
  const FitOptions &opt;
  FitResult res;
  FitContext ctx;  // gravity, latitude, temperatures, given weights (setup)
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
  Vector3d acc_k2 = Vector3d::Zero();  // K2 per axis, 1/(m/s^2) (0 when not fitted)
  Vector3d gyr_c[4];
  Matrix3d G = Matrix3d::Zero();
  Matrix3d Mg = Matrix3d::Identity();
  Vector3d gyr_s[3];
  bool g_fitted = false;
  Eigen::Matrix<double, 3, 6> G2 = Eigen::Matrix<double, 3, 6>::Zero();  // row = gyro axis
  bool g2_fitted = false;
  std::string g2_why;  // why G2 is held (set by the final static pass)
  // G2 q(a), q = (ax^2, ay^2, az^2, ax ay, ax az, ay az) (sc/params.h).
  static Eigen::Matrix<double, 6, 1> g2_products(const Vector3d &a) {
    Eigen::Matrix<double, 6, 1> q;
    q << a[0] * a[0], a[1] * a[1], a[2] * a[2], a[0] * a[1], a[0] * a[2], a[1] * a[2];
    return q;
  }
  Vector3d g2_term(const Vector3d &a) const { return G2 * g2_products(a); }
  std::string g2_note;  // the G2 decision, for the stage's summary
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
  void setup();
  // setup's steps (engine_setup.cpp): rests that cannot be poses, T_ref and the calibrated
  // range (from ctx), the count weights.
  void drop_saturated_rests();
  void trim_overload_rests();
  void setup_temperature();
  void setup_weights();

  void build_statics();

  void apply_gyro_weight();

  void finish_intervals();

  // ---------------------------------------------------------------- pose diversity
  void check_poses();
  void check_outliers() const;
  // Gravity direction of a mean accelerometer vector (nominal weights applied) with the
  // detector's coarse ellipsoid removed, so that a large offset (raw counts) does not bend it.
  Vector3d pose_direction(const Vector3d &xa) const {
    return det.ellipsoid.ok ? det.ellipsoid.direction(xa / wa) : xa.normalized();
  }

  // ---------------------------------------------------------------- accelerometer stage
  // k2: the accelerometer's second-order nonlinearity K2 per axis (3 more, after s1..sKs).
  struct AccModel {
    int kb = 0, ks = 0;
    bool k2 = false;
    int np() const { return 9 + 3 * kb + 3 * ks + (k2 ? 3 : 0); }
    int k2_col() const { return 9 + 3 * kb + 3 * ks; }
  };

  void acc_unpack(const AccModel &m, const VectorXd &x, Vector3d c[4], Matrix3d &M, Vector3d sc[3],
                  Vector3d *k2 = nullptr) const;
  // K2 observability (stage_acc_k2.cpp): whether the poses determine K2 (a warning when not).
  bool acc_k2_observable();
  // Whether an observable K2 pays at the chosen temperature order (stage_acc_k2.cpp): the
  // held-out score of the model with K2 against the same model without it, over folds of about
  // two rests. keep false: *without is the fit without K2 (its 4-fold score in cv_without4).
  struct AccCand {
    AccModel m;
    LsqResult r;
    double cv = 0;
    bool ok = false;
    std::string why;
  };
  // fit_acc's steps (stage_acc.cpp).
  void acc_temp_support(bool forced);
  void acc_floor_from_richest();
  AccCand acc_fit_candidate(const AccModel &m, const std::vector<int> &fold, int folds);
  std::string acc_decide_k2(AccCand &bc, const std::vector<int> &fold, int folds);
  void acc_guard_uncalibrated(double cv, const std::vector<int> &fold);
  struct K2Verdict {
    bool keep = true;
    double cv_with = 0, cv_without = 0, cv_without4 = 0;
    int folds = 0;
    LsqResult without;
  };
  K2Verdict acc_k2_pays(const AccModel &with, const VectorXd &x_with, const std::vector<int> &fold4,
                        int folds4);
  MatrixXd acc_omitted_cov(const AccModel &m, const VectorXd &x) const;
  bool k2_on = false;

  // keep: per chunk, 0 = held out (its residual and Jacobian row are zero).
  LsqProblem acc_problem(const AccModel &m, const std::vector<unsigned char> *keep = nullptr) const;
  static std::vector<std::string> acc_names_for(const AccModel &m);
  double acc_heldout(const AccModel *m, const VectorXd *x, const std::vector<int> &fold, int f,
                     int *n) const;
  std::vector<int> interval_folds(int K) const;
  double acc_cv(const AccModel &m, const VectorXd &x_full, const std::vector<int> &fold, int K);
  TempSupport tsup;
  int temp_cap = 0;  // highest temperature order the poses support (temp_support.hpp)
  struct Validation {
    double acc_heldout_score = 0, acc_uncal_score = 0;
    double motion_heldout_deg = 0, motion_uncal_deg = 0;
    double rest_heldout = 0, rest_uncal = 0;
  } validation;

  // Pose-level noise floor of the accelerometer (variance-component estimate): the bias
  // instability and random walk make every pose's mean differ from the model by more than the
  // white noise says, the same for all chunks of the pose. From the raw residuals e_k of a fit,
  // per interval the weighted mean e_i and its white variance v_i:
  //   f^2 = max(0, (sum e_i^2 * n / (n - p) - sum v_i) / n)        (n intervals, p parameters)
  double acc_floor_estimate(const AccModel &m, const VectorXd &x);

  VectorXd acc_x0(const AccModel &m) const;

  void fit_acc();
  // A stage's chi2/dof above kChi2FailFactor: a refusal (naming `what`), a warning with --force,
  // or, when the user gave --temp-order (the model was asked for), a warning naming the misfit:
  // the result is installed with its sigmas scaled by sqrt(chi2/dof) (docs/fit.md, "Checks").
  void stage_misfit(const std::string &what, double chi2_dof);

  Vector3d acc_apply(const Vector3d &xa, const double P[4]) const;

  // ---------------------------------------------------------------- gyro static stage
  // Mean rate at every static chunk: xg = b(dT) + G a + C^-1 w_earth + noise, C = diag(S) M_g.
  // w_earth = W sin(lat) n_up + (horizontal part, unknown heading). The horizontal part is the
  // same for all chunks of one interval: it enters as correlated noise with covariance
  // (W cos lat)^2 / 2 (I - n n^T) shared by the interval's chunks (GLS with the interval's full
  // covariance, whitened by its Cholesky factor). Without a latitude the whole Earth rate is
  // such noise, W^2/3 I.
  // with_g2: the quadratic g-sensitivity G2 after G (stage_gyr_g2.cpp): 15 columns in the
  // system (per gyro axis the trace-free part: ax^2 - az^2, ay^2 - az^2, ax ay, ax az, ay az),
  // 18 in a result expanded to the 6 products of sc/params.h (g2_expanded).
  struct GyrStaticModel {
    int kb = 0;
    bool with_g = true;
    bool with_g2 = false;
    bool g2_expanded = false;
    int np() const {
      return 3 * (kb + 1) + (with_g ? 9 : 0) + (with_g2 ? (g2_expanded ? 18 : 15) : 0);
    }
    int g2_col() const { return 3 * (kb + 1) + (with_g ? 9 : 0); }
  };

  struct LinearLs {
    MatrixXd A;
    VectorXd y;
  };

  // Earth-rate unknowns: per chain segment 2 (the horizontal part in the tangent plane of the
  // segment's first pose); without a latitude one more for the whole session, the vertical
  // rate v = W sin(lat), bounded by the Earth rate (a prior row, see append_lat_prior).
  int earth_cols() const { return have_chain ? 2 * n_seg + (opt.has_lat ? 0 : 1) : 0; }
  int lat_col(const GyrStaticModel &m) const { return m.np() + 2 * n_seg; }

  // Without a latitude the vertical Earth rate v is confounded with the isotropic part of G
  // (k I adds k g along the vertical at every pose, exactly as v does): only v + k g is seen.
  // Physics bounds v to [-W, W]; as a prior uniform on that interval (variance W^2 / 3) it makes
  // k observable to within W / g, instead of letting k absorb any vertical rate (docs/fit.md).
  void append_lat_prior(const GyrStaticModel &m, LinearLs &L) const;

  LinearLs gyr_static_system(const GyrStaticModel &m, bool raw = false) const;

  // Slow bias noise across the whole session (thermal sessions): the gyro bias random walk and
  // the slowest bias-instability components drift over an hour like a temperature trend. Model
  // (stage_gyr_drift.cpp, docs/fit.md §3): per axis, the chunk residuals have covariance
  //   Sigma = diag(var_g / N_c) + s_f f^2 [same interval] + D(t_c, t_c')
  // (white, pose floor scaled by s_f, drift), the same for the three axes; fit/drift.hpp has the
  // drift (bias-instability components and random walk) and the whitening. K, the components'
  // sigma and s_f by restricted maximum likelihood.
  using DriftModel = detail::DriftModel;
  using RwWhitener = detail::DriftWhitener;

  RwWhitener rw_whitener(const DriftModel &d) const;

  LinearLs rw_system(const GyrStaticModel &m, const RwWhitener &w) const;
  LinearLs rw_system(const LinearLs &raw, const GyrStaticModel &m, const RwWhitener &w) const;
  DriftChunks drift_chunks() const;
  RwWhitener drift_by_reml(const GyrStaticModel &mm) const;
  // Chooses gyr_drift for the model mm (sets rw_note), returns its whitener.
  RwWhitener gyr_choose_drift(const GyrStaticModel &mm);
  // The covariance of the fit with bm under the drift judged with the cubic (when orders are
  // held: stage_gyr_drift.cpp); false when the cubic is not determined.
  bool gyr_sandwich_cov(const GyrStaticModel &bm, const LsqResult &best, const RwWhitener &w,
                        MatrixXd *cov);
  DriftModel sandwich_drift;  // the drift the sigmas are under (gyr_drift without the sandwich)
  // The gyro bias orders the plateaus cannot support (above temp_cap), absorbed into the fitted
  // terms, as acc_omitted_cov: their typical size as covariance of the bias and G columns.
  MatrixXd gyr_omitted_cov(const GyrStaticModel &m, bool use_rw, const RwWhitener &w) const;

  DriftModel gyr_drift;
  std::string rw_note;
  double g_sigma_unsupported = 0;  // > 0: G was fitted but not determined (held at 0)

  LsqResult solve_linear(const LinearLs &L) const;

  // Pose-level floor of the gyro (as acc_floor_estimate): per interval the N-weighted mean raw
  // residual e_i (3-vector); E|e_i|^2 = 3 var_g / N_i + tr(H_i) + 3 f^2.
  double gyr_floor_estimate(const GyrStaticModel &m, const VectorXd &x) const;

  // G2 by BIC against the chosen static model (stage_gyr_g2.cpp): *out_m, *out_r replaced by
  // the model with G2 when the data supports it; g2_why / g2_note say what was decided.
  void gyr_try_g2(const GyrStaticModel &bm, const LsqResult &best, bool use_rw,
                  const RwWhitener &rw, GyrStaticModel *out_m, LsqResult *out_r);

  void fit_gyr_static(bool final_pass);

  // ---------------------------------------------------------------- motions
  void build_motions();

  // Fills the per-sample buffers with u = w_g r_g - b(dT) - G a(t) (current stage-B values).
  void fill_motion_buffers();
  Vector3d rate_less_bias(const Sample &x, double *dT_out) const;
  Vector3d rest_end_attitude(const StaticInt &si, bool at_end) const;

  struct GyrMotionModel {
    int ks = 0;
    int np() const { return 9 + 3 * ks; }
  };

  // Integrates motion md with M, sc; returns the end rotation and optionally the 3 x np
  // sensitivity of the end rotation vector (start frame) to the parameters.
  Matrix3d integrate(const MotionData &md, const Matrix3d &M, const Vector3d sc[3], int ks,
                     MatrixXd *Jm) const;

  static Eigen::Matrix<double, 3, 2> tangent_basis(const Vector3d &n);
  // Gravity directions of a motion's two ends, at the rests' end attitudes (the rests' mean
  // directions turned by M phi_from / M phi_to: what a hand's tremor moved at the rests' ends).
  void end_directions(const MotionData &md, const Matrix3d &M, Vector3d &g0, Vector3d &g1) const;

  std::vector<int> used_motions() const;

  LsqProblem gyr_motion_problem(const GyrMotionModel &m, const std::vector<int> &use) const;

  // What the accelerometer model leaves at each rest beyond the noise: the variance of the
  // rests' |a| - g within kPoseFloorBand_degc of its temperature, less their noise, with the
  // fitted parameters' share (n / (n - p)) put back. Per rest, so a temperature order the poses
  // cannot support shows at the plateaus it misses and not at the others.
  std::vector<double> acc_pose_floor2() const;
  void motion_sigmas();

  // Gyro weight from the motions when the counts' weight is unknown: the scalar k that best
  // matches the gravity directions with M = k I (log grid, then golden section).
  double estimate_gyro_weight();

  void fit_gyr_motion();
  void validate_motions(const GyrMotionModel &m, const VectorXd &x_full,
                        const std::vector<int> &use);

  // Attitude of every pose relative to the first pose of its chain segment, from the motions
  // integrated with the fitted gyro (rests add no rotation relative to the Earth). A saturated
  // motion breaks the chain: a new segment (with its own Earth-rate unknowns) starts after it.
  void build_chain();

  // ---------------------------------------------------------------- residuals and output
  // Mean compensated rate of a pose with the final model (chunk means; exact for the linear
  // terms): w = S(dT) .* (M_g (x_g - b(dT) - G a)).
  Vector3d rest_rate(const StaticInt &si) const;

  void residuals();

  // The bias measured in each 1 degC bin of the rests, for the report (temp_points.cpp).
  void temperature_points();

  void fill_params();

  void run();
};

}  // namespace sc::fit::detail
