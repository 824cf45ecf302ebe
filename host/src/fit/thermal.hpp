// strapcal host — thermal calibration from single-orientation temperature ramps (docs/fit.md,
// "Thermal ramps").
//
// A ramp is a session recorded with the sensor still in one orientation while it warms or cools
// (PX4's and ArduPilot's thermal calibration, a freezer soak then a warm-up). In one orientation
// the specific force and the body rate are constant, so every axis reads
//   y(t) = k_r + d(T_eff(t)) + noise,    d(T) = c1 dT + c2 dT^2 + c3 dT^3,   dT = T - T_ref
// k_r: a constant per ramp (the gravity and Earth-rate projections, the g-sensitivity, the bias
// at T_ref); d: the change of the bias with temperature, shared by every ramp of the sensor.
// What a ramp cannot give: the bias at T_ref (it is confounded with k_r; the multi-position
// session gives it), the scale factors and their temperature terms (on the axis along gravity
// s(T) g adds to d(T): the curve of that axis is bias plus scale times the gravity projection).
//
// Estimation (per axis, linear):
//   observations  runs of samples within one temperature bin (bin_degc) and one leg: the mean
//                 reading, the mean dT^k (as the fit's chunks), the sample count, the mean time;
//   weights       every temperature bin counts equally (its runs share a total weight of 1 in
//                 proportion to their samples): a ramp that dwells at one temperature does not
//                 pull the polynomial there (PX4 resamples by temperature for the same reason);
//   noise model   per observation white noise / n, a per-run floor f^2 and a bias random walk
//                 K^2 min(t, t') within a ramp, (f^2, K^2) by maximum likelihood on a grid;
//   covariance    the sandwich (A'WA)^-1 A'W Sigma W A (A'WA)^-1 of the weighted estimator under
//                 that noise model; the effective sample count (sum w)^2 / sum w^2 is reported;
//   order         0..3 by cross-validation: temperature bins held out in 5 interleaved folds;
//                 the held-out residual of every order is compared with its expectation under
//                 the noise model (the noise floor); the lowest held-out error wins;
//   legs          heating and cooling from the smoothed dT/dt (plateaus join the leg before);
//                 a second model with separate curves per leg type gives their difference D(T),
//                 reported as its mean over the temperatures both legs cover, with its sigma;
//   temperature   quantised or held readings detected; the reading is then reconstructed as a
//                 piecewise-linear curve through the change instants before it is used; a
//                 first-order lag between the reading and the bias (T_eff = low-pass(T, tau))
//                 is estimated and applied when it lowers the held-out error.
#pragma once

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "io/session.hpp"
#include "sc/params.h"

