// strapcal host — fit: the gyro bias's slow drift as a covariance, and its whitening
// (docs/fit.md §3 "Slow drift").
//
// Per axis, the static chunks' residuals (one per chunk, in time order) have covariance
//   Sigma = diag(w_c) + s_f f^2 [c, c' in the same interval] + D(t_c, t_c')
// w_c the chunk's white-noise variance, f^2 the pose floor (scaled by s_f), and the drift D as
// the Allan variance describes a MEMS gyro's slow noise:
//   bias instability (flicker): Gauss-Markov components of equal variance v_c with correlation
//     times half a decade apart, from kDriftTauMin_s up to the session's length,
//     D_B = v_c sum_k exp(-|t - t'| / tau_k);
//   rate random walk from the session start: D_K = K^2 min(t, t').
// The whitening L^-1 (Sigma = L L^T) is computed as the Kalman filter of the states (each
// component, the random walk, the interval's floor offset): its normalised innovations are
// exactly L^-1 x, at O(n) per column instead of an O(n^3) Cholesky. The gains do not depend on
// the data.
#ifndef SC_HOST_FIT_DRIFT_HPP
#define SC_HOST_FIT_DRIFT_HPP

#include <Eigen/Dense>
#include <functional>
#include <string>
#include <vector>

namespace sc::fit::detail {

// The shortest component: a chunk's length (detect.hpp kChunkS); faster ones average out within
// a chunk and are part of its white noise and of the pose floor.
constexpr double kDriftTauMin_s = 3.1622776601683795;

struct DriftModel {
  double K2 = 0;           // rate random walk, (rad/s)^2 / s
  double comp_var = 0;     // v_c: variance of each bias-instability component, (rad/s)^2
  double floor_scale = 1;  // s_f: the share of the pose floor f^2 the drift leaves
};

// The chunks the covariance is over: mid-times (from the session start, non-decreasing), the
// interval each belongs to (equal for consecutive chunks of one interval), white variances.
struct DriftChunks {
  std::vector<double> t_s;
  std::vector<int> interval;
  std::vector<double> white_var;
  double floor_var = 0;  // f^2
};

// The components' correlation times for a session of this length: kDriftTauMin_s, then half a
// decade apart while below it (at least one).
std::vector<double> drift_taus(double session_s);

struct DriftWhitener {
  DriftModel model;
  std::vector<double> taus;
  int ns = 0;                  // states: components, random walk, floor offset
  std::vector<double> phi;     // per chunk x state: transition (chunk-major)
  std::vector<double> gain;    // per chunk x state: Kalman gain
  std::vector<double> inv_sd;  // per chunk: 1 / sqrt(innovation variance)
  std::vector<char> reset;     // per chunk: first of its interval (floor redrawn)
  double logdet = 0;           // log det Sigma
  bool ok = false;             // false: times not in order, or a variance not positive
  // X: one row per chunk; returns L^-1 X.
  Eigen::MatrixXd whiten(const Eigen::MatrixXd &X) const;
};

DriftWhitener drift_whitener(const DriftChunks &c, const DriftModel &m);
// The dense Sigma (for the tests and the sandwich covariance).
Eigen::MatrixXd drift_covariance(const DriftChunks &c, const DriftModel &m);

// The restricted log-likelihood (up to a constant) of a whitened linear system A x ~ y whose
// covariance had log det logdet_sigma: the fixed effects' information log det(A^T A) counted, so
// the variance components are not pulled to zero by the parameters the fit takes from the same
// residuals (the bias of plain maximum likelihood on short sessions). -inf when A is rank
// deficient.
double reml_loglik(const Eigen::MatrixXd &A, const Eigen::VectorXd &y, double logdet_sigma);

// The drift maximising loglik (no drift is one of the candidates): coordinate-wise over the grids
// of K (10^-8 .. 10^-4 u/sqrt(s)), the components' sigma (10^-7 .. 10^-3.5 u) and the floor's
// share (1 .. 0), twice, then K and the sigma refined by 1/8 decade. decade_shift moves both
// magnitude grids (0 for a gyro in rad/s, 1 for an accelerometer in m/s^2). Never fails: the
// no-drift model when nothing else whitens.
// "random walk K = .. u/sqrt(s), bias-instability components .. u each, pose floor x.." or
// "none, pose floor x..".
std::string drift_text(const DriftModel &d, const char *unit);

DriftWhitener drift_search(const DriftChunks &c, double decade_shift,
                           const std::function<double(const DriftWhitener &)> &loglik);

}  // namespace sc::fit::detail

#endif
