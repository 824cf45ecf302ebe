// Exports (host/src/export): the PX4 and ArduPilot corrections reproduce our model exactly when
// the parameter set is representable (so the mappings and signs are right, including the
// re-expansion about ArduPilot's fixed 35 degC and its x1e6 coefficients), the residual of the
// terms they cannot hold is reported, and the file texts have the targets' shapes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <sstream>

#include "expect_error_code.hpp"
#include "export/export.hpp"
#include "io/error.hpp"
#include "sim/sim.hpp"

namespace {

using sc::exporter::Target;

// Diagonal scales, cubic biases about T_ref = 20 degC, a field bias: both targets hold this.
sc_params_t representable() {
  sc_params_t p;
  sc_params_identity(&p, 0.0047884, 0.00106526);
  p.t_ref_degc = 20;
  p.t_min_degc = -10;
  p.t_max_degc = 70;
  for (int i = 0; i < 3; ++i) {
    p.acc.m[i][i] = 1.0 + 0.01 * (i - 1);
    const double ca[4] = {0.1 * (i + 1), -2e-3, 3e-5, -4e-7};
    const double cg[4] = {0.01 * (i - 1), 1e-4, -2e-6, 5e-8};
    for (int k = 0; k < 4; ++k) p.acc.bias[i][k] = ca[k], p.gyr.bias[i][k] = cg[k];
    p.field_bias_rad_s[i] = 1e-3 * (i + 1);
  }
  return p;
}

TEST(Export, RepresentableSetIsExactInBothTargets) {
  const sc_params_t p = representable();
  for (Target t : {Target::Px4, Target::ArduPilot}) {
    const auto r = sc::exporter::residual_grid(p, t);
    EXPECT_GT(r.n, 1000u);
    EXPECT_LT(r.acc_max_mps2, 1e-9) << (t == Target::Px4 ? "px4" : "ardupilot");
    EXPECT_LT(r.gyr_max_rad_s, 1e-11) << (t == Target::Px4 ? "px4" : "ardupilot");
  }
}

// PX4 subtracts the thermal offset (TC_*): x equal to the bias at T gives zero output.
TEST(Export, Px4SignConvention) {
  const sc_params_t p = representable();
  const auto c = sc::exporter::to_px4(p);
  const double T = 47.0, d = T - p.t_ref_degc;
  double xa[3], xg[3], a[3], g[3];
  for (int i = 0; i < 3; ++i) {
    const double *ca = p.acc.bias[i], *cg = p.gyr.bias[i];
    xa[i] = ca[0] + ca[1] * d + ca[2] * d * d + ca[3] * d * d * d;
    xg[i] = cg[0] + cg[1] * d + cg[2] * d * d + cg[3] * d * d * d + p.field_bias_rad_s[i];
  }
  sc::exporter::px4_apply(c, xa, xg, T, a, g);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(a[i], 0.0, 1e-12);
    EXPECT_NEAR(g[i], 0.0, 1e-12);
    EXPECT_DOUBLE_EQ(c.acc_tc[0][i], 0.0);  // the constant term sits in CAL_ACC0_xOFF
    EXPECT_DOUBLE_EQ(c.acc_off[i], p.acc.bias[i][0]);
  }
}

