// Test-only, independent re-implementation of what PX4 and ArduPilot do with a parameter FILE
// (parsed from the text the export writes, values rounded to float32 as the autopilots store
// them, arithmetic in float32), and strapcal's side of the comparison: the model minus the
// terms the export says the target cannot represent. Used by test_export_autopilot.cpp (grid,
// device ids, rotations) and test_export_roundtrip.cpp (simulate -> fit -> export -> replay,
// the header's residual).
//
// The corrections, in the order their sources apply them (read for this test, not copied):
//  PX4 (main branch, v1.14 layout):
//   - the driver rotates the chip's axes into the board frame (rotate_3f, src/lib/conversion/
//     rotation.cpp) before publishing sensor_accel / sensor_gyro;
//   - src/lib/sensor_calibration/Accelerometer.cpp, Gyroscope.cpp: ParametersUpdate() looks up
//     the slot i whose CAL_ACC<i>_ID / CAL_GYRO<i>_ID equals the device id and Reset()s the
//     calibration (offset 0, scale 1) when there is none; SensorCorrectionsUpdate() takes the
//     thermal offset of the sensor_correction entry with the same device id;
//   - src/modules/temperature_compensation/TemperatureCompensation.cpp: with TC_A_ENABLE /
//     TC_G_ENABLE = 1 the slot j whose TC_A<j>_ID / TC_G<j>_ID equals the device id gives
//     offset = X0 + X1 d + X2 d^2 + X3 d^3, d = clamp(T, TMIN, TMAX) - TREF
//     (calc_thermal_offsets_3D); no matching id: no thermal offset;
//   - Accelerometer.hpp Correct(): rotation * ((x - thermal_offset - offset) .* scale);
//     Gyroscope.hpp Correct(): rotation * (x - thermal_offset - offset) (rotation: the board
//     rotation SENS_BOARD_ROT, board to vehicle, identity here).
//  ArduPilot (master, AP_InertialSensor with HAL_INS_TEMPERATURE_CAL_ENABLE):
//   - libraries/AP_InertialSensor/AP_InertialSensor_Backend.cpp, _rotate_and_correct_accel():
//     rotate by the sensor orientation, tcal correct_accel(T, INS_ACCn_CALTEMP), subtract
//     INS_ACC*OFFS, multiply by INS_ACC*SCAL, rotate by AHRS_ORIENTATION (identity here);
//     _rotate_and_correct_gyro(): rotate, tcal correct_gyro(T, INS_GYRn_CALTEMP), subtract
//     INS_GYR*OFFS, rotate;
//   - AP_InertialSensor_tempcal.cpp, correct_sensor(): only with INS_TCALn_ENABLE = 1;
//     T and CALTEMP clamped to [TMIN, TMAX]; v -= P(T - 35); v += P(CALTEMP - 35);
//     P(u) = (C1 + (C2 + C3 u) u) u * 1e-6 (polynomial_eval, TEMP_REFERENCE 35);
//   - AP_InertialSensor.cpp: INS_GYR_CAL 1 (the default) re-measures the gyro offsets at boot
//     (the rest rate, with no temperature correction applied while calibrating) and stores the
//     boot temperature as INS_GYRn_CALTEMP; 0 keeps the stored ones.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <sstream>
#include <string>

#include "export/export.hpp"
#include "export/rotation.hpp"