namespace sc::fit {

enum class ThermalLegs { Both, Heating, Cooling };

struct ThermalOptions {
  // Reference temperature of the polynomial; NaN = the first ramp's starting temperature (a
  // ramp alone: the curve is relative to its start).
  double t_ref_degc = std::numeric_limits<double>::quiet_NaN();
  ThermalLegs legs = ThermalLegs::Both;
  int order = -1;         // -1: by cross-validation, 0..3: forced
  double bin_degc = 1.0;  // temperature bin of the observations and the weighting
  int lag = -1;           // -1: estimate, apply when it lowers the held-out error; 0: off
  // Physical weight of one file unit (m/s^2 and rad/s per unit of the ramp's columns; the
  // multi-position fit's weights for counts). 0: the file's own units are reported.
  double acc_weight = 0, gyr_weight = 0;
};

// The temperature reading as the sensor delivers it.
struct TempSensorInfo {
  double resolution_degc = 0;  // smallest step between distinct readings
  bool quantised = false;      // coarse steps (>= kCoarseTempStepDegc) on a regular grid
  double update_s = 0;         // median time between changes of the reading
  bool held = false;           // the reading changes less often than every other sample
  bool reconstructed = false;  // piecewise-linear reading used in the fit (quantised or held)
  double lag_s = 0, lag_sigma_s = 0;  // first-order lag of the bias behind the reading
  bool lag_applied = false;
  double lag_heldout_gain = 0;  // relative decrease of the held-out error with the lag
  double lag_log_lr = 0;        // decrease of -2 log(likelihood) with the lag (all axes)
  std::string summary;
};

constexpr double kCoarseTempStepDegc = 0.05;
constexpr double kLagMinLogLr = 11.0;

struct ThermalLeg {
  int ramp = 0;
  bool heating = true;
  double t_begin_s = 0, t_end_s = 0;
  double temp_from_degc = 0, temp_to_degc = 0;
};

struct ThermalRamp {
  std::string source;
  std::size_t n_samples = 0, n_rejected = 0;
  double duration_s = 0, rate_hz = 0;
  double temp_first_degc = 0, temp_min_degc = 0, temp_max_degc = 0;
  double gravity_dir[3] = {0, 0, 1};  // mean specific-force direction in sensor axes
  double tilt_spread_deg = 0;         // largest deviation of a 1-minute mean from it
};

// One axis of one triad: "acc.x" .. "gyr.z".
// Every value is in the ramps' file units; `weight` converts them to physical units.
struct ThermalAxis {
  std::string name;   // "acc.x" .. "gyr.z"
  double weight = 0;  // m/s^2 or rad/s per file unit (0: not known, file units reported)
  int order = 0;      // of its triad
  double coef[4] = {0, 0, 0, 0};   // c0 = 0 (relative), c1..c3 about T_ref, per degC^k
  double cov[4][4] = {};           // of c1..c(order) (row/column 0 unused)
  std::vector<double> ramp_const;  // k_r of every ramp
  double white_sigma = 0;          // per sample
  double floor_sigma = 0;          // per observation (run)
  double rw_k = 0;                 // random walk, per sqrt(s)
  double resid_rms = 0;            // weighted rms residual of the observations
  // Cross-validation, per order 0..3: held-out rms residual and its expectation (noise floor).
  double heldout_rms[4] = {0, 0, 0, 0};
  double heldout_floor[4] = {0, 0, 0, 0};
  // Heating minus cooling: mean of D(T) over [overlap_lo, overlap_hi], its sigma, and the
  // rms over each leg's observations of (its own curve - the single curve the firmware gets).
  bool legs_compared = false;
  double leg_diff = 0, leg_diff_sigma = 0, leg_diff_max = 0;
  double overlap_lo_degc = 0, overlap_hi_degc = 0;
  double single_err_heating = 0, single_err_cooling = 0;
  // Bias change d(T) - d(T_ref) at a temperature, and its 1-sigma.
  double change(double temp_degc, double t_ref) const;
  double change_sigma(double temp_degc, double t_ref) const;
};

// A point of the bias-versus-temperature plot: one observation (run), in file units.
struct ThermalPoint {
  int axis = 0;  // 0..5
  double temp_degc = 0;
  double value = 0;  // reading minus its ramp's constant (the curve's scale)
  bool heating = true;
  int fold = 0;        // cross-validation fold (0..4)
  double heldout = 0;  // its residual when its fold was held out (axis's order)
};

struct ThermalFit {
  AccUnit acc_unit = AccUnit::Lsb;  // the ramps' units (every ramp in the same)
  GyrUnit gyr_unit = GyrUnit::Lsb;
  double t_ref_degc = 0, t_min_degc = 0, t_max_degc = 0;
  int acc_order = 0, gyr_order = 0;
  ThermalLegs legs = ThermalLegs::Both;
  std::vector<ThermalRamp> ramps;
  std::vector<ThermalLeg> leg_list;
  TempSensorInfo temp;
  ThermalAxis axis[6];
  std::size_t n_obs = 0;
  double effective_samples = 0;  // (sum w)^2 / sum w^2 over the observations' samples
  std::vector<ThermalPoint> points;
  std::vector<std::string> warnings;
  std::vector<std::string> cannot;  // what the ramps cannot give, one line each
};

// Fits the ramps (each a session in one orientation; units and axes of one sensor). Throws
// sc::Error (bad input / not observable) naming the ramp when one is not a single-orientation
// ramp of at least kMinRampSpanDegc.
ThermalFit fit_thermal(const std::vector<const Session *> &ramps, const ThermalOptions &opt);

constexpr double kMinRampSpanDegc = 2.0;

// Removes the fitted change d(T) - d(T_ref) from a session's raw readings (in the ramps' file
// units), with T clamped to [t_min, t_max]: the multi-position fit then sees a sensor whose
// bias does not change with temperature, and gives the bias at T_ref.
Session remove_thermal_change(const Session &s, const ThermalFit &f);

}  // namespace sc::fit

namespace sc::fit {

// A calibration checked on a ramp (the "second session" of a thermal fit): the compensated
// readings in temperature bins of 1 degC; |a| - g rms over the bins (along gravity the ramp
// sees bias and scale together), and the rms over the bins of the gyro's deviation from its
// mean over the ramp (the Earth rate and the residual constant bias removed: what is left is
// the temperature dependence).
struct RampCheck {
  std::size_t bins = 0;
  double acc_g_rms_mps2 = 0;
  double gyr_spread_rms_rad_s = 0;
};
RampCheck check_on_ramp(const Session &ramp, const sc_params_t &p, double g_mps2);

}  // namespace sc::fit
