// strapcal host — the six-face protocol (Ferraris et al. 1995; the method of the imucal
// package): six static faces (each box axis up and down) and one full 360 deg turn about each
// box axis. Method, uncertainties and limits: docs/fit.md, "Six-face method".
//
//   accelerometer  per static face j with box-frame reference g_j = +-g e_k:
//                  Q L (x_a,j - b_a) = g_j    (b_a: 3, L = M_a lower-triangular: 6, Q: the
//                  rotation sensor body -> box, 3), weighted least squares (lsq.hpp) with the
//                  white noise of each face mean plus a face-to-face floor
//   gyro bias      equal-weight mean of the six faces' mean rates (G a and the vertical Earth
//                  rate cancel between opposite faces); horizontal Earth rate in the sigma
//   gyro G         from the opposite-face differences (x_+k - x_-k) = 2 g G Q^T e_k
//   gyro M_g       Q M_g V = 2 pi [s_j e_k(j)], V the integrated rate of each turn with the
//                  bias of the static intervals just before and after it removed
//
// Temperature terms are held at nominal (warning). The result has the structure of fit_session.
#pragma once

#include <string>

#include "fit/detect.hpp"
#include "fit/fit.hpp"
#include "io/session.hpp"

namespace sc::fit {

// A static interval counts as a face when its (coarsely bias-removed) gravity direction lies
// within this angle of a sensor axis.
constexpr double kFaceToleranceDeg = 20.0;
// A turn is a motion between two static intervals of one face whose gravity directions agree
// within kTurnSameFaceDeg and whose integrated rate is a full turn about an axis: its direction
// within kFaceToleranceDeg of a sensor axis and, for physical gyro columns, its angle within
// kTurnAngleTol of 360 deg (for counts: all turns' angles within kTurnAngleTol of their median).
constexpr double kTurnSameFaceDeg = 5.0;
constexpr double kTurnAngleTol = 0.15;

// True when the session follows the six-face protocol: the six faces found among the static
// intervals and full turns about three distinct axes. Otherwise false with *why (if not null)
// naming what was found and what is missing.
bool faces_protocol_match(const Session &s, const Detection &det, std::string *why);

// The six-face fit. Throws sc::Error (naming what the session lacks) when it does not match.
FitResult fit_faces(const Session &s, const Detection &det, const FitOptions &opt);

}  // namespace sc::fit
