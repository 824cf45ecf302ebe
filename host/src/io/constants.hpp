// strapcal host — the constants every room shares, defined once: pi and the degree, standard
// gravity and the Earth rate (their values are common's, sc/geo.h, which the firmware uses too),
// and the packing of a 3x3 lower triangle.
#pragma once

#include "sc/geo.h"

namespace sc {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kRadPerDeg = kPi / 180.0;
inline constexpr double kStandardGravity_mps2 = SC_STANDARD_GRAVITY_MPS2;
inline constexpr double kEarthRate_rad_s = SC_EARTH_RATE_RAD_S;

// A 3x3 lower triangle (a Cholesky factor, the packed misalignment of a fit) in row order:
// (0,0) (1,0) (1,1) (2,0) (2,1) (2,2).
inline constexpr int kLower[6][2] = {{0, 0}, {1, 0}, {1, 1}, {2, 0}, {2, 1}, {2, 2}};

}  // namespace sc
