// The fit's covariance blocks (fit/fit.hpp, CovarianceBlock): one per estimation stage, its
// diagonal the entries' sigma^2, symmetric and positive semi-definite; in the JSON output.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <map>

#include "fit/fit.hpp"
#include "fit/fit_output.hpp"
#include "sim/sim.hpp"

TEST(FitCovariance, BlocksMatchTheSigmasAndArePositive) {
  sc::sim::Config cfg;
  cfg.seed = 4;
  const auto sim = sc::sim::simulate(sc::sim::random_unit(4), sc::sim::default_plan(), cfg);
  sc::fit::FitOptions o;
  o.has_lat = true;
  o.lat_deg = cfg.lat_deg;
  o.acc_lsb_mps2 = sim.truth.acc.lsb_weight;
  o.gyr_lsb_rad_s = sim.truth.gyr.lsb_weight;
  const auto r = sc::fit::fit_session(sim.session, o);
  ASSERT_EQ(r.covariance.size(), 3u);
  std::map<std::string, double> sigma;
  for (const auto &e : r.entries)
    if (e.fitted) sigma[e.name] = e.sigma;
  std::size_t covered = 0;
  for (const auto &b : r.covariance) {
    const auto n = static_cast<Eigen::Index>(b.names.size());
    ASSERT_EQ(b.cov.size(), b.names.size() * b.names.size()) << b.stage;
    Eigen::MatrixXd C = Eigen::Map<const Eigen::MatrixXd>(b.cov.data(), n, n).transpose();
    EXPECT_LT((C - C.transpose()).cwiseAbs().maxCoeff(), 1e-12 * C.cwiseAbs().maxCoeff());
    EXPECT_GE(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(C).eigenvalues().minCoeff(),
              -1e-12 * C.diagonal().maxCoeff());
    for (Eigen::Index i = 0; i < n; ++i) {
      const std::string &name = b.names[static_cast<std::size_t>(i)];
      ASSERT_TRUE(sigma.count(name)) << name << " in " << b.stage << " is not a fitted entry";
      EXPECT_NEAR(std::sqrt(C(i, i)), sigma[name], 1e-9 * sigma[name]) << name;
      ++covered;
    }
  }
  EXPECT_EQ(covered, sigma.size());  // every fitted term is in one block
  const auto j = sc::fit::uncertainty_json(r);
  ASSERT_EQ(j["covariance"].size(), 3u);
  EXPECT_EQ(j["covariance"][0]["names"].size() * j["covariance"][0]["names"].size(),
            j["covariance"][0]["matrix_row_major"].size());
}
