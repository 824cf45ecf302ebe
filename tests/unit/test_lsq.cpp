// The least-squares solver's boundary with NLopt (fit/lsq.hpp): an exception thrown by the
// objective inside NLopt's C frames is carried out and rethrown unchanged, and the solver
// still solves a small problem.
#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>

#include "fit/lsq.hpp"
#include "io/error.hpp"

namespace {

using sc::fit::LsqOptions;
using sc::fit::LsqProblem;
using sc::fit::solve_lsq;

// r = (x0 - 3, 2 (x1 + 1)) with its Jacobian.
LsqProblem line_problem(int *calls, int throw_at, bool sc_error) {
  LsqProblem p;
  p.n_res = 2;
  p.n_par = 2;
  p.eval = [=](const Eigen::VectorXd &x, Eigen::VectorXd &r, Eigen::MatrixXd *J) {
    ++*calls;
    if (*calls == throw_at) {
      if (sc_error) throw sc::Error(sc::ErrorCode::NotObservable, "objective refused");
      throw std::logic_error("objective bug");
    }
    r.resize(2);
    r << x[0] - 3.0, 2.0 * (x[1] + 1.0);
    if (J) {
      J->setZero(2, 2);
      (*J)(0, 0) = 1.0;
      (*J)(1, 1) = 2.0;
    }
  };
  return p;
}

TEST(Lsq, SolvesASmallProblemThroughNlopt) {
  int calls = 0;
  const auto p = line_problem(&calls, -1, false);
  LsqOptions o;
  o.use_nlopt = true;
  const auto res = solve_lsq(p, Eigen::Vector2d(10.0, 10.0), o);
  EXPECT_NEAR(res.x[0], 3.0, 1e-9);
  EXPECT_NEAR(res.x[1], -1.0, 1e-9);
  EXPECT_NE(res.optimiser.find("NLopt LD_LBFGS"), std::string::npos) << res.optimiser;
}

// Issue 27 item 10: when L-BFGS gives up (NLOPT_FAILURE, here forced by a gradient of the wrong
// sign) the fit goes on with Gauss-Newton; the optimiser text said "(failure, N evaluations)" on
// fits that succeeded. It says what happened instead.
TEST(Lsq, AnLbfgsThatGivesUpIsNotReportedAsAFailure) {
  LsqProblem p;
  p.n_res = 1;
  p.n_par = 1;
  int calls = 0;
  p.eval = [&calls](const Eigen::VectorXd &x, Eigen::VectorXd &r, Eigen::MatrixXd *J) {
    r.resize(1);
    r[0] = x[0] - 3.0;
    if (J) J->setConstant(1, 1, ++calls == 1 ? 1.0 : -1.0);  // NLopt sees the wrong sign
  };
  LsqOptions o;
  o.max_gn_iter = 0;
  const auto res = solve_lsq(p, Eigen::VectorXd::Constant(1, 10.0), o);
  EXPECT_EQ(res.optimiser.find("(failure"), std::string::npos) << res.optimiser;
  EXPECT_NE(res.optimiser.find("line search gave up"), std::string::npos) << res.optimiser;
}

// The first call is solve_lsq's own evaluation at x0; the second and third are NLopt's first
// calls of the objective, inside nlopt_optimize. The exception must come out of solve_lsq as
// thrown: the same type, code and message (before, it unwound through NLopt's C frames, which is
// undefined behaviour, and NLopt's handle leaked).
TEST(Lsq, AnExceptionInsideTheObjectiveIsRethrownAfterNlopt) {
  for (const int at : {2, 3}) {
    int calls = 0;
    const auto p = line_problem(&calls, at, true);
    LsqOptions o;
    o.use_nlopt = true;
    try {
      (void)solve_lsq(p, Eigen::Vector2d(10.0, 10.0), o);
      ADD_FAILURE() << "no exception for a throw at call " << at;
    } catch (const sc::Error &e) {
      EXPECT_EQ(e.code(), sc::ErrorCode::NotObservable);
      EXPECT_STREQ(e.what(), "objective refused");
      // No evaluation of the problem after the one that threw (NLopt may call the objective
      // once more before it sees the stop flag; the objective then returns at once).
      EXPECT_EQ(calls, at);
    }
  }
  int calls = 0;
  const auto p = line_problem(&calls, 2, false);
  EXPECT_THROW((void)solve_lsq(p, Eigen::Vector2d(10.0, 10.0), LsqOptions{}), std::logic_error);
  EXPECT_EQ(calls, 2);
}

TEST(Lsq, NonFiniteStartIsAnInternalError) {
  LsqProblem p;
  p.n_res = 1;
  p.n_par = 1;
  p.eval = [](const Eigen::VectorXd &, Eigen::VectorXd &r, Eigen::MatrixXd *J) {
    r.setConstant(1, std::numeric_limits<double>::quiet_NaN());
    if (J) J->setZero(1, 1);
  };
  try {
    (void)solve_lsq(p, Eigen::VectorXd::Zero(1), LsqOptions{});
    ADD_FAILURE() << "no exception";
  } catch (const sc::Error &e) {
    EXPECT_EQ(e.code(), sc::ErrorCode::Internal);
  }
}

}  // namespace
