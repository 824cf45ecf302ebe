// strapcal host — gnuplot commands for the plots the report and `strapcal allan --plot` share.
#pragma once

#include <string>

#include "noise/allan.hpp"
#include "report/gnuplot.hpp"

namespace sc::report {

// Commands for one log-log plot of the Allan deviation of the curves whose name starts with
// `triad` ("acc" or "gyr"): points with confidence intervals, and a dashed line for every
// noise term found (Q, N, B, K, R) in the axis colour. Empty when there is no such curve.
std::string allan_plot_commands(Gnuplot &gp, const sc::noise::AllanResult &r,
                                const std::string &triad);

// One SVG file with the accelerometer and gyro plots stacked (`strapcal allan --plot`).
void write_allan_svg(const std::string &path, const sc::noise::AllanResult &r);

}  // namespace sc::report
