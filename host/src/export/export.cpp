#include "io/constants.hpp"
#include "export/export.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "io/error.hpp"
#include "io/params_json.hpp"
#include "io/session_csv.hpp"
#include "io/printf.hpp"

namespace sc::exporter {

namespace {

double clampd(double v, double lo, double hi) { return std::min(std::max(v, lo), hi); }

Eigen::Matrix3d mat(const double m[3][3]) {
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = m[i][j];
  return r;
}

// Gyro offset that stands in for the in-field bias, which our model subtracts after M_g:
// w = M_g u - b_field = M_g (u - M_g^-1 b_field).
Eigen::Vector3d field_offset(const sc_params_t &p) {
  const Eigen::Vector3d bf(p.field_bias_rad_s[0], p.field_bias_rad_s[1], p.field_bias_rad_s[2]);
  return mat(p.gyr.m).fullPivLu().solve(bf);
}

// b(T) = sum_k c_k (T - T_ref)^k re-expanded about T0: sum_j e_j (T - T0)^j (binomial theorem
// with d = T0 - T_ref: (u + d)^k = sum_j C(k, j) d^(k-j) u^j).
void reexpand(const double c[4], double t_ref, double t0, double e[4]) {
  const double d = t0 - t_ref;
  const double binom[4][4] = {{1, 0, 0, 0}, {1, 1, 0, 0}, {1, 2, 1, 0}, {1, 3, 3, 1}};
  for (int j = 0; j < 4; ++j) {
    e[j] = 0;
    for (int k = j; k < 4; ++k) e[j] += c[k] * binom[k][j] * std::pow(d, k - j);
  }
}

}  // namespace

namespace {

// The model carried into the driver's frame (the header's M' = R M R^T, R c_k, R M_g^-1 b_f).
struct BoardModel {
  double acc_scale[3];                    // diagonal of R M_a R^T
  double acc_bias[3][4], gyr_bias[3][4];  // [axis][k], rotated
  double fold[3];                         // R M_g^-1 b_field (zero when not folded)
};

BoardModel board_model(const sc_params_t &p, const SensorRotation &rot, bool fold_field_bias) {
  BoardModel b{};
  const Eigen::Matrix3d R = mat(rot.r);
  const Eigen::Matrix3d ma = R * mat(p.acc.m) * R.transpose();
  const Eigen::Vector3d fo =
      fold_field_bias ? Eigen::Vector3d(R * field_offset(p)) : Eigen::Vector3d::Zero();
  for (int k = 0; k < 4; ++k) {
    Eigen::Vector3d ca, cg;
    for (int i = 0; i < 3; ++i) ca(i) = p.acc.bias[i][k], cg(i) = p.gyr.bias[i][k];
    ca = R * ca;
    cg = R * cg;
    for (int i = 0; i < 3; ++i) b.acc_bias[i][k] = ca(i), b.gyr_bias[i][k] = cg(i);
  }
  for (int i = 0; i < 3; ++i) {
    b.acc_scale[i] = ma(i, i);
    b.fold[i] = fo(i);
  }
  return b;
}

}  // namespace

Px4Cal to_px4(const sc_params_t &p, const SensorRotation &rot) {
  Px4Cal c{};
  const BoardModel b = board_model(p, rot, true);
  for (int i = 0; i < 3; ++i) {
    c.acc_scale[i] = b.acc_scale[i];
    // The constant term goes into CAL_*OFF (it then also holds when TC_*_ENABLE is off), the
    // temperature terms into TC_xi_X1..X3; PX4 subtracts both (X0 = 0).
    c.acc_off[i] = b.acc_bias[i][0];
    c.gyr_off[i] = b.gyr_bias[i][0] + b.fold[i];
    c.acc_tc[0][i] = 0;
    c.gyr_tc[0][i] = 0;
    for (int k = 1; k < 4; ++k) {
      c.acc_tc[k][i] = b.acc_bias[i][k];
      c.gyr_tc[k][i] = b.gyr_bias[i][k];
    }
  }
  c.t_ref_degc = p.t_ref_degc;
  c.t_min_degc = p.t_min_degc;
  c.t_max_degc = p.t_max_degc;
  return c;
}

ArduPilotCal to_ardupilot(const sc_params_t &p, const SensorRotation &rot, bool fold_field_bias) {
  ArduPilotCal c{};
  const BoardModel b = board_model(p, rot, fold_field_bias);
  for (int i = 0; i < 3; ++i) {
    double ea[4], eg[4];
    reexpand(b.acc_bias[i], p.t_ref_degc, kArduPilotTref_degc, ea);
    reexpand(b.gyr_bias[i], p.t_ref_degc, kArduPilotTref_degc, eg);
    for (int k = 1; k < 4; ++k) {
      c.acc_tcal[k - 1][i] = ea[k] * kArduPilotTcalScale;
      c.gyr_tcal[k - 1][i] = eg[k] * kArduPilotTcalScale;
    }
    // With CALTEMP = T_ref the offsets are b(T_ref) = c0: ArduPilot adds P(CALTEMP - 35) back.
    c.acc_off[i] = b.acc_bias[i][0];
    c.gyr_off[i] = b.gyr_bias[i][0] + b.fold[i];
    c.acc_scale[i] = b.acc_scale[i];
  }
  c.t_min_degc = p.t_min_degc;
  c.t_max_degc = p.t_max_degc;
  c.acc_caltemp_degc = p.t_ref_degc;
  c.gyr_caltemp_degc = p.t_ref_degc;
  return c;
}

void px4_apply(const Px4Cal &c, const double xa[3], const double xg[3], double temp_degc,
               double acc[3], double gyr[3]) {
  const double d = clampd(temp_degc, c.t_min_degc, c.t_max_degc) - c.t_ref_degc;
  for (int i = 0; i < 3; ++i) {
    const double ta =
        c.acc_tc[0][i] + d * (c.acc_tc[1][i] + d * (c.acc_tc[2][i] + d * c.acc_tc[3][i]));
    const double tg =
        c.gyr_tc[0][i] + d * (c.gyr_tc[1][i] + d * (c.gyr_tc[2][i] + d * c.gyr_tc[3][i]));
    acc[i] = (xa[i] - ta - c.acc_off[i]) * c.acc_scale[i];
    gyr[i] = xg[i] - tg - c.gyr_off[i];
  }
}

void ardupilot_apply(const ArduPilotCal &c, const double xa[3], const double xg[3],
                     double temp_degc, double acc[3], double gyr[3]) {
  const double t = clampd(temp_degc, c.t_min_degc, c.t_max_degc);
  const double ta = clampd(c.acc_caltemp_degc, c.t_min_degc, c.t_max_degc);
  const double tg = clampd(c.gyr_caltemp_degc, c.t_min_degc, c.t_max_degc);
  auto poly = [](const double k[3][3], int i, double u) {
    return (k[0][i] + (k[1][i] + k[2][i] * u) * u) * u / kArduPilotTcalScale;
  };
  for (int i = 0; i < 3; ++i) {
    const double va = xa[i] - poly(c.acc_tcal, i, t - kArduPilotTref_degc) +
                      poly(c.acc_tcal, i, ta - kArduPilotTref_degc);
    const double vg = xg[i] - poly(c.gyr_tcal, i, t - kArduPilotTref_degc) +
                      poly(c.gyr_tcal, i, tg - kArduPilotTref_degc);
    acc[i] = (va - c.acc_off[i]) * c.acc_scale[i];
    gyr[i] = vg - c.gyr_off[i];
  }
}

namespace {

struct Acc {
  double sa = 0, sg = 0;
  Residual r;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  void add(const sc_params_t &p, Target t, const Px4Cal &px, const ArduPilotCal &ap,
           const double ra[3], const double rg[3], double temp) {
    double ca[3], cg[3], ta[3], tg[3];
    sc_ref_compensate(&p, ra, rg, temp, ca, cg);
    // Our output and the driver's input, both in the board frame.
    const Eigen::Vector3d oav = R * Eigen::Vector3d(ca[0], ca[1], ca[2]);
    const Eigen::Vector3d ogv = R * Eigen::Vector3d(cg[0], cg[1], cg[2]);
    const Eigen::Vector3d xav = R * Eigen::Vector3d(ra[0], ra[1], ra[2]) * p.acc.lsb_weight;
    const Eigen::Vector3d xgv = R * Eigen::Vector3d(rg[0], rg[1], rg[2]) * p.gyr.lsb_weight;
    const double oa[3] = {oav(0), oav(1), oav(2)}, og[3] = {ogv(0), ogv(1), ogv(2)};
    const double xa[3] = {xav(0), xav(1), xav(2)}, xg[3] = {xgv(0), xgv(1), xgv(2)};
    if (t == Target::Px4)
      px4_apply(px, xa, xg, temp, ta, tg);
    else
      ardupilot_apply(ap, xa, xg, temp, ta, tg);
    const double ea =
        std::sqrt((ta[0] - oa[0]) * (ta[0] - oa[0]) + (ta[1] - oa[1]) * (ta[1] - oa[1]) +
                  (ta[2] - oa[2]) * (ta[2] - oa[2]));
    const double eg =
        std::sqrt((tg[0] - og[0]) * (tg[0] - og[0]) + (tg[1] - og[1]) * (tg[1] - og[1]) +
                  (tg[2] - og[2]) * (tg[2] - og[2]));
    sa += ea * ea;
    sg += eg * eg;
    r.acc_max_mps2 = std::max(r.acc_max_mps2, ea);
    r.gyr_max_rad_s = std::max(r.gyr_max_rad_s, eg);
    ++r.n;
  }
  Residual done() {
    if (r.n) {
      r.acc_rms_mps2 = std::sqrt(sa / static_cast<double>(r.n));
      r.gyr_rms_rad_s = std::sqrt(sg / static_cast<double>(r.n));
    }
    return r;
  }
};

}  // namespace

Residual residual_grid(const sc_params_t &p, Target t, const SensorRotation &rot,
                       bool fold_field_bias) {
  const Px4Cal px = to_px4(p, rot);
  const ArduPilotCal ap = to_ardupilot(p, rot, fold_field_bias);
  Acc acc;
  acc.R = mat(rot.r);
  acc.r.where =
      "synthetic grid: 1 g in 26 directions x rates 0 and 1 rad/s about each axis x "
      "temperatures T_min..T_max every 5 degC";
  const Eigen::Matrix3d ma_inv = mat(p.acc.m).inverse(), mg_inv = mat(p.gyr.m).inverse();
  const Eigen::Matrix3d G = mat(p.g_sens_rad_s_per_mps2);
  // T_min..T_max every 5 degC, bounded by a count (never a loop on a double): a range the JSON
  // reader let through is < 256 degC (52 points); anything wider or not finite is refused here too.
  constexpr int kMaxTemps = 64;
  const double span = p.t_max_degc - p.t_min_degc;
  if (!std::isfinite(span) || !(span >= 0) || span > 5.0 * (kMaxTemps - 1))
    throw Error("export: temperature range " + std::to_string(p.t_min_degc) + ".." +
                std::to_string(p.t_max_degc) + " degC is not a calibrated range");
  const int n_steps = static_cast<int>(std::ceil(span / 5.0));
  std::vector<double> temps;
  temps.reserve(static_cast<std::size_t>(n_steps) + 1);
  for (int k = 0; k < n_steps; ++k) temps.push_back(p.t_min_degc + 5.0 * k);
  temps.push_back(p.t_max_degc);
  const double g = kStandardGravity_mps2;
  for (double T : temps) {
    const double dT = clampd(T, p.t_min_degc, p.t_max_degc) - p.t_ref_degc;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          if (!dx && !dy && !dz) continue;
          Eigen::Vector3d f(dx, dy, dz);
          f *= g / f.norm();
          for (int ra = -1; ra < 3; ++ra) {
            Eigen::Vector3d w = Eigen::Vector3d::Zero();
            if (ra >= 0) w(ra) = 1.0;
            // Invert the model (sc/params.h) to the raw counts that give f and w.
            Eigen::Vector3d va, vg;
            for (int i = 0; i < 3; ++i) {
              const double sfa = 1 + p.acc.scale_tc[i][0] * dT + p.acc.scale_tc[i][1] * dT * dT;
              const double sfg = 1 + p.gyr.scale_tc[i][0] * dT + p.gyr.scale_tc[i][1] * dT * dT;
              va(i) = f(i) / sfa;
              vg(i) = (w(i) + p.field_bias_rad_s[i]) / sfg;
            }
            Eigen::Vector3d ua = ma_inv * va, ug = mg_inv * vg + G * f;
            // K2: the u with u - K2 u^2 = n; G2 on the products of f (sc/params.h).
            for (int i = 0; i < 3; ++i) {
              const double k2 = p.acc_k2_s2_per_m[i];
              ua(i) = 2.0 * ua(i) / (1.0 + std::sqrt(std::max(0.0, 1.0 - 4.0 * k2 * ua(i))));
              const double *c2 = p.g_sens2_rad_s_per_mps2sq[i];
              ug(i) += c2[0] * f(0) * f(0) + c2[1] * f(1) * f(1) + c2[2] * f(2) * f(2) +
                       c2[3] * f(0) * f(1) + c2[4] * f(0) * f(2) + c2[5] * f(1) * f(2);
            }
            double rawa[3], rawg[3];
            for (int i = 0; i < 3; ++i) {
              const double *ca = p.acc.bias[i], *cg = p.gyr.bias[i];
              rawa[i] =
                  (ua(i) + ca[0] + dT * (ca[1] + dT * (ca[2] + dT * ca[3]))) / p.acc.lsb_weight;
              rawg[i] =
                  (ug(i) + cg[0] + dT * (cg[1] + dT * (cg[2] + dT * cg[3]))) / p.gyr.lsb_weight;
            }
            acc.add(p, t, px, ap, rawa, rawg, T);
          }
        }
  }
  return acc.done();
}

