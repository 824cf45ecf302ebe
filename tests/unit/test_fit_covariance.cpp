// The fit's covariance blocks (fit/fit.hpp, CovarianceBlock): one per estimation stage, its
// diagonal the entries' sigma^2, symmetric and positive semi-definite; in the JSON output.
// The gyro drift's whitening (fit/drift.hpp): the Kalman filter gives the dense Cholesky's
// L^-1 and log det.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <map>

#include "fit/drift.hpp"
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

// Chunks as a thermal session has them: poses of a few chunks 4-6 s apart, a long ramp of
// consecutive chunks, uneven white variances. Every term on (random walk, components, floor),
// and each alone: the filter's L^-1 X equals the Cholesky factor's solve, log det equal.
TEST(FitDrift, KalmanWhiteningIsTheCholeskySolve) {
  sc::fit::detail::DriftChunks c;
  double t = 7.0;
  int interval = 0;
  for (int pose = 0; pose < 12; ++pose, ++interval) {
    const int n = pose == 6 ? 40 : 1 + pose % 3;  // pose 6: a 200 s ramp
    for (int k = 0; k < n; ++k, t += 5.0) {
      c.t_s.push_back(t);
      c.interval.push_back(interval);
      c.white_var.push_back(1e-9 * (1.0 + 0.3 * ((k + pose) % 4)));
    }
    t += 4.0;
  }
  c.floor_var = 4e-10;
  const sc::fit::detail::DriftModel models[] = {
      {2.5e-12, 1.6e-11, 0.5}, {2.5e-12, 0, 0}, {0, 1.6e-11, 0}, {0, 0, 1}, {0, 0, 0}};
  const auto n = static_cast<Eigen::Index>(c.t_s.size());
  Eigen::MatrixXd X(n, 3);
  for (Eigen::Index i = 0; i < n; ++i)
    X.row(i) << std::sin(0.1 * static_cast<double>(i)), 1.0, static_cast<double>(i) * 1e-3;
  for (const auto &m : models) {
    const auto w = sc::fit::detail::drift_whitener(c, m);
    ASSERT_TRUE(w.ok);
    const Eigen::MatrixXd S = sc::fit::detail::drift_covariance(c, m);
    const Eigen::LLT<Eigen::MatrixXd> llt(S);
    ASSERT_EQ(llt.info(), Eigen::Success);
    const Eigen::MatrixXd ref = llt.matrixL().solve(X);
    const Eigen::MatrixXd got = w.whiten(X);
    EXPECT_LT((got - ref).norm(), 1e-9 * ref.norm()) << m.K2 << " " << m.comp_var;
    double logdet = 0;
    for (Eigen::Index i = 0; i < n; ++i) logdet += 2.0 * std::log(llt.matrixLLT()(i, i));
    EXPECT_NEAR(w.logdet, logdet, 1e-9 * std::abs(logdet));
  }
  // Times out of order: refused, not whitened wrongly.
  std::swap(c.t_s[3], c.t_s[4]);
  EXPECT_FALSE(sc::fit::detail::drift_whitener(c, models[0]).ok);
}
