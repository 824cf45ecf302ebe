// strapcal host — the fitting engine: from a raw session to the full error model of sc/params.h
// with 1-sigma uncertainties, residuals and warnings. Method and derivations: docs/fit.md.
//
// Stages (each a separate estimation; the covariance of each comes from its own Jacobian):
//   1. static detection    sliding-window variance against the initial rest's noise level
//   2. accelerometer       scalar method |a| = g over static chunks  -> c0..c3, M_a (6), s1, s2
//   3. gyro static         mean rate at every pose = b(dT) + G a + Earth  -> c0..c3, G (9)
//   4. gyro motions        integrate the compensated rate between poses, match the next pose's
//                          gravity direction  -> M_g (9), s1, s2
// Optimiser: NLopt LD_LBFGS on the weighted sum of squares with the analytic gradient 2 J^T r in
// column-scaled variables, then Gauss-Newton refinement (see fit.cpp for why).
#pragma once

#include <cstddef>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "io/constants.hpp"
#include "fit/param_id.hpp"
#include "io/session.hpp"
#include "sc/geo.h"
#include "sc/params.h"

namespace sc::fit {

// The Earth's constants are defined once, in common/include/sc/geo.h (io/constants.hpp).
using sc::kEarthRate_rad_s;
using sc::kStandardGravity_mps2;

// WGS-84 normal gravity at a latitude and height (sc_geo_normal_gravity_mps2).
inline double normal_gravity_mps2(double lat_deg, double alt_m) {
  return sc_geo_normal_gravity_mps2(lat_deg, alt_m);
}

// Which method fits the session: the scalar (multi-position) method of the stages above, the
// six-face protocol (fit/faces.hpp), or auto: the rate table (fit/table.hpp) when the session
// carries a table log, else scalar, and the six-face method when the session follows that
// protocol and its poses cannot support the scalar method. RateTable is what auto chose (no
// option asks for it).
enum class FitMethod { Auto, Scalar, Faces, RateTable };

// The method's name as the text output, the JSON ("method") and the database print it:
// "auto", "scalar", "faces", "rate-table".
const char *method_name(FitMethod m);

// The fit's estimation stages, as StageStats and CovarianceBlock tag them: find a stage by this,
// not by its printed name (each method names its own, e.g. "accelerometer (six faces)").
//   Acc        the accelerometer (scalar |a| = g, six faces, or the table's rests)
//   GyrStatic  gyro bias and g-sensitivity at the rests (scalar, six faces)
//   GyrMotion  gyro misalignment and scale from the motions (scalar) or the turns (six faces)
//   Table      the rate table's gyro stages (spins at known rates)
//   Thermal    thermal ramps (--thermal)
enum class FitStage { Acc, GyrStatic, GyrMotion, Table, Thermal };

struct FitOptions {
  FitMethod method = FitMethod::Auto;
  // Local gravity. g_mps2 > 0 wins; otherwise normal_gravity(lat, alt); with neither given the
  // standard gravity is used and a warning says so.
  double g_mps2 = 0;
  bool has_lat = false;
  double lat_deg = 0;
  double alt_m = 0;
  int temp_order = -1;  // -1 = auto (BIC), 0..3 = bias order (scale order = min(N, 2))
  // Reference temperature of the polynomials; NaN = the midpoint of the session's range. Must
  // lie in the session's range.
  double t_ref_degc = std::numeric_limits<double>::quiet_NaN();
  // Nominal weight of one count for `lsb` columns (datasheet sensitivity). 0 = not given: the
  // accelerometer weight is then taken from the initial rest (|r| = g), the gyro weight must
  // come from here or from the session.
  double acc_lsb_mps2 = 0;
  double gyr_lsb_rad_s = 0;
  // The sensor's bias instability (IEEE B, as `strapcal allan` reads it from a long static
  // recording), 0 = not known. A session shorter than the instability's correlation times
  // cannot see its slow part: the session-mean bias sits off the long-term bias by about the
  // Allan floor 0.664 B, which then enters the bias sigmas as the session-common offset
  // (kCommonFloorFactor (0.664 B)^2, or the pose floor's term if larger). Not known: only the
  // part the session shows (the pose-to-pose floor) is counted.
  double acc_bias_instability_mps2 = 0;
  double gyr_bias_instability_rad_s = 0;
  std::string serial;
  // Write the result even when a check fails (a stage far from its noise model, a calibration
  // that predicts held-out poses worse than none, a forced order the poses cannot support):
  // each failure becomes a warning instead of an error.
  bool force = false;
  // Overload: the samples of a rest within this long after a saturated input (either triad)
  // are left out of the pose (the bias shifts after an overload and relaxes; fit/overload.hpp);
  // 0: no hold. Default: the firmware's default hold.
  double overload_hold_s = SC_OVERLOAD_HOLD_DEFAULT_S;
  // The nonlinear terms (docs/fit.md): false holds them at 0 whatever the data (the model of
  // strapcal-params/1). K2 is fitted when the poses determine it, G2 when its BIC says so.
  bool fit_acc_k2 = true;
  bool fit_gyr_g2 = true;
  // Called with a fraction 0..1 and a stage name during long fits (may be empty).
  std::function<void(double, const char *)> progress;
};

// A static interval of the session (after detection).
struct Pose {
  std::size_t first = 0, last = 0;  // sample indices [first, last)
  double t_start_s = 0, t_end_s = 0;
  double temp_degc = 0;
  double g_err_before_mps2 = 0;      // |w*r| - g with the nominal weights only
  double g_err_after_mps2 = 0;       // |a| - g with the fitted model
  double rest_rate_after_rad_s = 0;  // |mean compensated rate| (includes the Earth rate)
};

struct MotionResidual {
  int from_pose = 0, to_pose = 0;
  double duration_s = 0;
  bool used = true;  // false: excluded (saturated)
  double dir_err_before_deg = 0;
  double dir_err_after_deg = 0;
};

// One fitted (or held) scalar parameter.
struct ParamEntry {
  ParamId id;        // what the term is (find terms by this, not by name)
  std::string name;  // id.name(): e.g. "acc.bias.x.c0", "acc.m.1.0", "gyr.g_sens.2.1"
  std::string unit;
  double value = 0;
  double sigma = 0;        // 1-sigma; meaningless when !fitted
  bool fitted = false;     // false: held at nominal (see warnings)
  double *slot = nullptr;  // internal: where it lives in FitResult::params (not for callers)
};

struct StageStats {
  FitStage kind = FitStage::Acc;
  std::string name;  // as printed
  std::size_t n_residuals = 0;
  std::size_t n_params = 0;
  double chi2 = 0;       // weighted sum of squares at the optimum
  double chi2_dof = 0;   // chi2 / (n - p): the residual-variance factor applied to sigma
  double condition = 0;  // 2-norm condition number of the column-scaled Jacobian
  int rank = 0;
  std::string optimiser;  // algorithm and stopping reason
};

// The covariance of one estimation stage's parameters (row-major, names as ParamEntry::name):
// the stages are estimated one after the other, so terms of different stages have no
// covariance here (docs/fit.md).
struct CovarianceBlock {
  FitStage kind = FitStage::Acc;
  std::string stage;  // as printed (the JSON's "stage")
  std::vector<std::string> names;
  std::vector<double> cov;  // names.size()^2
};

// A bias measured at one temperature, independently of the fitted polynomial (the report draws
// the polynomial against these): the mean over the rests' chunks within one 1 degC bin.
struct TempPoint {
  double temp_degc = 0;
  double value[3] = {0, 0, 0};
};

struct FitResult {
  FitMethod method = FitMethod::Scalar;  // the method used (never Auto); method_name() prints it
  sc_params_t params{};
  std::vector<ParamEntry> entries;
  std::vector<Pose> poses;
  std::vector<MotionResidual> motions;
  std::vector<StageStats> stages;
  std::vector<CovarianceBlock> covariance;  // per stage, of its fitted terms
  std::vector<std::string> warnings;
  // Gyro: the mean rate at rest minus the g-sensitivity (Earth rate included), rad/s.
  // Accelerometer: the constant bias that makes the bin's poses agree with gravity, the rest of
  // the model held at the fit (only bins with at least four poses spanning the three axes), m/s^2.
  std::vector<TempPoint> gyr_bias_points, acc_bias_points;
  double g_mps2 = 0;
  double threshold_factor = 0;        // static threshold as a multiple of the rest variance
  double threshold_acc_std_mps2 = 0;  // the same, as a window standard deviation (rms of axes)
  double window_s = 0;
  double rate_hz = 0;
  int acc_bias_order = 0, acc_scale_order = 0;
  int gyr_bias_order = 0, gyr_scale_order = 0;
  double session_t_min_degc = 0, session_t_max_degc = 0;
  double acc_noise_mps2[3] = {0, 0, 0};   // per-sample std at the initial rest
  double gyr_noise_rad_s[3] = {0, 0, 0};  // per-sample std at the initial rest
  std::size_t n_samples = 0;
  // Where the noise levels came from ("initial rest" or "quietest windows") and the initial
  // rest, if the session has one (the gyro bias comes from all the rests either way).
  std::string noise_from;
  bool has_initial_rest = false;
  double initial_rest_s = 0;
  // The gyro at rest after calibration, as `strapcal check` reports it: rms and max over the
  // poses of |mean compensated rate|, and what it may be: the Earth rate plus 3 sigma of the
  // noise of a pose's mean (white and pose floor).
  double rest_rate_rms_rad_s = 0, rest_rate_max_rad_s = 0;
  double rest_rate_allowance_rad_s = 0;
};

// Fits the full model. Throws sc::Error with one line naming what the session lacks.
FitResult fit_session(const Session &s, const FitOptions &opt);

}  // namespace sc::fit