Residual residual_session(const sc_params_t &p, Target t, const sc::Session &s,
                          const SensorRotation &rot, bool fold_field_bias) {
  const Px4Cal px = to_px4(p, rot);
  const ArduPilotCal ap = to_ardupilot(p, rot, fold_field_bias);
  Acc acc;
  acc.R = mat(rot.r);
  acc.r.where = "session " + s.source;
  const double fa =
      s.acc_unit == AccUnit::Lsb ? 1.0 : acc_unit_to_mps2(s.acc_unit) / p.acc.lsb_weight;
  const double fg =
      s.gyr_unit == GyrUnit::Lsb ? 1.0 : gyr_unit_to_rad_s(s.gyr_unit) / p.gyr.lsb_weight;
  for (const auto &smp : s.samples) {
    const double ra[3] = {smp.acc[0] * fa, smp.acc[1] * fa, smp.acc[2] * fa};
    const double rg[3] = {smp.gyr[0] * fg, smp.gyr[1] * fg, smp.gyr[2] * fg};
    acc.add(p, t, px, ap, ra, rg, s.has_temp ? smp.temp_degc : p.t_ref_degc);
  }
  if (!acc.r.n) throw Error(s.source + ": no samples");
  return acc.done();
}

namespace {

// Largest off-diagonal term of a matrix, for the "cannot represent" lines.
double max_offdiag(const Eigen::Matrix3d &m) {
  double v = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (i != j) v = std::max(v, std::fabs(m(i, j)));
  return v;
}
double max_abs(const double m[3][3]) {
  double v = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) v = std::max(v, std::fabs(m[i][j]));
  return v;
}
double max_scale_tc(const sc_triad_params_t &t) {
  double v = 0;
  for (int i = 0; i < 3; ++i)
    v = std::max({v, std::fabs(t.scale_tc[i][0]), std::fabs(t.scale_tc[i][1])});
  return v;
}
double max_abs3(const double v[3]) {
  return std::max({std::fabs(v[0]), std::fabs(v[1]), std::fabs(v[2])});
}

