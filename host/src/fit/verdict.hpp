// strapcal host — the session verdict: from the rests and motions seen so far, which model terms
// are determined, their predicted 1-sigma, the 26 cube directions captured, the direction to
// capture next and whether the session meets its target. One implementation for the live view
// of `strapcal record --guide` and for `strapcal inspect` (docs/inspect.md, "Verdict").
//
// Predicted sigmas: the Fisher information of the linearised model over the rests, with white
// noise only (the rests' per-sample noise from the detector; bias instability and hand tremor are
// not counted, so these are lower bounds of what the fit will report):
//   accelerometer  per rest k, the scalar residual |M (x_k - b)| - 1 in gravity units, linearised
//                  at M = I (relative errors) about the unit direction u_k = s (x_k - b0) of the
//                  coarse ellipsoid (s, b0): d/dM_ij = u_i u_j (M lower triangular: 6 terms),
//                  d/db_j = -u_j (b in gravity units), variance u^T diag(var) u s^2 / n_k.
//                  F = sum J^T J / var; sigma = sqrt(diag(F^-1)); determined when F has full rank
//                  (9) and the rests hold >= 9 distinct orientations.
//   gyro static    per rest and axis i, mean rate = b_i + sum_j G_ij a_j (a = g u_k, m/s^2),
//                  variance var_i / n_k: a 4x4 information per axis; G determined when the rests'
//                  directions are not coplanar (rank 4).
//   gyro motions   per motion between rests k, k+1, the integrated rate theta (rad, the sum of
//                  w dt: exact for a turn about one axis) predicts u_{k+1}; an error dM theta of
//                  the rotation moves it by u x (dM theta), seen in the two directions e1, e2
//                  normal to u: rows (e_a x u)_i theta_j for the 9 terms of M_g, variance
//                  sigma_u(k)^2 + sigma_u(k+1)^2 + the angle random walk over the motion.
// The gyro count weight (lsb columns) is taken from VerdictOptions or, when not given, estimated
// from the motions: the w minimising sum |R(w theta_k)^T u_k - u_{k+1}|^2.
//
// Cost: O(samples) for the rest means and motion integrals, then small dense algebra (9x9);
// the next direction tries each of the 26 directions (26 9x9 inversions); the gyro weight
// estimate, 440 evaluations of the motions' rotations. With the detector that precedes it, about
// 20-40 ms at 110k samples (BENCH guide_update_ms); the live view runs both off its refresh
// thread.
#pragma once

#include <Eigen/Dense>
#include <cstddef>
#include <string>
#include <vector>

#include "io/constants.hpp"
#include "fit/detect.hpp"
#include "io/session.hpp"

namespace sc::fit {

struct VerdictTargets {
  double acc_bias_mps2 = 0.005;   // 1-sigma of each accelerometer bias
  double acc_matrix_ppm = 1000;   // scale and non-orthogonality (ppm = urad)
  double gyr_matrix_ppm = 5000;   // gyro scale and misalignment
  double gsens_dps_per_g = 0.01;  // g-sensitivity (a tenth of the plausible 0.1 deg/s/g)
  std::size_t min_poses = 12;     // distinct orientations
  double min_hold_s = 2.0;        // a rest this long captures a cube direction
  double initial_rest_s = 10.0;   // the first step of the guided procedure
};

struct VerdictOptions {
  VerdictTargets target;
  double g_mps2 = kStandardGravity_mps2;
  double gyr_lsb_rad_s = 0;  // gyro count weight for lsb columns; 0: estimated from the motions
};

// One model term (or a group reported by its largest sigma).
struct TermSigma {
  std::string name;  // "acc bias", "acc scale", ...
  std::string unit;  // "m/s^2", "ppm", "deg/s/g", ...
  bool determined = false;
  double sigma = 0;   // largest 1-sigma of the group, in unit (when determined)
  double target = 0;  // 0: no target for this term
  bool met = false;   // determined and (no target or sigma <= target)
};

struct CubeCell {
  std::string name;  // "+x", "+x-y", "+x+y+z"
  std::string kind;  // "face", "edge", "corner"
  Eigen::Vector3d dir = Eigen::Vector3d::Zero();
  double nearest_deg = 180;  // angle to the nearest rest at least min_hold_s long
  bool captured = false;     // nearest_deg <= kCoverDeg (fit/inspect.hpp)
};

struct Verdict {
  std::size_t n_rests = 0, n_poses = 0, n_motions = 0;  // poses: distinct orientations
  bool has_initial_rest = false;
  double initial_rest_s = 0;
  bool acc_determined = false, gyr_determined = false, gsens_determined = false;
  std::vector<TermSigma> terms;  // acc bias, acc scale, acc non-orthogonality, gyro bias,
                                 // gyro scale, gyro misalignment, g-sensitivity
  double gyr_lsb_rad_s = 0;      // used (given or estimated; 0: unknown)
  bool gyr_weight_estimated = false;
  std::vector<CubeCell> cube;
  std::size_t n_captured = 0;
  int next = -1;          // index into cube of the suggested direction, -1: none
  std::string next_text;  // "tilt +x up", "edge +x-y up", "corner +x+y-z up"
  bool target_met = false;
  std::vector<std::string> missing;  // what keeps the target from being met
  std::string summary;               // one line
};

// The 26 directions of a cube: faces, then edges, then corners.
std::vector<CubeCell> cube_cells();

// The verdict of session s with its detection d (detect_static(s) or the live front end's).
Verdict session_verdict(const Session &s, const Detection &d, const VerdictOptions &opt);

// Text block (several lines, each ending in '\n') for `strapcal inspect`.
std::string verdict_text(const Verdict &v);

}  // namespace sc::fit