namespace ap_reimpl {

using sc::exporter::Target;
using Params = std::map<std::string, float>;

// ---- parameter files, as a ground station reads them --------------------------------------

// QGroundControl: "vehicle <tab> component <tab> NAME <tab> VALUE <tab> TYPE", '#' comments.
inline Params parse_px4(const std::string &text) {
  Params out;
  std::istringstream is(text);
  std::string line;
  while (std::getline(is, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string veh, comp, name, value, type;
    std::getline(ls, veh, '\t');
    std::getline(ls, comp, '\t');
    std::getline(ls, name, '\t');
    std::getline(ls, value, '\t');
    std::getline(ls, type, '\t');
    EXPECT_TRUE(type == "9" || type == "6") << line;
    EXPECT_EQ(out.count(name), 0u) << "duplicate " << name;
    // INT32 ids are stored as integers; a float keeps every id below 2^24 exactly, and the ids
    // used here are, so one map type serves.
    out[name] = std::stof(value);
  }
  return out;
}

// Mission Planner / MAVProxy: "NAME,VALUE", '#' comments.
inline Params parse_ardupilot(const std::string &text) {
  Params out;
  std::istringstream is(text);
  std::string line;
  while (std::getline(is, line)) {
    if (line.empty() || line[0] == '#') continue;
    const auto c = line.find(',');
    EXPECT_NE(c, std::string::npos) << line;
    const std::string name = line.substr(0, c);
    EXPECT_EQ(out.count(name), 0u) << "duplicate " << name;
    out[name] = std::stof(line.substr(c + 1));
  }
  return out;
}

inline float get(const Params &p, const std::string &name, float dflt) {
  const auto it = p.find(name);
  return it == p.end() ? dflt : it->second;
}

// ---- the re-implemented autopilots (float32, as they run) ----------------------------------

struct Vec {
  float v[3];
};

// A PX4 vehicle that was never calibrated (every CAL_* and TC_* at its default) after loading
// the file, with one accelerometer and one gyro of the given device ids.
struct Px4Vehicle {
  Params p;
  std::uint32_t acc_id, gyr_id;

  int slot(const char *prefix, std::uint32_t id) const {
    for (int i = 0; i < 4; ++i)
      if (static_cast<std::uint32_t>(get(p, prefix + std::to_string(i) + "_ID", 0)) == id) return i;
    return -1;
  }
  Vec thermal(const char *tc, std::uint32_t id, float temp) const {
    Vec off{{0, 0, 0}};
    if (get(p, std::string(tc) + "_ENABLE", 0) != 1) return off;
    for (int j = 0; j < 4; ++j) {
      const std::string pre = tc + std::to_string(j) + "_";
      if (static_cast<std::uint32_t>(get(p, pre + "ID", 0)) != id) continue;
      const float tref = get(p, pre + "TREF", 25), tmin = get(p, pre + "TMIN", 0),
                  tmax = get(p, pre + "TMAX", 100);
      float d;
      if (temp > tmax)
        d = tmax - tref;
      else if (temp < tmin)
        d = tmin - tref;
      else
        d = temp - tref;
      const float d2 = d * d, d3 = d2 * d;
      for (int i = 0; i < 3; ++i) {
        const std::string a = "_" + std::to_string(i);
        off.v[i] = get(p, pre + "X0" + a, 0) + get(p, pre + "X1" + a, 0) * d +
                   get(p, pre + "X2" + a, 0) * d2 + get(p, pre + "X3" + a, 0) * d3;
      }
      return off;
    }
    return off;
  }
  void correct(const Vec &xa, const Vec &xg, float temp, Vec &a, Vec &g) const {
    const char *ax = "XYZ";
    const int ia = slot("CAL_ACC", acc_id), ig = slot("CAL_GYRO", gyr_id);
    const Vec ta = thermal("TC_A", acc_id, temp), tg = thermal("TC_G", gyr_id, temp);
    for (int i = 0; i < 3; ++i) {
      float off = 0, scale = 1, goff = 0;  // Reset() when no slot matches
      if (ia >= 0) {
        const std::string pre = "CAL_ACC" + std::to_string(ia) + "_" + ax[i];
        off = get(p, pre + "OFF", 0);
        scale = get(p, pre + "SCALE", 1);
      }
      if (ig >= 0) goff = get(p, "CAL_GYRO" + std::to_string(ig) + "_" + ax[i] + "OFF", 0);
      a.v[i] = (xa.v[i] - ta.v[i] - off) * scale;
      g.v[i] = xg.v[i] - tg.v[i] - goff;
    }
  }
};

// An ArduPilot vehicle whose IMU `imu` is the sensor, after loading the file and a boot at
// boot_temp with the sensor at rest reading rest_gyr (board frame) — which matters only when
// INS_GYR_CAL is not 0.
struct ArduPilotVehicle {
  Params p;
  int imu;
  float boot_temp;
  Vec rest_gyr;

  static float poly(const Params &p, const std::string &pre, int axis, float u) {
    const char *ax = "XYZ";
    auto c = [&](int k) { return get(p, pre + std::to_string(k) + "_" + ax[axis], 0); };
    return (c(1) + (c(2) + c(3) * u) * u) * u * 1.0e-6f;
  }
  float tcal(const std::string &sensor, int axis, float temp, float caltemp) const {
    const std::string pre = "INS_TCAL" + std::to_string(imu) + "_";
    if (get(p, pre + "ENABLE", 0) != 1) return 0;
    const float tmin = get(p, pre + "TMIN", 0), tmax = get(p, pre + "TMAX", 0);
    const float t = std::min(std::max(temp, tmin), tmax);
    const float tc = std::min(std::max(caltemp, tmin), tmax);
    return -poly(p, pre + sensor, axis, t - 35.0f) + poly(p, pre + sensor, axis, tc - 35.0f);
  }
  void correct(const Vec &xa, const Vec &xg, float temp, Vec &a, Vec &g) const {
    const char *ax = "XYZ";
    const std::string s = imu == 1 ? "" : std::to_string(imu), n = std::to_string(imu);
    const bool boot_cal = get(p, "INS_GYR_CAL", 1) != 0;
    const float acal = get(p, "INS_ACC" + n + "_CALTEMP", 0);
    const float gcal = boot_cal ? boot_temp : get(p, "INS_GYR" + n + "_CALTEMP", 0);
    for (int i = 0; i < 3; ++i) {
      float va = xa.v[i] + tcal("ACC", i, temp, acal);
      va -= get(p, "INS_ACC" + s + "OFFS_" + ax[i], 0);
      a.v[i] = va * get(p, "INS_ACC" + s + "SCAL_" + ax[i], 1);
      const float goff = boot_cal ? rest_gyr.v[i] : get(p, "INS_GYR" + s + "OFFS_" + ax[i], 0);
      g.v[i] = xg.v[i] + tcal("GYR", i, temp, gcal) - goff;
    }
  }
};

// ---- strapcal's side ----------------------------------------------------------------------

using M3 = double[3][3];

inline void rot_vec(const M3 &r, const double in[3], double out[3]) {
  for (int i = 0; i < 3; ++i) out[i] = r[i][0] * in[0] + r[i][1] * in[1] + r[i][2] * in[2];
}

// strapcal's model minus what the header lists as not representable, in the board frame:
// diagonal of R M_a R^T, no gyro matrix, no G, no scale temperature terms, the rotated bias
// polynomials and the field bias folded as R M_g^-1 b_field (what makes a rest read zero).
inline sc_params_t reduced_board_model(const sc_params_t &p,
                                       const sc::exporter::SensorRotation &rot, bool fold = true) {
  sc_params_t q = p;
  const auto &r = rot.r;
  double ma[3][3] = {};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        for (int l = 0; l < 3; ++l) ma[i][j] += r[i][k] * p.acc.m[k][l] * r[j][l];
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      q.acc.m[i][j] = i == j ? ma[i][i] : 0.0;
      q.gyr.m[i][j] = i == j ? 1.0 : 0.0;
      q.g_sens_rad_s_per_mps2[i][j] = 0;
    }
    q.acc.scale_tc[i][0] = q.acc.scale_tc[i][1] = q.gyr.scale_tc[i][0] = q.gyr.scale_tc[i][1] = 0;
    q.acc_k2_s2_per_m[i] = 0;  // no target carries K2 or G2
    for (int k = 0; k < SC_GSENS2_TERMS; ++k) q.g_sens2_rad_s_per_mps2sq[i][k] = 0;
  }
  for (int k = 0; k < 4; ++k) {
    double ca[3], cg[3], oa[3], og[3];
    for (int i = 0; i < 3; ++i) ca[i] = p.acc.bias[i][k], cg[i] = p.gyr.bias[i][k];
    rot_vec(r, ca, oa);
    rot_vec(r, cg, og);
    for (int i = 0; i < 3; ++i) q.acc.bias[i][k] = oa[i], q.gyr.bias[i][k] = og[i];
  }
  // M_g^-1 b_field by Cramer's rule (3x3), then rotated.
  const auto &m = p.gyr.m;
  const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                     m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                     m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  double u[3];
  for (int c = 0; c < 3; ++c) {
    double mc[3][3];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) mc[i][j] = j == c ? p.field_bias_rad_s[i] : m[i][j];
    u[c] = (mc[0][0] * (mc[1][1] * mc[2][2] - mc[1][2] * mc[2][1]) -
            mc[0][1] * (mc[1][0] * mc[2][2] - mc[1][2] * mc[2][0]) +
            mc[0][2] * (mc[1][0] * mc[2][1] - mc[1][1] * mc[2][0])) /
           det;
  }
  double fb[3];
  rot_vec(r, u, fb);
  for (int i = 0; i < 3; ++i) q.field_bias_rad_s[i] = fold ? fb[i] : 0.0;
  return q;
}

