// strapcal host — the thermal fit's summary text (the lines `strapcal fit --thermal` prints) and
// its JSON section ("thermal" in the fit's output, schema strapcal-thermal/1; docs/fit.md).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "fit/thermal.hpp"
#include "report/report.hpp"

namespace sc::fit {

// A curve's held-out residual above this many times the noise floor is warned about.
constexpr double kThermalHeldoutWarnRatio = 1.5;

// The fit's warnings, with the held-out and leg checks in the axes' units (set the weights
// before calling).
std::vector<std::string> thermal_warnings(const ThermalFit &f);
std::string thermal_summary(const ThermalFit &f);
nlohmann::json thermal_json(const ThermalFit &f);
// The report's thermal plots, one per axis (in the axes' units).
std::vector<report::ThermalRampAxis> thermal_report(const ThermalFit &f);

}  // namespace sc::fit
