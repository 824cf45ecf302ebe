// strapcal host — integration of the compensated angular rate across one motion.
//
// Attitude q (w, x, y, z) of the body at time t relative to the body at the start of the motion
// (R(q) maps body-t coordinates to body-start coordinates), q' = 1/2 q (x) (0, w). RK4 per sample
// step with the rate interpolated linearly between samples (w_n, (w_n + w_n+1)/2, w_n+1); the
// quaternion is renormalised after every step. Local error O(h^5) per step: at 100 Hz and
// 2 rad/s the step rotation is 0.02 rad and the RK4 error ~1e-10 rad, far below the noise.
//
// Sensitivity ("preintegration"): with R' = Exp(phi) R a left perturbation in the start frame,
// phi' = R(t) dw(t) (derivation in docs/fit.md), so the end rotation moves by
//   phi(T) = integral R(t) dw(t) dt,
// accumulated with trapezoid weights next to the integration; that gives the exact Jacobian
// of the end attitude to first order for every model term the rate depends on linearly.
#pragma once

#include <Eigen/Dense>

#include "io/constants.hpp"

namespace sc::fit {

struct Quat {
  double w = 1, x = 0, y = 0, z = 0;
};

inline Eigen::Matrix3d quat_to_matrix(const Quat &q) {
  Eigen::Matrix3d R;
  const double ww = q.w * q.w, xx = q.x * q.x, yy = q.y * q.y, zz = q.z * q.z;
  R(0, 0) = ww + xx - yy - zz;
  R(1, 1) = ww - xx + yy - zz;
  R(2, 2) = ww - xx - yy + zz;
  R(0, 1) = 2 * (q.x * q.y - q.w * q.z);
  R(1, 0) = 2 * (q.x * q.y + q.w * q.z);
  R(0, 2) = 2 * (q.x * q.z + q.w * q.y);
  R(2, 0) = 2 * (q.x * q.z - q.w * q.y);
  R(1, 2) = 2 * (q.y * q.z - q.w * q.x);
  R(2, 1) = 2 * (q.y * q.z + q.w * q.x);
  return R;
}

// One RK4 step of length h with rates w0 (start), wm (middle), w1 (end).
inline void rk4_step(Quat &q, const double w0[3], const double wm[3], const double w1[3],
                     double h) {
  auto deriv = [](const Quat &a, const double *w, Quat &d) {
    d.w = 0.5 * (-a.x * w[0] - a.y * w[1] - a.z * w[2]);
    d.x = 0.5 * (a.w * w[0] + a.y * w[2] - a.z * w[1]);
    d.y = 0.5 * (a.w * w[1] + a.z * w[0] - a.x * w[2]);
    d.z = 0.5 * (a.w * w[2] + a.x * w[1] - a.y * w[0]);
  };
  auto add = [](const Quat &a, const Quat &d, double s) {
    return Quat{a.w + s * d.w, a.x + s * d.x, a.y + s * d.y, a.z + s * d.z};
  };
  Quat k1, k2, k3, k4;
  deriv(q, w0, k1);
  deriv(add(q, k1, 0.5 * h), wm, k2);
  deriv(add(q, k2, 0.5 * h), wm, k3);
  deriv(add(q, k3, h), w1, k4);
  const double s = h / 6.0;
  q.w += s * (k1.w + 2 * k2.w + 2 * k3.w + k4.w);
  q.x += s * (k1.x + 2 * k2.x + 2 * k3.x + k4.x);
  q.y += s * (k1.y + 2 * k2.y + 2 * k3.y + k4.y);
  q.z += s * (k1.z + 2 * k2.z + 2 * k3.z + k4.z);
  const double n = 1.0 / std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  q.w *= n;
  q.x *= n;
  q.y *= n;
  q.z *= n;
}

// Angle in degrees between two vectors.
inline double angle_deg(const Eigen::Vector3d &a, const Eigen::Vector3d &b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / kPi;
}

}  // namespace sc::fit