std::string rotation_label(const SensorRotation &r) {
  std::string s = r.px4_name;
  if (!r.ardupilot_name.empty()) s += " / " + r.ardupilot_name;
  return s + " (" + std::to_string(r.id) + ")";
}

void header(std::ostringstream &o, Target t, const sc_params_t &p, const ExportOptions &opt,
            const std::vector<Residual> &res) {
  const char *target = t == Target::Px4 ? "PX4" : "ArduPilot";
  const Eigen::Matrix3d R = mat(opt.rotation.r);
  o << "# strapcal export for " << target << ", sensor slot " << target_instance(t, opt) << "\n";
  o << "# parameters: " << (opt.source.empty() ? "(memory)" : opt.source) << ", serial \""
    << sc::serial_string(p) << "\", calibration id " << p.cal_id << "\n";
  o << "# calibrated temperature range " << text::g(p.t_min_degc, 9) << " .. "
    << text::g(p.t_max_degc, 9) << " degC, T_ref " << text::g(p.t_ref_degc, 9) << " degC\n";
  o << "# driver (chip-to-board) rotation: " << rotation_label(opt.rotation)
    << "; the values below are in the board frame, after it\n";
  o << "#\n# What " << target << " cannot represent (left out of this file):\n";
  o << "#  - accelerometer non-orthogonality (largest off-diagonal of R M_a R^T: "
    << text::g(max_offdiag(R * mat(p.acc.m) * R.transpose()), 9) << ")\n";
  o << "#  - gyro misalignment (largest off-diagonal of R M_g R^T: "
    << text::g(max_offdiag(R * mat(p.gyr.m) * R.transpose()), 9) << ")\n";
  o << "#  - gyro scale factors (" << target << " has no gyro scale; M_g diagonal "
    << text::g(p.gyr.m[0][0], 9) << " " << text::g(p.gyr.m[1][1], 9) << " "
    << text::g(p.gyr.m[2][2], 9) << ")\n";
  o << "#  - gyro g-sensitivity (largest |G|: " << text::g(max_abs(p.g_sens_rad_s_per_mps2), 9)
    << " rad/s per m/s^2)\n";
  o << "#  - accelerometer nonlinearity K2 (largest |K2|: " << text::g(k2_max_abs(p), 9)
    << " per m/s^2) and quadratic gyro g-sensitivity G2 (largest gain: "
    << text::g(g2_max_gain(p), 9) << " rad/s per (m/s^2)^2)\n";
  o << "#  - temperature dependence of the scale factors (largest |s1|, |s2|: acc "
    << text::g(max_scale_tc(p.acc), 9) << ", gyro " << text::g(max_scale_tc(p.gyr), 9) << ")\n";
  if (t == Target::ArduPilot && opt.ardupilot_keep_gyro_cal)
    o << "#  - the in-field gyro bias (largest |b_field| "
      << text::g(max_abs3(p.field_bias_rad_s), 9)
      << " rad/s): not folded in, start-up gyro calibration kept\n";
  o << "# Residual error this leaves (target's output minus the full strapcal model rotated "
       "into the board frame;\n# it assumes the device ids match, see the notes):\n";
  for (const auto &r : res) {
    char b[512];
    std::snprintf(b, sizeof b,
                  "#  %s (%zu states):\n#    acc rms %.4g max %.4g m/s^2 (max %.3g mg); gyro "
                  "rms %.4g max %.4g rad/s (max %.3g deg/s)\n",
                  r.where.c_str(), r.n, r.acc_rms_mps2, r.acc_max_mps2,
                  r.acc_max_mps2 / (1e-3 * kStandardGravity_mps2), r.gyr_rms_rad_s, r.gyr_max_rad_s,
                  r.gyr_max_rad_s * 180.0 / kPi);
    o << b;
  }
  for (const auto &w : export_warnings(t, p, opt)) o << "# NOTE: " << w << "\n";
  o << "#\n";
}

}  // namespace