// A unit with every kind of term, large enough that any misplaced one shows.
inline sc_params_t full_unit() {
  sc_params_t p;
  sc_params_identity(&p, 0.0047884, 0.00106526);
  p.t_ref_degc = 22;
  p.t_min_degc = -15;
  p.t_max_degc = 65;
  const double ma[3][3] = {{1.012, 0, 0}, {0.004, 0.991, 0}, {-0.003, 0.006, 1.007}};
  const double mg[3][3] = {{0.994, 0.003, -0.002}, {0.004, 1.009, 0.005}, {-0.006, 0.002, 1.003}};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      p.acc.m[i][j] = ma[i][j];
      p.gyr.m[i][j] = mg[i][j];
      p.g_sens_rad_s_per_mps2[i][j] = 1e-4 * (i - j);
    }
    const double ca[4] = {0.12 * (i + 1) - 0.2, -2.5e-3, 3e-5, -4e-7};
    const double cg[4] = {0.011 * (i - 1), 1.2e-4, -2e-6, 5e-8};
    for (int k = 0; k < 4; ++k) p.acc.bias[i][k] = ca[k], p.gyr.bias[i][k] = cg[k];
    p.acc.scale_tc[i][0] = 4e-5 * (i + 1);
    p.acc.scale_tc[i][1] = -3e-7;
    p.gyr.scale_tc[i][0] = -5e-5;
    p.gyr.scale_tc[i][1] = 2e-7 * i;
    p.field_bias_rad_s[i] = 2e-3 * (i + 1);
  }
  return p;
}

