// strapcal host — time quality of a recording and the readers' gap policy (docs/formats.md,
// "Import": time quality and gaps).
//
// The nominal step h is the median of the steps t[i] - t[i-1] (robust to late samples and to
// gaps). A step longer than kGapStepFactor * h is a gap: round(step / h) - 1 samples are counted
// as dropped; every other step counts towards the jitter (step - h). Jitter up to half a period
// therefore never counts as a gap.
//
// Policy: a gap up to the limit is accepted and counted (the fit integrates the gyro with each
// step's own dt, so the rate is interpolated linearly across the gap). A longer gap is an error
// naming the row after it. The default limit is max(kMaxGapDefault_s, kMaxGapMinSteps * h):
// linear interpolation of the rate over a gap G misses at most G^3/12 * max|w''|; for the
// fastest turn of the hand procedure (90 deg in 1.5 s, |w''| <= 1050 deg/s^3) that is 0.09 deg
// for G = 0.1 s, as large as the best direction residuals a fit reaches, and it grows with G^3.
// The limit is in seconds, not steps, because the error depends on the gap's length; the floor
// of 5 steps keeps slow loggers (a 2 Hz thermal log cannot integrate a motion anyway) usable.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "io/session.hpp"

namespace sc {

constexpr double kGapStepFactor = 1.5;
constexpr double kMaxGapDefault_s = 0.1;
constexpr double kMaxGapMinSteps = 5.0;

// The default gap limit for a nominal step.
double default_max_gap_s(double step_s);

// Time quality of increasing times t (seconds). max_gap_s <= 0 selects the default limit; the
// limit used is stored in the result. *first_long_gap (if given) receives the index i of the
// first step t[i] - t[i-1] longer than the limit, or SIZE_MAX when there is none.
TimeQuality measure_time_quality(const std::vector<double> &t, double max_gap_s,
                                 std::size_t *first_long_gap = nullptr);
// The same on a session's samples.
TimeQuality measure_time_quality(const Session &s, double max_gap_s,
                                 std::size_t *first_long_gap = nullptr);

// Time quality of times made from a stated rate (no time column).
TimeQuality stated_rate_quality(double rate_hz);

// One line for summaries, e.g. "rate 100 Hz (median step 0.01 s), jitter rms 0.4 ms max 1.9 ms,
// 3 gaps (longest 0.04 s), about 5 samples dropped".
std::string describe(const TimeQuality &q);

// The message of a gap longer than the limit (without the "<file>:<line>: " prefix).
std::string long_gap_message(double gap_s, const TimeQuality &q);

}  // namespace sc