int target_instance(Target t, const ExportOptions &o) {
  if (t == Target::Px4) {
    const int i = o.instance < 0 ? 0 : o.instance;
    if (i > 3)
      throw Error("PX4 has sensor slots 0..3 (CAL_ACC0..3, TC_A0..3), not " + std::to_string(i));
    return i;
  }
  const int i = o.instance < 0 ? 1 : o.instance;
  if (i < 1 || i > 3)
    throw Error("ArduPilot IMU slots are 1..3 (INS_ACC, INS_ACC2, INS_ACC3), not " +
                std::to_string(i));
  return i;
}

int ardupilot_imu_count(const ExportOptions &o) {
  const int i = target_instance(Target::ArduPilot, o);
  if (o.ap_imu_count < 0 || o.ap_imu_count > 3)
    throw Error("--ap-imus: ArduPilot has 1..3 IMUs, not " + std::to_string(o.ap_imu_count));
  if (o.ap_imu_count > 0 && o.ap_imu_count < i)
    throw Error("--ap-imus " + std::to_string(o.ap_imu_count) + " is less than the exported slot " +
                std::to_string(i) + " (--instance)");
  return o.ap_imu_count > 0 ? o.ap_imu_count : i;
}

std::string ardupilot_slot_params(int imu) {
  const std::string s = imu == 1 ? "" : std::to_string(imu);
  return "IMU " + std::to_string(imu) + ": INS_ACC" + s + "_ID, INS_ACC" + s + "OFFS_*, INS_ACC" +
         s + "SCAL_*, INS_GYR" + s + "_ID";
}