struct Err {
  double acc_max = 0, gyr_max = 0, acc_ss = 0, gyr_ss = 0;
  double acc_max_ulp = 0, gyr_max_ulp = 0;  // largest error in units of float32 rounding
  std::size_t n = 0;
  void add(const Vec &ta, const Vec &tg, const double oa[3], const double og[3], const Vec &xa,
           const Vec &xg) {
    double ea = 0, eg = 0;
    for (int i = 0; i < 3; ++i) {
      ea += (ta.v[i] - oa[i]) * (ta.v[i] - oa[i]);
      eg += (tg.v[i] - og[i]) * (tg.v[i] - og[i]);
      // float32 rounding of this axis: the input's magnitude sets the spacing of the floats
      // the autopilot computes in (every operand is at most of that size plus the offsets).
      const double ua = FLT_EPSILON * (std::fabs(xa.v[i]) + 1.0);
      const double ug = FLT_EPSILON * (std::fabs(xg.v[i]) + 0.1);
      acc_max_ulp = std::max(acc_max_ulp, std::fabs(ta.v[i] - oa[i]) / ua);
      gyr_max_ulp = std::max(gyr_max_ulp, std::fabs(tg.v[i] - og[i]) / ug);
    }
    acc_ss += ea;
    gyr_ss += eg;
    acc_max = std::max(acc_max, std::sqrt(ea));
    gyr_max = std::max(gyr_max, std::sqrt(eg));
    ++n;
  }
  double acc_rms() const { return std::sqrt(acc_ss / static_cast<double>(n)); }
  double gyr_rms() const { return std::sqrt(gyr_ss / static_cast<double>(n)); }
};

