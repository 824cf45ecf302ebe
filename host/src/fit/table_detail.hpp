// strapcal host — the rate-table fit's internals, shared by its units (not an API: use
// fit/table.hpp): the logged windows (table_windows.cpp) and the estimator that the covariance
// differentiates (table_estimate.cpp). Method: docs/fit.md, "Rate-table method".
#pragma once

#include <Eigen/Dense>
#include <cstddef>
#include <vector>

#include "io/constants.hpp"
#include "fit/table.hpp"
#include "io/session.hpp"

namespace sc::fit::table_detail {

using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

// One logged rest or spin window (samples [first, last)) and its means (nominal weights).
struct Win {
  std::size_t first = 0, last = 0;
  int mount = 0;
  double rate_rad_s = 0;  // commanded
  double n = 0;
  double turns = 0;
  Vector3d xa = Vector3d::Zero(), xg = Vector3d::Zero();
};

// The estimator's inputs: the quantities with noise, varied for the covariance.
struct Inputs {
  std::vector<Vector3d> xa;     // per mounting: mean acc of its rests
  std::vector<Vector3d> y;      // per spin: mean gyro
  std::vector<Vector3d> delta;  // per mounting: gyro offset (bias drift between mountings), 0
  Vector3d common = Vector3d::Zero();  // the session's common gyro offset (see the fit), 0
  double eps = 0;                      // table rate error (true = commanded (1 + eps)), 0
  double omega_obs = 0;                // Earth rate along the table axis: prior observation
};

// Fixed weights and structure.
struct Model {
  int n_mount = 0;
  std::vector<Vector3d> u;      // declared axis (fixture axis up) per mounting
  std::vector<int> spin_mount;  // per spin
  std::vector<double> spin_rate;
  std::vector<double> w_acc;  // per mounting, 1 / variance of one component of xa
  std::vector<double> w_y;    // per spin
  std::vector<double> w_d;    // per mounting, step 1b (one component of d_k)
  std::vector<double> w_c;    // per mounting, step 2
  double g = kStandardGravity_mps2;
  bool omega_known = false;
  double omega = 0;    // known value
  double w_omega = 0;  // prior weight when not known
  bool fit_g = true;
};

struct Output {
  Matrix3d L = Matrix3d::Identity(), Mg = Matrix3d::Identity(), G = Matrix3d::Zero();
  Vector3d ba = Vector3d::Zero(), bg = Vector3d::Zero();
  double omega = 0;
  std::vector<Vector3d> n;           // table axis in body, per mounting
  std::vector<Vector3d> d, c;        // step 1a per mounting: rate vector, offset
  std::vector<double> var_d, var_c;  // their variances (one component) at the weights
  VectorXd r_acc, r_y, r_d, r_c;     // whitened residuals of the solves
  int p_acc = 12, p_y = 0, p_c = 0;
  double cond_acc = 0, cond_y = 0, cond_c = 0;
};

// The logged rests and spins of a session (table.hpp, "segments"): mountings are numbered in
// the order their declared axis first appears (axes). Means are in input units (the weights
// are applied by the caller). skipped_short: spins shorter than one turn after settling.
struct Windows {
  std::vector<Vector3d> axes;
  std::vector<Win> rests, spins;
  int skipped_short = 0;
};
Windows table_windows(const Session &s);

// The estimator: accelerometer six-position, table axes, gyro matrix, gyro bias and G. Throws
// sc::Error (NotObservable) when a step is rank-deficient. with_stats: also the step-1 offset
// covariance and the conditions.
Output estimate(const Inputs &in, const Model &m, bool with_stats);
// The fitted terms in a fixed order: L lower (6), b_a (3), M_g (9), b_g (3), G (9).
VectorXd pack(const Output &o);
// Floor f^2 added to every residual's white variance so that chi2 equals dof (0 when the white
// noise explains the residuals). r: residuals in physical units, v: their white variances.
double floor_for(const std::vector<double> &r, const std::vector<double> &v, int dof);

}  // namespace sc::fit::table_detail