std::vector<std::string> export_warnings(Target t, const sc_params_t &p, const ExportOptions &o) {
  std::vector<std::string> w;
  const int i = target_instance(t, o);
  if (t == Target::Px4) {
    const std::string a = std::to_string(i);
    if (!o.acc_device_id)
      w.push_back("no accelerometer device id (--acc-id): CAL_ACC" + a + "_ID and TC_A" + a +
                  "_ID are not written. PX4 uses the CAL_ACC* slot whose _ID equals the "
                  "sensor's device id and, when no slot matches, resets the sensor's calibration "
                  "(offsets 0, scales 1); it applies TC_A" +
                  a + "_* only when TC_A" + a +
                  "_ID matches. Set both to the sensor's device id by hand, or none of this "
                  "file's accelerometer terms apply.");
    if (!o.gyr_device_id)
      w.push_back("no gyro device id (--gyro-id): CAL_GYRO" + a + "_ID and TC_G" + a +
                  "_ID are not written; PX4 applies CAL_GYRO" + a + "_* and TC_G" + a +
                  "_* only when they equal the gyro's device id (set them by hand).");
  } else {
    const std::string s = i == 1 ? "" : std::to_string(i);
    if (!o.acc_device_id || !o.gyr_device_id)
      w.push_back("device ids not given (--acc-id / --gyro-id): INS_ACC" + s + "_ID / INS_GYR" + s +
                  "_ID are not written. ArduPilot arms only when every accelerometer it "
                  "detects has a saved id equal to the detected one and non-zero offsets "
                  "(otherwise \"PreArm: 3D Accel calibration needed\"; gyros likewise, "
                  "\"PreArm: Gyros not calibrated\"): keep the ids already on the vehicle for "
                  "IMU " +
                  std::to_string(i) + ", or give them, and check that IMU " + std::to_string(i) +
                  " is the sensor calibrated here.");
    const int count = ardupilot_imu_count(o);
    if (count > 1) {
      std::string others;
      for (int k = 1; k <= count; ++k)
        if (k != i) others += (others.empty() ? "" : ", ") + ardupilot_slot_params(k);
      w.push_back("the board has " + std::to_string(count) + " IMUs and this file calibrates IMU " +
                  std::to_string(i) +
                  " only: ArduPilot will not arm (\"PreArm: 3D Accel "
                  "calibration needed\") until every other IMU has its saved id and offsets (" +
                  others +
                  "): export each from its own calibration, or calibrate them on the "
                  "vehicle, or leave the unused ones out with INS_ENABLE_MASK.");
    }
    if (o.ardupilot_keep_gyro_cal) {
      char b[160];
      std::snprintf(b, sizeof b, "%.3g", max_abs3(p.field_bias_rad_s));
      w.push_back(std::string("INS_GYR_CAL is left as on the vehicle: with 1 (the default, "
                              "start-up calibration) ArduPilot re-measures INS_GYR*OFFS_* and "
                              "INS_GYR*_CALTEMP at every boot, replacing the offsets written "
                              "here; the in-field gyro bias (largest ") +
                  b + " rad/s) is not folded in.");
    }
  }
  for (auto &n : nonlinear_notes(p, t == Target::Px4 ? "PX4" : "ArduPilot")) w.push_back(n);
  return w;
}