// Raw counts in the chip frame for a specific force and rate at temperature T under p (the
// inverse of the model), so the grid covers all directions, rates and temperatures.
inline void raw_for(const sc_params_t &p, const double f[3], const double w[3], double T,
                    double ra[3], double rg[3]) {
  const double dT = std::min(std::max(T, p.t_min_degc), p.t_max_degc) - p.t_ref_degc;
  // Solve M u = v by forward use of the model: iterate u = u + (v - M u) (M near identity).
  auto solve = [](const double m[3][3], const double v[3], double u[3]) {
    for (int i = 0; i < 3; ++i) u[i] = v[i];
    for (int it = 0; it < 60; ++it) {
      double mu[3];
      for (int i = 0; i < 3; ++i) mu[i] = m[i][0] * u[0] + m[i][1] * u[1] + m[i][2] * u[2];
      for (int i = 0; i < 3; ++i) u[i] += v[i] - mu[i];
    }
  };
  double va[3], vg[3], ua[3], ug[3];
  for (int i = 0; i < 3; ++i) {
    va[i] = f[i] / (1 + p.acc.scale_tc[i][0] * dT + p.acc.scale_tc[i][1] * dT * dT);
    vg[i] = (w[i] + p.field_bias_rad_s[i]) /
            (1 + p.gyr.scale_tc[i][0] * dT + p.gyr.scale_tc[i][1] * dT * dT);
  }
  solve(p.acc.m, va, ua);
  solve(p.gyr.m, vg, ug);
  for (int i = 0; i < 3; ++i) {
    const double *ca = p.acc.bias[i], *cg = p.gyr.bias[i];
    double ga = 0;
    for (int j = 0; j < 3; ++j) ga += p.g_sens_rad_s_per_mps2[i][j] * f[j];
    ra[i] = (ua[i] + ca[0] + dT * (ca[1] + dT * (ca[2] + dT * ca[3]))) / p.acc.lsb_weight;
    rg[i] = (ug[i] + ga + cg[0] + dT * (cg[1] + dT * (cg[2] + dT * cg[3]))) / p.gyr.lsb_weight;
  }
}

// Driver output in the board frame: R times the counts times the nominal weight, as float.
inline void driver(const sc_params_t &p, const sc::exporter::SensorRotation &rot,
                   const double ra[3], const double rg[3], Vec &xa, Vec &xg, double rba[3],
                   double rbg[3]) {
  rot_vec(rot.r, ra, rba);
  rot_vec(rot.r, rg, rbg);
  for (int i = 0; i < 3; ++i) {
    xa.v[i] = static_cast<float>(rba[i] * p.acc.lsb_weight);
    xg.v[i] = static_cast<float>(rbg[i] * p.gyr.lsb_weight);
  }
}

template <class Vehicle>
void grid_check(const sc_params_t &p, const sc::exporter::SensorRotation &rot, const Vehicle &v,
                const char *what) {
  const sc_params_t q = reduced_board_model(p, rot);
  Err e;
  for (double T = -25; T <= 75; T += 2.5)
    for (int d = 0; d < 26; ++d) {
      const int dx = d % 3 - 1, dy = (d / 3) % 3 - 1, dz = d / 9 - 1;
      if (!dx && !dy && !dz) continue;
      const double nrm = std::sqrt(double(dx * dx + dy * dy + dz * dz));
      const double f[3] = {9.80665 * dx / nrm, 9.80665 * dy / nrm, 9.80665 * dz / nrm};
      for (int r = -1; r < 6; ++r) {
        double w[3] = {0, 0, 0};
        if (r >= 0) w[r % 3] = r < 3 ? 2.0 : -0.5;
        double ra[3], rg[3], rba[3], rbg[3], oa[3], og[3];
        raw_for(p, f, w, T, ra, rg);
        Vec xa, xg, ta, tg;
        driver(p, rot, ra, rg, xa, xg, rba, rbg);
        // The reduced model takes the rotated counts (it lives in the board frame).
        sc_ref_compensate(&q, rba, rbg, T, oa, og);
        v.correct(xa, xg, static_cast<float>(T), ta, tg);
        e.add(ta, tg, oa, og, xa, xg);
      }
    }
  EXPECT_GT(e.n, 5000u);
  // Agreement within float32 rounding: a few roundings of operands of the input's size.
  EXPECT_LT(e.acc_max_ulp, 8.0) << what << ": acc max error " << e.acc_max << " m/s^2";
  EXPECT_LT(e.gyr_max_ulp, 8.0) << what << ": gyro max error " << e.gyr_max << " rad/s";
  std::printf(
      "%s: %zu states, acc max %.3g m/s^2 (%.2f float32 units), gyro max %.3g rad/s "
      "(%.2f units)\n",
      what, e.n, e.acc_max, e.acc_max_ulp, e.gyr_max, e.gyr_max_ulp);
}

constexpr std::uint32_t kAccId = 2490378, kGyrId = 2490634;  // < 2^24, exact in a float

inline sc::exporter::ExportOptions options(int instance, const char *rotation) {
  sc::exporter::ExportOptions o;
  o.acc_device_id = kAccId;
  o.gyr_device_id = kGyrId;
  o.instance = instance;
  o.rotation = sc::exporter::rotation_by_name(rotation);
  return o;
}

}  // namespace ap_reimpl
