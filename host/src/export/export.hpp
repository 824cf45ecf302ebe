// strapcal host — exports of a parameter set to PX4, ArduPilot and Kalibr (docs/export.md).
//
// PX4 (sensor_calibration Accelerometer/Gyroscope::Correct, thermal compensation TC_*):
//   acc  = S .* (x - tc_a(T) - off_a)       tc(T) = X0 + X1 d + X2 d^2 + X3 d^3,
//   gyro =       x - tc_g(T) - off_g        d = clamp(T, TMIN, TMAX) - TREF
// ArduPilot (AP_InertialSensor, INS_TCALn_*): the temperature correction works in the sensor
// frame, before the offsets and scales:
//   acc  = S .* (x - P_a(T - 35) + P_a(Tcal_a - 35) - off_a)
//   gyro =       x - P_g(T - 35) + P_g(Tcal_g - 35) - off_g
//   P(u) = (C1 u + C2 u^2 + C3 u^3) * 1e-6, T clamped to [TMIN, TMAX]; C_k are the stored
//   INS_TCALn_ACCk_* / GYRk_* values (ArduPilot keeps them x1e6), Tcal = INS_ACCn_CALTEMP /
//   INS_GYRn_CALTEMP, the temperature the offsets belong to.
// x is the driver's output in m/s^2 or rad/s: here the counts times the nominal weight.
//
// Neither target has our misalignment / non-orthogonality (off-diagonal M), the gyro
// g-sensitivity G, or the scale-factor temperature terms; ArduPilot has no gyro scale either.
// The exports say so and give the residual error that leaves (residual_grid, residual_session).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "io/session.hpp"
#include "noise/allan.hpp"
#include "sc/params.h"

namespace sc::exporter {

struct Px4Cal {
  double acc_off[3], acc_scale[3], gyr_off[3];  // CAL_ACC0_xOFF/xSCALE, CAL_GYRO0_xOFF
  double acc_tc[4][3], gyr_tc[4][3];            // TC_A0_Xk_i, TC_G0_Xk_i: [k][axis]
  double t_ref_degc, t_min_degc, t_max_degc;    // TC_x0_TREF / TMIN / TMAX
};

struct ArduPilotCal {
  double acc_off[3], acc_scale[3], gyr_off[3];  // INS_ACCOFFS_*, INS_ACCSCAL_*, INS_GYROFFS_*
  double acc_tcal[3][3], gyr_tcal[3][3];        // stored INS_TCAL1_ACCk_*, GYRk_*: [k-1][axis]
  double t_min_degc, t_max_degc;                // INS_TCAL1_TMIN / TMAX
  double acc_caltemp_degc, gyr_caltemp_degc;    // INS_ACC1_CALTEMP / INS_GYR1_CALTEMP
};

// ArduPilot's fixed reference temperature of INS_TCALn (AP_InertialSensor_tempcal.cpp) and
// the factor its stored coefficients carry.
constexpr double kArduPilotTref_degc = 35.0;
constexpr double kArduPilotTcalScale = 1e6;

// Closest representation of p in each target: diagonal of M as scale, the bias polynomial
// (re-expanded about 35 degC for ArduPilot), the field bias folded into the gyro offsets.
Px4Cal to_px4(const sc_params_t &p);
ArduPilotCal to_ardupilot(const sc_params_t &p);

// The targets' corrections, for the residuals and the tests. x in m/s^2 and rad/s.
void px4_apply(const Px4Cal &c, const double x_acc[3], const double x_gyr[3], double temp_degc,
               double acc[3], double gyr[3]);
void ardupilot_apply(const ArduPilotCal &c, const double x_acc[3], const double x_gyr[3],
                     double temp_degc, double acc[3], double gyr[3]);

enum class Target { Px4, ArduPilot };

// Difference between the target's output and ours (sc_ref_compensate) on the same raw data.
struct Residual {
  std::string where;  // what it was computed on
  std::size_t n = 0;
  double acc_rms_mps2 = 0, acc_max_mps2 = 0;
  double gyr_rms_rad_s = 0, gyr_max_rad_s = 0;
};
// On synthetic static and rotating states: 1 g in 26 directions, rates of 0 and 1 rad/s about
// each axis, temperatures across [t_min, t_max] in 5 degC steps.
Residual residual_grid(const sc_params_t &p, Target t);
// On every sample of a session (raw columns; physical columns are turned back into counts with
// the nominal weights).
Residual residual_session(const sc_params_t &p, Target t, const sc::Session &s);

struct ExportOptions {
  std::uint32_t px4_acc_device_id = 0;  // TC_A0_ID / CAL_ACC0_ID of the sensor (0: unknown)
  std::uint32_t px4_gyr_device_id = 0;
  std::string kalibr_topic = "/imu0";
  std::string source;  // parameter file name, for the header comment
};

// File texts. Every line that is not a parameter is a comment ('#').
std::string export_px4(const sc_params_t &p, const ExportOptions &o,
                       const std::vector<Residual> &residuals);
std::string export_ardupilot(const sc_params_t &p, const ExportOptions &o,
                             const std::vector<Residual> &residuals);
// Kalibr imu.yaml from the Allan analysis (SI units required): the largest axis value of each
// term; a term not visible in the data is replaced by its upper bound from the curve (said in
// a comment). Throws sc::Error when a curve is missing or not in SI units.
std::string export_kalibr(const sc::noise::AllanResult &a, const ExportOptions &o);

}  // namespace sc::exporter