std::string export_px4(const sc_params_t &p, const ExportOptions &opt,
                       const std::vector<Residual> &res) {
  const Px4Cal c = to_px4(p, opt.rotation);
  const std::string n = std::to_string(target_instance(Target::Px4, opt));
  std::ostringstream o;
  header(o, Target::Px4, p, opt, res);
  o << "# PX4 applies acc = CAL_ACC" << n << "_xSCALE * (x - TC(T) - CAL_ACC" << n
    << "_xOFF), gyro = x - TC(T) - CAL_GYRO" << n
    << "_xOFF,\n# TC(T) = X0 + X1 d + X2 d^2 + X3 d^3, d = clamp(T, TMIN, TMAX) - TREF; "
       "X0 = 0, the constant term\n# is in CAL_*_xOFF. Units m/s^2 and rad/s. The in-field gyro "
       "bias is folded into CAL_GYRO"
    << n << "_xOFF.\n# Then PX4 rotates by SENS_BOARD_ROT (board to vehicle), set by hand.\n";
  if (opt.acc_device_id || opt.gyr_device_id) o << "# device ids from " << opt.id_source << "\n";
  if (opt.qgc_sysid < 1 || opt.qgc_sysid > 255 || opt.qgc_compid < 1 || opt.qgc_compid > 255)
    throw Error("--sysid and --compid must be MAVLink ids 1..255");
  o << "# QGroundControl loads this file only onto a vehicle whose MAV_SYS_ID is " << opt.qgc_sysid
    << " (the Vehicle-Id column;\n# --sysid), into its component " << opt.qgc_compid
    << " (--compid; 1 is the autopilot).\n";
  o << "#\n# Vehicle-Id\tComponent-Id\tName\tValue\tType\n";
  const std::string ids = std::to_string(opt.qgc_sysid) + "\t" + std::to_string(opt.qgc_compid);
  auto f = [&](const std::string &name, double v) {
    o << ids << "\t" << name << "\t" << text::g(v, 9) << "\t9\n";
  };
  auto i32 = [&](const std::string &name, long long v) {
    o << ids << "\t" << name << "\t" << v << "\t6\n";
  };
  const char *ax = "XYZ";
  if (opt.acc_device_id) i32("CAL_ACC" + n + "_ID", opt.acc_device_id);
  for (int i = 0; i < 3; ++i) f("CAL_ACC" + n + "_" + ax[i] + "OFF", c.acc_off[i]);
  for (int i = 0; i < 3; ++i) f("CAL_ACC" + n + "_" + ax[i] + "SCALE", c.acc_scale[i]);
  if (opt.gyr_device_id) i32("CAL_GYRO" + n + "_ID", opt.gyr_device_id);
  for (int i = 0; i < 3; ++i) f("CAL_GYRO" + n + "_" + ax[i] + "OFF", c.gyr_off[i]);
  for (int g = 0; g < 2; ++g) {
    const std::string pre = g ? "TC_G" : "TC_A";
    const std::uint32_t id = g ? opt.gyr_device_id : opt.acc_device_id;
    i32(pre + "_ENABLE", 1);
    if (id) i32(pre + n + "_ID", id);
    f(pre + n + "_TREF", c.t_ref_degc);
    f(pre + n + "_TMIN", c.t_min_degc);
    f(pre + n + "_TMAX", c.t_max_degc);
    for (int k = 0; k < 4; ++k)
      for (int i = 0; i < 3; ++i)
        f(pre + n + "_X" + std::to_string(k) + "_" + std::to_string(i),
          g ? c.gyr_tc[k][i] : c.acc_tc[k][i]);
  }
  return o.str();
}

