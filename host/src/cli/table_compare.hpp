// strapcal host — the report's "Rate table against hand turns" section for a rate-table fit
// (docs/report.md): what hand turns would give for the same unit with the same noise.
#pragma once

#include <string>
#include <vector>

#include "fit/fit.hpp"
#include "report/report.hpp"

namespace sc::cli {

// Simulates the usual hand procedure (sim default_plan) of the unit the rate-table fit found
// (its parameters as the truth), with the white noise measured on the table session's rests and
// the simulator's default bias instability and random walk, fits it as a user would (weights,
// latitude lat_deg and gravity of the table fit), and returns the gyro matrix and bias terms of
// both fits side by side. *note says where the hand-turn figures come from. Throws sc::Error
// when the hand-turn fit fails.
std::vector<sc::report::GyroComparisonRow> hand_turn_comparison(const sc::fit::FitResult &table,
                                                                double lat_deg, std::string *note);

}  // namespace sc::cli
