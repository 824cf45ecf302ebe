// The check that matters for the PX4 and ArduPilot exports, on a grid: the file the export
// writes, applied by the re-implemented autopilots (autopilot_reimpl.hpp, which cites the
// sources and their order of operations), equals strapcal's model minus the terms the header
// lists as not representable, within float32 rounding; for every slot and several driver
// rotations. Also: what happens without device ids, with the start-up gyro calibration kept,
// and with the driver rotation ignored.
#include <gtest/gtest.h>

#include "autopilot_reimpl.hpp"
#include "io/error.hpp"
#include "sim/sim.hpp"

namespace {

using namespace ap_reimpl;
using sc::exporter::Target;

TEST(ExportAutopilot, Px4FileAppliedByPx4EqualsReducedModel) {
  const sc_params_t p = full_unit();
  for (const char *rot : {"ROTATION_NONE", "ROTATION_YAW_90", "ROTATION_ROLL_180_YAW_270",
                          "ROTATION_YAW_45", "ROTATION_PITCH_315"})
    for (int inst : {0, 2}) {
      const auto o = options(inst, rot);
      const std::string text = sc::exporter::export_px4(p, o, {});
      const Px4Vehicle v{parse_px4(text), kAccId, kGyrId};
      ASSERT_EQ(get(v.p, "CAL_ACC" + std::to_string(inst) + "_ID", 0), float(kAccId));
      ASSERT_EQ(get(v.p, "TC_G" + std::to_string(inst) + "_ID", 0), float(kGyrId));
      grid_check(p, o.rotation, v,
                 (std::string("px4 ") + rot + " slot " + std::to_string(inst)).c_str());
    }
}

TEST(ExportAutopilot, ArduPilotFileAppliedByArduPilotEqualsReducedModel) {
  const sc_params_t p = full_unit();
  for (const char *rot : {"None", "Yaw90", "Yaw90Roll180", "ROTATION_YAW_135"})
    for (int imu : {1, 2, 3}) {
      const auto o = options(imu, rot);
      const std::string text = sc::exporter::export_ardupilot(p, o, {});
      // The boot rest reading must not matter: INS_GYR_CAL is 0 in the file.
      const ArduPilotVehicle v{parse_ardupilot(text), imu, 31.0f, {{0.5f, -0.5f, 0.25f}}};
      ASSERT_EQ(get(v.p, "INS_GYR_CAL", 1), 0.0f);
      const std::string s = imu == 1 ? "" : std::to_string(imu);
      ASSERT_EQ(get(v.p, "INS_ACC" + s + "_ID", 0), float(kAccId));
      ASSERT_EQ(get(v.p, "INS_GYR" + s + "_ID", 0), float(kGyrId));
      ASSERT_EQ(get(v.p, "INS_TCAL" + std::to_string(imu) + "_ENABLE", 0), 1.0f);
      grid_check(p, o.rotation, v,
                 (std::string("ardupilot ") + rot + " IMU " + std::to_string(imu)).c_str());
    }
}

// Without a matching CAL_ACC<i>_ID PX4 resets the slot and skips TC: the file does not apply,
// and the export says so. Quantified here so the warning is about something real.
TEST(ExportAutopilot, Px4WithoutDeviceIdDoesNotApplyAndSaysSo) {
  const sc_params_t p = full_unit();
  sc::exporter::ExportOptions o;
  const std::string text = sc::exporter::export_px4(p, o, {});
  const Params fp = parse_px4(text);
  for (const char *n : {"CAL_ACC0_ID", "TC_A0_ID", "CAL_GYRO0_ID", "TC_G0_ID"})
    EXPECT_EQ(fp.count(n), 0u) << n;  // not written (the notes name them)
  EXPECT_NE(text.find("# NOTE: no accelerometer device id"), std::string::npos);
  EXPECT_NE(text.find("when no slot matches, resets the sensor's calibration"), std::string::npos);
  EXPECT_EQ(sc::exporter::export_warnings(Target::Px4, p, o).size(), 2u);
  const Px4Vehicle v{fp, kAccId, kGyrId};
  const double f[3] = {0, 0, -9.80665}, w[3] = {0, 0, 0};
  double ra[3], rg[3], rba[3], rbg[3];
  raw_for(p, f, w, 50.0, ra, rg);
  Vec xa, xg, ta, tg;
  driver(p, o.rotation, ra, rg, xa, xg, rba, rbg);
  v.correct(xa, xg, 50.0f, ta, tg);
  // The uncorrected bias is what the vehicle sees: far from the reduced model's ~0 rest rate.
  EXPECT_GT(std::fabs(tg.v[1]), 5e-3);
}

TEST(ExportAutopilot, ArduPilotKeepGyroCalDoesNotFoldAndWarns) {
  const sc_params_t p = full_unit();
  auto o = options(2, "None");
  o.ardupilot_keep_gyro_cal = true;
  const std::string text = sc::exporter::export_ardupilot(p, o, {});
  EXPECT_EQ(text.find("\nINS_GYR_CAL,"), std::string::npos);
  EXPECT_NE(text.find("# NOTE: INS_GYR_CAL is left as on the vehicle"), std::string::npos);
  // What the file holds is the reduced model without the field bias.
  const Params fp = parse_ardupilot(text);
  const sc_params_t q = reduced_board_model(p, o.rotation, false);
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(get(fp, std::string("INS_GYR2OFFS_") + "XYZ"[i], 0), q.gyr.bias[i][0], 1e-8);
}

TEST(ExportAutopilot, RotationNamesOfBothAutopilots) {
  const auto a = sc::exporter::rotation_by_name("ROTATION_ROLL_180_YAW_90");
  const auto b = sc::exporter::rotation_by_name("yaw90roll180");
  const auto c = sc::exporter::rotation_by_name("Roll180Yaw90");
  const auto d = sc::exporter::rotation_by_name("10");
  EXPECT_EQ(a.id, 10);
  EXPECT_EQ(b.id, 10);
  EXPECT_EQ(c.id, 10);
  EXPECT_EQ(d.id, 10);
  // ArduPilot's rotations.h: ROLL_180_YAW_90 swaps x and y and negates z.
  const double v[3] = {1, 2, 3};
  double out[3];
  rot_vec(a.r, v, out);
  EXPECT_EQ(out[0], 2);
  EXPECT_EQ(out[1], 1);
  EXPECT_EQ(out[2], -3);
  // YAW_90: x' = -y, y' = x.
  rot_vec(sc::exporter::rotation_by_name("Yaw90").r, v, out);
  EXPECT_EQ(out[0], -2);
  EXPECT_EQ(out[1], 1);
  EXPECT_THROW(sc::exporter::rotation_by_name("38"), sc::Error);
  EXPECT_THROW(sc::exporter::rotation_by_name("Yaw91"), sc::Error);
  for (const auto &r : sc::exporter::all_rotations()) {
    double det = r.r[0][0] * (r.r[1][1] * r.r[2][2] - r.r[1][2] * r.r[2][1]) -
                 r.r[0][1] * (r.r[1][0] * r.r[2][2] - r.r[1][2] * r.r[2][0]) +
                 r.r[0][2] * (r.r[1][0] * r.r[2][1] - r.r[1][1] * r.r[2][0]);
    EXPECT_NEAR(det, 1.0, 1e-12) << r.px4_name;
  }
}

// A 90 degree driver rotation ignored: the file written for ROTATION_NONE, loaded on a board
// whose driver rotates by 90 degrees, puts each axis' offset and scale on another axis. On a
// simulated unit of the default class this is far above what the right file leaves.
TEST(ExportAutopilot, IgnoringTheDriverRotationIsLarge) {
  const sc_params_t p = sc::sim::random_unit(14);
  const auto yaw90 = sc::exporter::rotation_by_name("ROTATION_YAW_90");
  const Px4Vehicle wrong{parse_px4(sc::exporter::export_px4(p, options(0, "None"), {})), kAccId,
                         kGyrId};
  const Px4Vehicle right{parse_px4(sc::exporter::export_px4(p, options(0, "Yaw90"), {})), kAccId,
                         kGyrId};
  double worst_wrong = 0, worst_right = 0;
  for (int d = 0; d < 27; ++d) {
    const int dx = d % 3 - 1, dy = (d / 3) % 3 - 1, dz = d / 9 - 1;
    if (!dx && !dy && !dz) continue;
    const double nrm = std::sqrt(double(dx * dx + dy * dy + dz * dz));
    const double f[3] = {9.80665 * dx / nrm, 9.80665 * dy / nrm, 9.80665 * dz / nrm};
    const double w[3] = {0, 0, 0};
    double ra[3], rg[3], rba[3], rbg[3], oa[3], og[3], fb[3];
    raw_for(p, f, w, p.t_ref_degc, ra, rg);
    Vec xa, xg, ta, tg, tra, trg;
    driver(p, yaw90, ra, rg, xa, xg, rba, rbg);
    wrong.correct(xa, xg, static_cast<float>(p.t_ref_degc), ta, tg);
    right.correct(xa, xg, static_cast<float>(p.t_ref_degc), tra, trg);
    sc_ref_compensate(&p, ra, rg, p.t_ref_degc, oa, og);
    rot_vec(yaw90.r, oa, fb);
    double ew = 0, er = 0;
    for (int i = 0; i < 3; ++i) {
      ew += (ta.v[i] - fb[i]) * (ta.v[i] - fb[i]);
      er += (tra.v[i] - fb[i]) * (tra.v[i] - fb[i]);
    }
    worst_wrong = std::max(worst_wrong, std::sqrt(ew));
    worst_right = std::max(worst_right, std::sqrt(er));
  }
  std::printf("rotation ignored: acc error up to %.3g m/s^2; with --rotation: %.3g m/s^2\n",
              worst_wrong, worst_right);
  EXPECT_GT(worst_wrong, 10 * worst_right);
  EXPECT_GT(worst_wrong, 0.1);
}

}  // namespace
