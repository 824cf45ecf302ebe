// strapcal host — the covariance a truncated model leaves out (docs/fit.md, "Few temperature
// plateaus"). A temperature polynomial of order k fitted to a session with k + 1 temperature
// plateaus passes through every plateau: the terms of higher order the sensor has are absorbed
// into the fitted ones and no residual shows them, so the least-squares covariance is too small.
// With the Jacobian J = [J_f J_o] of the larger model at the fitted point (J_o: the columns of
// the omitted terms), the fitted parameters move by B c_o, B = (J_f^T J_f)^-1 J_f^T J_o, for
// omitted terms c_o; their typical size (a prior, not an estimate) gives the covariance
// B diag(sigma_o^2) B^T, added to the fit's.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

namespace sc::fit {

// Typical 1-sigma size of a model term of a MEMS part, for the omitted-term covariance only:
// the rms of a value uniform within the datasheet-typical magnitude (docs/formats.md, the
// simulator's unit draw bounds them the same way). 0 for a term without one.
double typical_sigma(const std::string &name);

// B diag(sigma_o^2) B^T for the fitted columns `fitted` and the omitted columns `omitted` of
// J (whitened residuals x parameters of the larger model), sigma_o per omitted column. Returns
// a fitted.size() square matrix in the order of `fitted`; zero when J_f is rank deficient.
Eigen::MatrixXd omitted_term_cov(const Eigen::MatrixXd &J, const std::vector<int> &fitted,
                                 const std::vector<int> &omitted,
                                 const std::vector<double> &sigma_o);

}  // namespace sc::fit
