// strapcal host — covariance of the terms a truncated model leaves out (truncation.hpp).
#include "fit/truncation.hpp"

#include <cmath>

namespace sc::fit {

namespace {

// Datasheet-typical upper magnitudes of the bias temperature terms (acc m/s^2/degC^k, gyro
// rad/s/degC^k): the curvature of consumer and industrial MEMS biases over -40..85 degC.
struct Typical {
  const char *prefix;
  const char *suffix;
  double upper;
};
constexpr Typical kTypical[] = {
    {"acc.bias.", ".c2", 2e-5},
    {"acc.bias.", ".c3", 2e-7},
    {"gyr.bias.", ".c2", 2e-6},
    {"gyr.bias.", ".c3", 2e-8},
};

bool has(const std::string &s, const char *pre, const char *suf) {
  const std::string p(pre), q(suf);
  return s.rfind(p, 0) == 0 && s.size() >= q.size() &&
         s.compare(s.size() - q.size(), q.size(), q) == 0;
}

}  // namespace

double typical_sigma(const std::string &name) {
  for (const auto &t : kTypical)
    if (has(name, t.prefix, t.suffix)) return t.upper / std::sqrt(3.0);
  return 0;
}

Eigen::MatrixXd omitted_term_cov(const Eigen::MatrixXd &J, const std::vector<int> &fitted,
                                 const std::vector<int> &omitted,
                                 const std::vector<double> &sigma_o) {
  const int nf = static_cast<int>(fitted.size()), no = static_cast<int>(omitted.size());
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(nf, nf);
  if (no == 0) return out;
  Eigen::MatrixXd Jf(J.rows(), nf), Jo(J.rows(), no);
  for (int k = 0; k < nf; ++k) Jf.col(k) = J.col(fitted[static_cast<std::size_t>(k)]);
  for (int k = 0; k < no; ++k)
    Jo.col(k) = J.col(omitted[static_cast<std::size_t>(k)]) * sigma_o[static_cast<std::size_t>(k)];
  // Column-scaled least squares, as the fit solves it: B sigma_o = Jf^+ (Jo sigma_o).
  Eigen::VectorXd s(nf);
  for (int k = 0; k < nf; ++k) s[k] = Jf.col(k).norm() > 0 ? 1.0 / Jf.col(k).norm() : 1.0;
  const Eigen::MatrixXd Js = Jf * s.asDiagonal();
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(Js);
  if (qr.rank() < nf) return out;
  const Eigen::MatrixXd B = s.asDiagonal() * qr.solve(Jo);
  return B * B.transpose();
}

}  // namespace sc::fit