// ArduPilot keeps C_k x1e6 about a fixed 35 degC, no constant term: a bias of 2e-3 (m/s^2)/K
// about 25 degC is C1 = 2000 and nothing else; b = 1e-5 (T - 25)^2 is, about 35 degC,
// 1e-5 u^2 + 2e-4 u + 1e-3: C1 = 200, C2 = 10.
TEST(Export, ArduPilotReexpansionAndScaling) {
  sc_params_t p;
  sc_params_identity(&p, 1e-3, 1e-4);
  p.acc.bias[0][1] = 2e-3;
  p.acc.bias[1][2] = 1e-5;
  const auto c = sc::exporter::to_ardupilot(p);
  EXPECT_NEAR(c.acc_tcal[0][0], 2000.0, 1e-9);
  EXPECT_NEAR(c.acc_tcal[1][0], 0.0, 1e-12);
  EXPECT_NEAR(c.acc_tcal[0][1], 200.0, 1e-9);
  EXPECT_NEAR(c.acc_tcal[1][1], 10.0, 1e-9);
  EXPECT_NEAR(c.acc_tcal[2][1], 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(c.acc_caltemp_degc, 25.0);
  const std::string txt = sc::exporter::export_ardupilot(p, {}, {});
  EXPECT_NE(txt.find("\nINS_TCAL1_ACC1_X,2000\n"), std::string::npos) << txt;
  EXPECT_NE(txt.find("\nINS_TCAL1_ACC2_Y,10\n"), std::string::npos);
  EXPECT_NE(txt.find("\nINS_TCAL1_ENABLE,1\n"), std::string::npos);
  EXPECT_NE(txt.find("\nINS_ACC1_CALTEMP,25\n"), std::string::npos);
}

// Out of the range both targets clamp like our model.
TEST(Export, ClampedTemperatureAgrees) {
  const sc_params_t p = representable();
  const auto px = sc::exporter::to_px4(p);
  const auto ap = sc::exporter::to_ardupilot(p);
  const double ra[3] = {100, -2000, 2100}, rg[3] = {5, -7, 30};
  for (double T : {-30.0, 95.0}) {
    double oa[3], og[3], a1[3], g1[3], a2[3], g2[3];
    sc_ref_compensate(&p, ra, rg, T, oa, og);
    double xa[3], xg[3];
    for (int i = 0; i < 3; ++i) xa[i] = ra[i] * p.acc.lsb_weight, xg[i] = rg[i] * p.gyr.lsb_weight;
    sc::exporter::px4_apply(px, xa, xg, T, a1, g1);
    sc::exporter::ardupilot_apply(ap, xa, xg, T, a2, g2);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(a1[i], oa[i], 1e-10);
      EXPECT_NEAR(a2[i], oa[i], 1e-10);
      EXPECT_NEAR(g1[i], og[i], 1e-12);
      EXPECT_NEAR(g2[i], og[i], 1e-12);
    }
  }
}

// What the targets cannot hold shows up as a residual of the expected size: 1 mrad of
// non-orthogonality leaves ~1e-3 g; a gyro scale of 1.002 leaves ArduPilot (no gyro scale)
// 2e-3 rad/s at 1 rad/s, and PX4 too (CAL_GYRO0 has no scale).
TEST(Export, UnrepresentableTermsLeaveAResidual) {
  sc_params_t p = representable();
  p.acc.m[1][0] = 1e-3;
  p.gyr.m[2][2] = 1.002;
  for (Target t : {Target::Px4, Target::ArduPilot}) {
    const auto r = sc::exporter::residual_grid(p, t);
    EXPECT_GT(r.acc_max_mps2, 0.5e-3 * 9.8);
    EXPECT_LT(r.acc_max_mps2, 1.5e-3 * 9.8);
    EXPECT_NEAR(r.gyr_max_rad_s, 2e-3, 2e-4);
  }
}

TEST(Export, SessionResidual) {
  const sc_params_t truth = sc::sim::random_unit(3);
  sc::sim::Config cfg;
  cfg.rate_hz = 50;
  const auto res = sc::sim::simulate(truth, sc::sim::static_plan(20.0), cfg);
  const auto r = sc::exporter::residual_session(truth, Target::Px4, res.session);
  EXPECT_EQ(r.n, res.session.samples.size());
  // A random unit has G and misalignment: a non-zero residual, bounded by the grid's.
  EXPECT_GT(r.gyr_max_rad_s, 0.0);
  const auto g = sc::exporter::residual_grid(truth, Target::Px4);
  EXPECT_LT(r.gyr_max_rad_s, 2 * g.gyr_max_rad_s);
}

