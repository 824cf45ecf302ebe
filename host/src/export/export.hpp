// strapcal host — exports of a parameter set to PX4, ArduPilot and Kalibr (docs/export.md).
//
// Both autopilots correct a sensor after its driver's chip-to-board rotation R (rotation.hpp),
// so the model is first carried into that frame: M' = R M R^T, bias coefficients R c_k, folded
// field bias R M_g^-1 b_field; x below is the driver's output, R times the counts times the
// nominal weight.
// PX4 (src/lib/sensor_calibration/Accelerometer.hpp and Gyroscope.hpp, Correct(); thermal
// offsets from src/modules/temperature_compensation, calc_thermal_offsets_3D), for the slot
// whose CAL_<ACC|GYRO><i>_ID equals the device id (any other slot is reset to offset 0, scale 1)
// and the TC_<A|G><j> whose TC_*_ID equals it:
//   acc  = S .* (x - tc_a(T) - off_a)       tc(T) = X0 + X1 d + X2 d^2 + X3 d^3,
//   gyro =       x - tc_g(T) - off_g        d = clamp(T, TMIN, TMAX) - TREF
// ArduPilot (AP_InertialSensor_Backend.cpp, _rotate_and_correct_accel/_gyro; INS_TCALn_* from
// AP_InertialSensor_tempcal.cpp, correct_sensor), after the sensor rotation:
//   acc  = S .* (x - P_a(T - 35) + P_a(Tcal_a - 35) - off_a)
//   gyro =       x - P_g(T - 35) + P_g(Tcal_g - 35) - off_g
//   P(u) = (C1 u + C2 u^2 + C3 u^3) * 1e-6, T clamped to [TMIN, TMAX]; C_k are the stored
//   INS_TCALn_ACCk_* / GYRk_* values (ArduPilot keeps them x1e6), Tcal = INS_ACCn_CALTEMP /
//   INS_GYRn_CALTEMP, the temperature the offsets belong to.
//
// Neither target has our misalignment / non-orthogonality (off-diagonal of M'), a gyro scale
// (diagonal of M_g), the gyro g-sensitivity G, or the scale-factor temperature terms. The
// exports say so and give the residual error that leaves (residual_grid, residual_session).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "export/rotation.hpp"
#include "io/session.hpp"
#include "noise/allan.hpp"
#include "sc/params.h"

