// strapcal host — M = Q L with Q a rotation and L lower-triangular with a positive diagonal
// (det M > 0): how a gyro or accelerometer matrix splits into the body frame's convention (the
// accelerometer frame made orthogonal) and a rotation. Used by the six-face and rate-table fits.
#pragma once

#include <Eigen/Dense>

namespace sc::fit {

inline void rotation_times_lower(const Eigen::Matrix3d &M, Eigen::Matrix3d &Q, Eigen::Matrix3d &L) {
  Eigen::Matrix3d P = Eigen::Matrix3d::Zero();  // reverses the axis order: QR gives Q R upper
  P(0, 2) = P(1, 1) = P(2, 0) = 1;
  Eigen::HouseholderQR<Eigen::Matrix3d> qr(P * M * P);
  const Eigen::Matrix3d Qt = qr.householderQ();
  const Eigen::Matrix3d R = qr.matrixQR().triangularView<Eigen::Upper>();
  Q = P * Qt * P;
  L = P * R * P;
  for (int i = 0; i < 3; ++i)
    if (L(i, i) < 0) {
      L.row(i) *= -1;
      Q.col(i) *= -1;
    }
}

}  // namespace sc::fit
