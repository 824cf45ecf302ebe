// Round trip: simulate a calibration session, fit it, export it for PX4 and ArduPilot (another
// slot, a 90 degree driver rotation), replay the session through the re-implemented autopilots
// (autopilot_reimpl.hpp) and compare: the file header's session residual is what the
// re-implementation measures against the full fitted model, and the replay equals the reduced
// model within float32 rounding on every sample.
#include <gtest/gtest.h>

#include "autopilot_reimpl.hpp"
#include "fit/fit.hpp"
#include "sim/sim.hpp"

namespace {

using namespace ap_reimpl;
using sc::exporter::Target;

// ---- the header's residual equals what this re-implementation measures; round trip ----------

// "acc rms A max B m/s^2 ...; gyro rms C max D rad/s" of the header line after `where`.
bool header_residual(const std::string &text, const std::string &where, double v[4]) {
  const auto at = text.find(where);
  if (at == std::string::npos) return false;
  const auto line = text.find("acc rms", at);
  return std::sscanf(text.c_str() + line,
                     "acc rms %lf max %lf m/s^2 (max %*f mg); gyro rms %lf "
                     "max %lf",
                     &v[0], &v[1], &v[2], &v[3]) == 4;
}

sc::fit::FitOptions options_for(const sc::sim::SimResult &r) {
  sc::fit::FitOptions o;
  o.g_mps2 = r.g_mps2;
  o.has_lat = true;
  o.lat_deg = r.lat_deg;
  o.acc_lsb_mps2 = r.truth.acc.lsb_weight;
  o.gyr_lsb_rad_s = r.truth.gyr.lsb_weight;
  return o;
}

template <class Vehicle>
Err replay(const sc_params_t &fitted, const sc::exporter::SensorRotation &rot, const sc::Session &s,
           const Vehicle &v, Err *vs_reduced) {
  const sc_params_t q = reduced_board_model(fitted, rot);
  Err e;
  for (const auto &smp : s.samples) {
    Vec xa, xg, ta, tg;
    double rba[3], rbg[3], oa[3], og[3], fa[3], fg[3], qa[3], qg[3];
    driver(fitted, rot, smp.acc, smp.gyr, xa, xg, rba, rbg);
    v.correct(xa, xg, static_cast<float>(smp.temp_degc), ta, tg);
    sc_ref_compensate(&fitted, smp.acc, smp.gyr, smp.temp_degc, oa, og);
    rot_vec(rot.r, oa, fa);
    rot_vec(rot.r, og, fg);
    e.add(ta, tg, fa, fg, xa, xg);
    sc_ref_compensate(&q, rba, rbg, smp.temp_degc, qa, qg);
    vs_reduced->add(ta, tg, qa, qg, xa, xg);
  }
  return e;
}

void expect_same(double header, double measured, double abs_floor, const char *what) {
  // The header prints 4 significant digits of a double-precision figure; this side computes in
  // float32: equal within the printed precision plus float32 rounding.
  EXPECT_NEAR(header, measured, 1e-3 * std::fabs(measured) + abs_floor) << what;
}

TEST(ExportAutopilot, RoundTripSimulateFitExportReplay) {
  sc::sim::Config cfg;
  cfg.rate_hz = 100;
  cfg.seed = 14;
  const sc_params_t truth = sc::sim::random_unit(14, cfg.sensor);
  const auto sim = sc::sim::simulate(truth, sc::sim::default_plan(), cfg);
  ASSERT_EQ(sim.session.acc_unit, sc::AccUnit::Lsb);
  const auto fr = sc::fit::fit_session(sim.session, options_for(sim));
  const sc_params_t &fitted = fr.params;
  for (Target t : {Target::Px4, Target::ArduPilot}) {
    const auto o = options(t == Target::Px4 ? 1 : 2, "ROTATION_YAW_90");
    const auto res = sc::exporter::residual_session(fitted, t, sim.session, o.rotation);
    const std::string text = t == Target::Px4 ? sc::exporter::export_px4(fitted, o, {res})
                                              : sc::exporter::export_ardupilot(fitted, o, {res});
    double h[4];
    ASSERT_TRUE(header_residual(text, "#  session", h)) << text.substr(0, 3000);
    Err vs_reduced;
    const Err e =
        t == Target::Px4
            ? replay(fitted, o.rotation, sim.session, Px4Vehicle{parse_px4(text), kAccId, kGyrId},
                     &vs_reduced)
            : replay(fitted, o.rotation, sim.session,
                     ArduPilotVehicle{parse_ardupilot(text), 2, 30.0f, {{0, 0, 0}}}, &vs_reduced);
    const char *name = t == Target::Px4 ? "px4" : "ardupilot";
    std::printf(
        "%s round trip on %zu samples: header acc rms %.4g max %.4g, gyro rms %.4g max "
        "%.4g; measured acc rms %.4g max %.4g, gyro rms %.4g max %.4g; vs reduced model "
        "%.2f / %.2f float32 units\n",
        name, e.n, h[0], h[1], h[2], h[3], e.acc_rms(), e.acc_max, e.gyr_rms(), e.gyr_max,
        vs_reduced.acc_max_ulp, vs_reduced.gyr_max_ulp);
    expect_same(h[0], e.acc_rms(), 2e-5, name);
    expect_same(h[1], e.acc_max, 2e-5, name);
    expect_same(h[2], e.gyr_rms(), 2e-6, name);
    expect_same(h[3], e.gyr_max, 2e-6, name);
    EXPECT_LT(vs_reduced.acc_max_ulp, 8.0) << name;
    EXPECT_LT(vs_reduced.gyr_max_ulp, 8.0) << name;
  }
}

}  // namespace
