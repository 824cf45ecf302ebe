// strapcal host — the rate-table fit (stage_gyr_table.cpp; docs/fit.md, "Rate-table method"):
// a session whose log carries the table's commanded rate and the declared mounting
// (Session::table, docs/formats.md "Rate-table sessions") is fitted from the known rates.
//
//   segments       from the log: runs of one commanded rate and one declared mounting; rate 0 is
//                  a rest (0.5 s trimmed at both ends), any other rate a spin, of which the last
//                  whole number of table turns before 0.5 s from its end is used (the Earth
//                  rate's horizontal part and a tilted table's gravity cone average out over
//                  whole turns)
//   accelerometer  six-position method on the mountings' rests: B x_m - c = g u_m (u_m the
//                  declared axis, i.e. the fixture's axis up; B = Q L, Q body -> fixture, L =
//                  M_a lower-triangular, b = B^-1 c), linear weighted least squares
//   table axis     n_m = L (x_m - b) / |.|: the table axis in body axes, measured by the
//                  calibrated accelerometer (exact for a levelled table), which removes the
//                  mounting error (fixture misalignment and every reseat) from the gyro fit
//   gyro M_g       per spin j of mounting m: y_j = A n_m r_j + c_m, A = M_g^-1, with a free
//                  offset c_m per mounting (bias, g-sensitivity and the Earth rate along the
//                  table axis, all constant on one mounting): linear weighted least squares
//   gyro b, G      c_m = b + g G n_m + W_a A n_m, W_a the Earth rate along the table axis: known
//                  when the table is levelled (or its axis' elevation and heading are stated)
//                  and the latitude is known; otherwise one unknown with the prior |W_a| <= W
//                  (uniform, variance W^2 / 3); b is set by the +- mounting symmetry either way
//
// Uncertainties: the whole estimator is a fixed function of the rest means, the spin means,
// per-mounting gyro offsets, the table's rate error and the Earth-rate prior; its covariance is
// J S J^T (J by central differences, S their variances: white noise of each mean plus floors
// estimated from each stage's residuals, the table's stated rate accuracy). Temperature terms
// are held at 0 (a table session is at one temperature).
#pragma once

#include <string>

#include "fit/fit.hpp"
#include "io/session.hpp"
#include "sc/params.h"

namespace sc::fit {

// Settling time trimmed at both ends of every logged rest and spin (the table's controller
// reaching the commanded rate, the unit settling after a remount).
constexpr double kTableSettleS = 0.5;

// True when the session carries a rate-table log with at least one spin (rate != 0) of a
// declared mounting.
bool has_table_log(const Session &s);

// The rate-table fit (above). Throws sc::Error (ErrorCode::NotObservable) naming what the log
// lacks: fewer than four mountings, a mounting without a rest or without two distinct rates,
// mountings whose axes do not span 3-D.
FitResult fit_rate_table(const Session &s, const FitOptions &opt);

// `strapcal check` of a calibration on a rate-table session (table_check.cpp): for every
// mounting and commanded rate turned both ways, the compensated mean rates w+ and w- over whole
// turns and the table axis n measured by the compensated accelerometer at the mounting's rests:
//   scale error  (w+ - w-) . n / (r+ - r-) - 1      (bias, G and the Earth rate cancel)
//   cross-axis   |(w+ - w-) x n| / |r+ - r-|         (misalignment against the table axis)
// p must apply to the session's columns (params_for_session). pairs = 0: the log has no pair.
struct TableCheck {
  int pairs = 0;
  double scale_rms_ppm = 0, scale_max_ppm = 0;
  double cross_rms_mrad = 0, cross_max_mrad = 0;
};
TableCheck check_rate_table(const Session &s, const sc_params_t &p);

}  // namespace sc::fit
