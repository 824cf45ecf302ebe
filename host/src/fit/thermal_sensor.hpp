// strapcal host — the temperature reading of a thermal ramp (internal to fit/thermal*.cpp).
#pragma once

#include <vector>

#include "fit/thermal.hpp"

namespace sc::fit::thermal_detail {

// Resolution, coarse quantisation and update interval of a reading T at times t.
TempSensorInfo analyse_temp(const std::vector<double> &t, const std::vector<double> &T);

// A quantised or held reading made piecewise linear through the instants it changes (the
// reading unchanged when info says neither).
std::vector<double> reconstruct_temp(const std::vector<double> &t, const std::vector<double> &T,
                                     const TempSensorInfo &info);

// First-order low-pass of the reading with time constant tau_s (> 0; 0: T unchanged): the
// temperature the bias follows when it lags the reading.
std::vector<double> lag_filter(const std::vector<double> &t, const std::vector<double> &T,
                               double tau_s);

// Local least-squares slope of T (degC/s) over +- half_window_s; smoothed (if given): the
// local line's value at every sample.
std::vector<double> temp_slope(const std::vector<double> &t, const std::vector<double> &T,
                               double half_window_s, std::vector<double> *smoothed = nullptr);

}  // namespace sc::fit::thermal_detail
