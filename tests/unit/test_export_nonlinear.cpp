// What PX4, ArduPilot and Kalibr cannot carry of the accelerometer K2 and the gyro G2
// (export/nonlinear.cpp): named in the file header and the warnings, with the error it leaves,
// and that error seen in the residual grid.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "export/export.hpp"

namespace {

using sc::exporter::Target;
constexpr double kG = 9.80665;

sc_params_t unit_with(double k2_mg_per_g2, double g2_xx) {
  sc_params_t p;
  sc_params_identity(&p, 32.0 * kG / 65536.0, 4000.0 * M_PI / 180.0 / 65536.0);
  for (int i = 0; i < 3; ++i) p.acc_k2_s2_per_m[i] = (i == 1 ? -1 : 1) * k2_mg_per_g2 * 1e-3 / kG;
  p.g_sens2_rad_s_per_mps2sq[0][0] = g2_xx;
  return p;
}

bool has(const std::vector<std::string> &v, const std::string &what) {
  for (const auto &s : v)
    if (s.find(what) != std::string::npos) return true;
  return false;
}

}  // namespace

TEST(ExportNonlinear, NoNotesWithoutTheTerms) {
  const sc_params_t p = unit_with(0, 0);
  EXPECT_TRUE(sc::exporter::nonlinear_notes(p, "PX4").empty());
  EXPECT_EQ(sc::exporter::k2_max_abs(p), 0.0);
  EXPECT_EQ(sc::exporter::g2_max_gain(p), 0.0);
}

TEST(ExportNonlinear, K2NamedWithItsErrorAtOneGAndFullScale) {
  const sc_params_t p = unit_with(0.8, 0);
  const auto n = sc::exporter::nonlinear_notes(p, "PX4");
  ASSERT_EQ(n.size(), 1u);
  // 0.8 mg at 1 g; the full scale is 32767 counts of 16/32768 g: 16 g, 256 x 0.8 mg.
  EXPECT_NE(n[0].find("0.8 mg at 1 g"), std::string::npos) << n[0];
  EXPECT_NE(n[0].find("205 mg at the full scale"), std::string::npos) << n[0];
  sc::exporter::ExportOptions o;
  for (Target t : {Target::Px4, Target::ArduPilot}) {
    const auto w = sc::exporter::export_warnings(t, p, o);
    EXPECT_TRUE(has(w, "no accelerometer nonlinearity term")) << static_cast<int>(t);
    const auto r = sc::exporter::residual_grid(p, t);
    // The grid has gravity along each axis: the error there is K2 g^2 (plus K2^2 terms).
    EXPECT_NEAR(r.acc_max_mps2, 0.8e-3 * kG, 0.01 * 0.8e-3 * kG) << static_cast<int>(t);
    const std::string text = t == Target::Px4 ? sc::exporter::export_px4(p, o, {r})
                                              : sc::exporter::export_ardupilot(p, o, {r});
    EXPECT_NE(text.find("# NOTE: " + std::string(t == Target::Px4 ? "PX4" : "ArduPilot") +
                        " has no accelerometer nonlinearity term"),
              std::string::npos);
    EXPECT_NE(text.find("#  - accelerometer nonlinearity K2"), std::string::npos);
  }
  EXPECT_TRUE(has(sc::exporter::nonlinear_notes(p, "Kalibr"), "Kalibr has no accelerometer"));
}

TEST(ExportNonlinear, G2NamedAndItsErrorIsTheGridResidual) {
  const double g2 = 1e-6;  // (rad/s)/(m/s^2)^2 on gyro x, ax^2
  const sc_params_t p = unit_with(0, g2);
  EXPECT_NEAR(sc::exporter::g2_max_gain(p), g2, 1e-18);
  const auto n = sc::exporter::nonlinear_notes(p, "ArduPilot");
  ASSERT_EQ(n.size(), 1u);
  EXPECT_NE(n[0].find("quadratic gyro g-sensitivity"), std::string::npos);
  const auto r = sc::exporter::residual_grid(p, Target::ArduPilot);
  EXPECT_NEAR(r.gyr_max_rad_s, g2 * kG * kG, 1e-9 * g2 * kG * kG);
}
