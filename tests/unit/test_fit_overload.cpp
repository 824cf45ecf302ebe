// The host side of overload (fit/overload.hpp): rests within the overload hold after a
// saturated input are found, trimmed in the fit and named in its warnings and in inspect.
#include <gtest/gtest.h>

#include <string>

#include "fit/fit.hpp"
#include "fit/inspect.hpp"
#include "fit/overload.hpp"
#include "sim/sim.hpp"

namespace {

bool has(const std::vector<std::string> &v, const std::string &what) {
  for (const auto &s : v)
    if (s.find(what) != std::string::npos) return true;
  return false;
}

sc::Session session_of(std::size_t n) {
  sc::Session s;
  s.samples.resize(n);
  for (std::size_t i = 0; i < n; ++i) s.samples[i].t_s = 0.01 * static_cast<double>(i);
  return s;
}

}  // namespace

TEST(Overload, RestsWithinTheHoldAfterASaturatedSample) {
  const sc::Session s = session_of(1000);
  sc::fit::Detection d;
  d.acc_saturated.assign(1000, 0);
  d.gyr_saturated.assign(1000, 0);
  d.statics = {{0, 100}, {200, 400}, {420, 600}, {800, 1000}};
  d.gyr_saturated[190] = 1;  // 0.10 s before rest 1
  d.acc_saturated[415] = 1;  // 0.05 s before rest 2
  d.n_saturated = d.n_acc_saturated = 1;
  const auto ov = sc::fit::rests_in_overload_hold(s, d, 0.205);
  ASSERT_EQ(ov.size(), 2u);
  EXPECT_EQ(ov[0].index, 1u);
  EXPECT_NEAR(ov[0].since_s, 0.10, 1e-9);
  EXPECT_EQ(ov[0].clear, 211u);  // the first sample 0.205 s or more after sample 190
  EXPECT_EQ(ov[1].index, 2u);
  EXPECT_EQ(ov[1].clear, 436u);
  EXPECT_TRUE(sc::fit::rests_in_overload_hold(s, d, 0.05).size() == 1u);
  EXPECT_TRUE(sc::fit::rests_in_overload_hold(s, d, 0.0).empty());
}

TEST(Overload, FitTrimsAndSaysSoInspectToo) {
  // A 60 deg/s gyro: the faster turns of the default plan saturate it.
  sc::sim::Config cfg;
  cfg.seed = 31;
  cfg.sensor.gyr_range_dps = 60;
  const auto sim =
      sc::sim::simulate(sc::sim::random_unit(31, cfg.sensor), sc::sim::default_plan(), cfg);
  ASSERT_GT(sim.saturated_samples, 0u);
  sc::fit::FitOptions o;
  o.has_lat = true;
  o.lat_deg = cfg.lat_deg;
  o.acc_lsb_mps2 = sim.truth.acc.lsb_weight;
  o.gyr_lsb_rad_s = sim.truth.gyr.lsb_weight;
  o.overload_hold_s = 1.0;
  const auto r = sc::fit::fit_session(sim.session, o);
  EXPECT_TRUE(has(r.warnings, "overload: ")) << "no overload warning";
  const auto in = sc::fit::inspect_session(sim.session, o);
  EXPECT_TRUE(has(in.findings, "within the overload hold"));
  o.overload_hold_s = 0;
  const auto r0 = sc::fit::fit_session(sim.session, o);
  EXPECT_FALSE(has(r0.warnings, "overload: "));
}