TEST(Export, Px4FileShape) {
  const sc_params_t p = representable();
  sc::exporter::ExportOptions o;
  o.acc_device_id = 1310988;
  const std::string txt =
      sc::exporter::export_px4(p, o, {sc::exporter::residual_grid(p, Target::Px4)});
  std::istringstream is(txt);
  std::string line;
  int params = 0, tc = 0;
  while (std::getline(is, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string a, b, name, val, type;
    ASSERT_TRUE(static_cast<bool>(ls >> a >> b >> name >> val >> type)) << line;
    EXPECT_EQ(a, "1");
    EXPECT_TRUE(type == "9" || type == "6") << line;
    ++params;
    if (name.rfind("TC_A0_X", 0) == 0 || name.rfind("TC_G0_X", 0) == 0) ++tc;
  }
  EXPECT_EQ(tc, 24);
  // CAL_*, TC_x_ENABLE/TREF/TMIN/TMAX/X, and the accelerometer's CAL_ACC0_ID and TC_A0_ID
  EXPECT_EQ(params, 9 + 2 * (1 + 3 + 12) + 2);
  EXPECT_NE(txt.find("\tCAL_ACC0_ID\t1310988\t6"), std::string::npos);
  EXPECT_NE(txt.find("\tTC_A0_ID\t1310988\t6"), std::string::npos);
  EXPECT_EQ(txt.find("\tTC_G0_ID\t"), std::string::npos);  // unknown: not overwritten
  EXPECT_EQ(txt.find("\tCAL_GYRO0_ID\t"), std::string::npos);
  EXPECT_NE(txt.find("# NOTE: no gyro device id"), std::string::npos);
  EXPECT_NE(txt.find("gyro scale factors (PX4 has no gyro scale"), std::string::npos);
  EXPECT_NE(txt.find("cannot represent"), std::string::npos);
  EXPECT_NE(txt.find("g-sensitivity"), std::string::npos);
}

sc::noise::AllanResult allan_sample(const std::string &unit_acc) {
  sc::noise::AllanResult a;
  a.rate_hz = 200;
  a.n_samples = 100000;
  a.source = "mem";
  const char *names[6] = {"acc_x", "acc_y", "acc_z", "gyr_x", "gyr_y", "gyr_z"};
  for (int k = 0; k < 6; ++k) {
    sc::noise::AllanCurve c;
    c.name = names[k];
    c.unit = k < 3 ? unit_acc : "rad/s";
    for (double tau = 0.005; tau < 50; tau *= 2)
      c.points.push_back({tau, 1, 10, 1e-3 * (k + 1) / std::sqrt(tau), 50, 0, 0});
    c.terms.random_walk.found = true;
    c.terms.random_walk.value = 1e-3 * (k + 1);
    c.terms.rate_random_walk.found = k != 4;
    c.terms.rate_random_walk.value = 1e-5 * (k + 1);
    a.curves.push_back(c);
  }
  return a;
}

TEST(Export, KalibrYaml) {
  const std::string y = sc::exporter::export_kalibr(allan_sample("m/s^2"), {});
  EXPECT_NE(y.find("\naccelerometer_noise_density: 0.003 "), std::string::npos) << y;
  EXPECT_NE(y.find("\naccelerometer_random_walk: 3e-05 "), std::string::npos);
  EXPECT_NE(y.find("\ngyroscope_noise_density: 0.006 "), std::string::npos);
  // gyr_y has no visible random walk: bounded by the last point, sqrt(3/tau) adev, which is
  // larger here than the other axes' values, and said so.
  const double tau = 0.005 * std::pow(2.0, 13);
  const double bound = 5e-3 / std::sqrt(tau) * std::sqrt(3 / tau);
  char want[64];
  std::snprintf(want, sizeof want, "\ngyroscope_random_walk: %.9g ", bound);
  EXPECT_NE(y.find(want), std::string::npos) << want << y;
  EXPECT_NE(y.find("gyr_y <= "), std::string::npos);
  EXPECT_NE(y.find("(not visible: upper bound)"), std::string::npos);
  EXPECT_NE(y.find("\nupdate_rate: 200 "), std::string::npos);
  EXPECT_NE(y.find("\nrostopic: /imu0\n"), std::string::npos);
  EXPECT_ERROR_CODE(sc::exporter::export_kalibr(allan_sample("lsb"), {}), sc::ErrorCode::BadInput);
}

// An Allan result whose session had motions is refused unless forced, and the forced file
// says so; the motion note survives the CSV round trip that separates `allan` and `export`.
TEST(Export, KalibrRefusesASessionWithMotions) {
  auto a = allan_sample("m/s^2");
  a.motion = "5 rests in 5 orientations with 40.0 s of motion between them (static detector)";
  try {
    sc::exporter::export_kalibr(a, {});
    ADD_FAILURE() << "no refusal";
  } catch (const sc::Error &e) {
    EXPECT_NE(std::string(e.what()).find("had motions"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--force"), std::string::npos) << e.what();
  }
  sc::exporter::ExportOptions o;
  o.kalibr_force = true;
  const std::string y = sc::exporter::export_kalibr(a, o);
  EXPECT_NE(y.find("# WARNING: written with --force"), std::string::npos);
  const auto back = sc::noise::allan_from_csv(sc::noise::allan_to_csv(a), "mem.csv");
  EXPECT_EQ(back.motion, a.motion);
  EXPECT_TRUE(sc::noise::allan_from_csv(sc::noise::allan_to_csv(allan_sample("m/s^2")), "m")
                  .motion.empty());
}

}  // namespace