namespace sc::exporter {

struct Px4Cal {
  double acc_off[3], acc_scale[3], gyr_off[3];  // CAL_ACCi_xOFF/xSCALE, CAL_GYROi_xOFF
  double acc_tc[4][3], gyr_tc[4][3];            // TC_Ai_Xk_j, TC_Gi_Xk_j: [k][axis]
  double t_ref_degc, t_min_degc, t_max_degc;    // TC_xi_TREF / TMIN / TMAX
};

struct ArduPilotCal {
  double acc_off[3], acc_scale[3], gyr_off[3];  // INS_ACCOFFS_*, INS_ACCSCAL_*, INS_GYROFFS_*
  double acc_tcal[3][3], gyr_tcal[3][3];        // stored INS_TCALn_ACCk_*, GYRk_*: [k-1][axis]
  double t_min_degc, t_max_degc;                // INS_TCALn_TMIN / TMAX
  double acc_caltemp_degc, gyr_caltemp_degc;    // INS_ACCn_CALTEMP / INS_GYRn_CALTEMP
};

// ArduPilot's fixed reference temperature of INS_TCALn (AP_InertialSensor_tempcal.cpp) and
// the factor its stored coefficients carry.
constexpr double kArduPilotTref_degc = 35.0;
constexpr double kArduPilotTcalScale = 1e6;

// Closest representation of p in each target after the driver rotation rot: diagonal of
// R M_a R^T as scale, the rotated bias polynomial (re-expanded about 35 degC for ArduPilot),
// the field bias folded into the gyro offsets (unless fold_field_bias is false).
Px4Cal to_px4(const sc_params_t &p, const SensorRotation &rot = SensorRotation{});
ArduPilotCal to_ardupilot(const sc_params_t &p, const SensorRotation &rot = SensorRotation{},
                          bool fold_field_bias = true);

// The targets' corrections, for the residuals and the tests. x in m/s^2 and rad/s, in the
// driver's (board) frame.
void px4_apply(const Px4Cal &c, const double x_acc[3], const double x_gyr[3], double temp_degc,
               double acc[3], double gyr[3]);
void ardupilot_apply(const ArduPilotCal &c, const double x_acc[3], const double x_gyr[3],
                     double temp_degc, double acc[3], double gyr[3]);

enum class Target { Px4, ArduPilot };

// Difference between the target's output and ours (sc_ref_compensate, rotated by R) on the same
// raw data.
struct Residual {
  std::string where;  // what it was computed on
  std::size_t n = 0;
  double acc_rms_mps2 = 0, acc_max_mps2 = 0;
  double gyr_rms_rad_s = 0, gyr_max_rad_s = 0;
};
// On synthetic static and rotating states: 1 g in 26 directions, rates of 0 and 1 rad/s about
// each axis, temperatures across [t_min, t_max] in 5 degC steps.
// fold_field_bias as for to_ardupilot (PX4 always folds it).
Residual residual_grid(const sc_params_t &p, Target t, const SensorRotation &rot = SensorRotation{},
                       bool fold_field_bias = true);
// On every sample of a session (raw columns; physical columns are turned back into counts with
// the nominal weights).
Residual residual_session(const sc_params_t &p, Target t, const sc::Session &s,
                          const SensorRotation &rot = SensorRotation{},
                          bool fold_field_bias = true);

struct ExportOptions {
  // The autopilot's device ids of the sensor (0: unknown). PX4: CAL_ACCi_ID / TC_Ai_ID and
  // CAL_GYROi_ID / TC_Gi_ID; ArduPilot: INS_ACC_ID / INS_GYR_ID of the slot (INS_ACC2_ID, ...).
  std::uint32_t acc_device_id = 0;
  std::uint32_t gyr_device_id = 0;
  std::string id_source = "--acc-id / --gyro-id";  // where the ids came from, for the header
  // The autopilot's slot in its own numbering: PX4 0..3, ArduPilot 1..3; -1: 0 resp. 1.
  int instance = -1;
  SensorRotation rotation;  // the driver's chip-to-board rotation (identity: ROTATION_NONE)
  // ArduPilot: leave INS_GYR_CAL as on the vehicle (start-up gyro calibration, which replaces
  // INS_GYROFFS_* at every boot): the field bias is then not folded in and a warning is given.
  bool ardupilot_keep_gyro_cal = false;
  bool kalibr_force = false;  // Kalibr: write even when the Allan session had motions
  std::string kalibr_topic = "/imu0";
  // PX4's QGroundControl .params file: its Vehicle-Id and Component-Id columns. QGC refuses the
  // whole file unless Vehicle-Id equals the connected vehicle's MAV_SYS_ID.
  int qgc_sysid = 1, qgc_compid = 1;
  // ArduPilot: how many IMUs the board detects (1..3; 0: up to the exported slot). It arms only
  // when every one of them has a saved id and offsets.
  int ap_imu_count = 0;
  // VINS-Fusion's g_norm, m/s^2, and where it came from.
  double g_mps2 = 0;
  std::string g_from;
  std::string source;  // parameter file name, for the header comment
  // Kalibr: the parameter set, for the notes on what Kalibr cannot carry (nullptr: none).
  const sc_params_t *params = nullptr;
};

// The accelerometer K2 and gyro G2 that no target carries (export/nonlinear.cpp): one note per
// non-zero term with the error leaving it out makes at 1 g and at the accelerometer full scale
// (sat_counts times the count weight). Part of export_warnings; empty when both are zero.
std::vector<std::string> nonlinear_notes(const sc_params_t &p, const std::string &target);
double acc_full_scale_mps2(const sc_params_t &p);
double k2_max_abs(const sc_params_t &p);   // 1/(m/s^2)
double g2_max_gain(const sc_params_t &p);  // (rad/s)/(m/s^2)^2, worst axis and direction

// The slot the export writes, checked (throws sc::Error for a slot the target does not have).
int target_instance(Target t, const ExportOptions &o);
// ArduPilot: the number of IMUs the board has (ExportOptions::ap_imu_count checked, or the
// exported slot) and the parameters one slot needs for arming ("IMU 2: INS_ACC2_ID, ...").
int ardupilot_imu_count(const ExportOptions &o);
std::string ardupilot_slot_params(int imu);
// What the user must know before loading the file (missing device ids, a kept start-up gyro
// calibration); also written into the file header as NOTE lines. Empty when nothing is missing.
std::vector<std::string> export_warnings(Target t, const sc_params_t &p, const ExportOptions &o);

// File texts. Every line that is not a parameter is a comment ('#').
std::string export_px4(const sc_params_t &p, const ExportOptions &o,
                       const std::vector<Residual> &residuals);
std::string export_ardupilot(const sc_params_t &p, const ExportOptions &o,
                             const std::vector<Residual> &residuals);
// Kalibr imu.yaml from the Allan analysis (SI units required): the largest axis value of each
// term; a term not visible in the data is replaced by its upper bound from the curve (said in
// a comment). Throws sc::Error when a curve is missing or not in SI units, and when the
// session had motions (AllanResult::motion) unless o.kalibr_force: the rests and turns of a
// calibration session add a random-walk-like drift to the curve, orders of magnitude above the
// sensor's own.
std::string export_kalibr(const sc::noise::AllanResult &a, const ExportOptions &o);

// The four noise terms the visual-inertial estimators take (export/vio.cpp), with the same
// checks as export_kalibr (o.kalibr_force lets a session with motions through).
struct NoiseTerm {
  double value = 0;
  std::string how;  // per-axis values, for the comment
};
struct NoiseTerms {
  NoiseTerm acc_n, acc_w, gyr_n, gyr_w;  // densities and random walks, SI
};
// target names the estimator in messages.
NoiseTerms allan_noise_terms(const sc::noise::AllanResult &a, const ExportOptions &o,
                             const std::string &target);
// OpenVINS kalibr_imu_chain.yaml: the terms under a nested imu0: block.
std::string export_openvins(const sc::noise::AllanResult &a, const ExportOptions &o);
// VINS-Fusion: imu, imu_topic, acc_n, acc_w, gyr_n, gyr_w, g_norm (o.g_mps2) at the top level.
std::string export_vins_fusion(const sc::noise::AllanResult &a, const ExportOptions &o);

}  // namespace sc::exporter