std::string export_ardupilot(const sc_params_t &p, const ExportOptions &opt,
                             const std::vector<Residual> &res) {
  const bool fold = !opt.ardupilot_keep_gyro_cal;
  const ArduPilotCal c = to_ardupilot(p, opt.rotation, fold);
  const int imu = target_instance(Target::ArduPilot, opt);
  // IMU 1 has no number in most names (INS_ACCOFFS_X, INS_ACC_ID), IMU 2 and 3 do
  // (INS_ACC2OFFS_X, INS_ACC2_ID); CALTEMP and TCAL always carry it (INS_ACC1_CALTEMP).
  const std::string s = imu == 1 ? "" : std::to_string(imu), n = std::to_string(imu);
  std::ostringstream o;
  header(o, Target::ArduPilot, p, opt, res);
  o << "# ArduPilot applies, after the sensor rotation: v = x - P(T - 35) + P(CALTEMP - 35), "
       "acc = INS_ACC"
    << s << "SCAL * (v - INS_ACC" << s << "OFFS),\n# gyro = v - INS_GYR" << s
    << "OFFS; P(u) = (C1 u + C2 u^2 + C3 u^3) * 1e-6 with C_k = INS_TCAL" << n
    << "_ACCk_* / GYRk_*\n# (stored x1e6, no constant term, fixed 35 degC reference), T clamped "
       "to INS_TCAL"
    << n
    << "_TMIN..TMAX. Our bias polynomial\n# about T_ref is re-expanded about 35 degC; CALTEMP = "
       "T_ref, so the offsets are the biases at T_ref. Then\n# ArduPilot rotates by "
       "AHRS_ORIENTATION (board to vehicle), set by hand.\n";
  if (fold)
    o << "# The in-field gyro bias is folded into INS_GYR" << s
      << "OFFS, so INS_GYR_CAL is set to 0 (never): the start-up\n# calibration (1, the default) "
         "would replace INS_GYR*OFFS and INS_GYR*_CALTEMP at every boot. INS_GYR_CAL\n# applies "
         "to every IMU of the vehicle.\n";
  if (p.t_min_degc < -70 || p.t_max_degc > 80)
    o << "# NOTE: ArduPilot documents INS_TCALn_TMIN/TMAX for -70..80 degC.\n";
  if (opt.acc_device_id || opt.gyr_device_id) o << "# device ids from " << opt.id_source << "\n";
  o << "# ArduPilot arms only when every IMU it detects has a saved id and offsets "
       "(AP_InertialSensor::accel_calibrated_ok_all).\n# Slots this board needs calibrated "
       "(--ap-imus):\n";
  for (int k = 1; k <= ardupilot_imu_count(opt); ++k)
    o << "#  " << ardupilot_slot_params(k)
      << (k == imu ? (opt.acc_device_id && opt.gyr_device_id ? ": in this file"
                                                             : ": in this file, except the ids")
                   : ": NOT in this file")
      << "\n";
  o << "#\n";
  auto f = [&](const std::string &name, double v) { o << name << "," << text::g(v, 9) << "\n"; };
  auto u = [&](const std::string &name, long long v) { o << name << "," << v << "\n"; };
  const char *ax = "XYZ";
  if (opt.acc_device_id) u("INS_ACC" + s + "_ID", opt.acc_device_id);
  if (opt.gyr_device_id) u("INS_GYR" + s + "_ID", opt.gyr_device_id);
  for (int i = 0; i < 3; ++i) f("INS_ACC" + s + "OFFS_" + ax[i], c.acc_off[i]);
  for (int i = 0; i < 3; ++i) f("INS_ACC" + s + "SCAL_" + ax[i], c.acc_scale[i]);
  for (int i = 0; i < 3; ++i) f("INS_GYR" + s + "OFFS_" + ax[i], c.gyr_off[i]);
  if (fold) u("INS_GYR_CAL", 0);
  f("INS_ACC" + n + "_CALTEMP", c.acc_caltemp_degc);
  f("INS_GYR" + n + "_CALTEMP", c.gyr_caltemp_degc);
  u("INS_TCAL" + n + "_ENABLE", 1);
  f("INS_TCAL" + n + "_TMIN", c.t_min_degc);
  f("INS_TCAL" + n + "_TMAX", c.t_max_degc);
  for (int k = 0; k < 3; ++k)
    for (int i = 0; i < 3; ++i)
      f("INS_TCAL" + n + "_ACC" + std::to_string(k + 1) + "_" + ax[i], c.acc_tcal[k][i]);
  for (int k = 0; k < 3; ++k)
    for (int i = 0; i < 3; ++i)
      f("INS_TCAL" + n + "_GYR" + std::to_string(k + 1) + "_" + ax[i], c.gyr_tcal[k][i]);
  return o.str();
}

}  // namespace sc::exporter
