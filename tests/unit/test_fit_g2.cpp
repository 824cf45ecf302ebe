// The gyro's quadratic g-sensitivity G2 in the static stage (fit/stage_gyr_g2.cpp): fitted when
// its BIC says so (a large G2), held at 0 and named otherwise.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "fit_k2_cases.hpp"

namespace {

bool has_warning(const sc::fit::FitResult &r, const std::string &what) {
  for (const auto &w : r.warnings)
    if (w.find(what) != std::string::npos) return true;
  return false;
}

}  // namespace

TEST(FitG2, LargeG2IsFittedWithinItsSigmas) {
  sc::sim::NonlinearTruth nt;
  nt.gyr_g2_dph_per_g2 = 300;  // each term uniform in +-300 (deg/h)/g^2
  const auto c = sc::test::k2_case(91, nt);
  int n = 0;
  double z2 = 0;
  for (const auto &e : c.fit.entries)
    if (e.id.kind == sc::fit::ParamId::Kind::GSens2) {
      ASSERT_TRUE(e.fitted) << e.name << " held: the BIC should support a G2 this large: " << [&] {
        std::string w;
        for (const auto &x : c.fit.warnings) w += x + "\n";
        for (const auto &st : c.fit.stages) w += st.optimiser + "\n";
        return w;
      }();
      const double z = (e.value - sc::test::g2_tracefree(c.sim.truth, e.id.i, e.id.j)) / e.sigma;
      EXPECT_LT(std::fabs(z), 5.0) << e.name;
      z2 += z * z;
      ++n;
    }
  EXPECT_EQ(n, 18);
  EXPECT_LT(std::sqrt(z2 / n), 2.0);
  EXPECT_FALSE(has_warning(c.fit, "G2"));
}

TEST(FitG2, NoG2IsHeldAndNamed) {
  const auto c = sc::test::k2_case(92);
  for (const auto &e : c.fit.entries)
    if (e.id.kind == sc::fit::ParamId::Kind::GSens2) {
      EXPECT_FALSE(e.fitted) << e.name;
      EXPECT_EQ(e.value, 0.0);
    }
  EXPECT_TRUE(has_warning(c.fit, "quadratic g-sensitivity G2: 18 terms held at 0"));
}

TEST(FitG2, OptionsHoldBoth) {
  sc::sim::NonlinearTruth nt;
  nt.gyr_g2_dph_per_g2 = 300;
  sc_params_t truth = sc::sim::random_unit(93);
  sc::sim::add_nonlinear_truth(truth, 93, nt);
  sc::sim::Config cfg;
  cfg.seed = 1093;
  const auto sim = sc::sim::simulate(truth, sc::sim::default_plan(), cfg);
  auto o = sc::test::k2_fit_options(sim, cfg.lat_deg);
  o.fit_acc_k2 = false;
  o.fit_gyr_g2 = false;
  const auto r = sc::fit::fit_session(sim.session, o);
  for (const auto &e : r.entries) {
    if (e.id.kind == sc::fit::ParamId::Kind::GSens2 || e.id.kind == sc::fit::ParamId::Kind::AccK2) {
      EXPECT_FALSE(e.fitted) << e.name;
    }
  }
  EXPECT_TRUE(has_warning(r, "--no-k2"));
  EXPECT_TRUE(has_warning(r, "--no-g2"));
}
