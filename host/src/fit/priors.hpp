// strapcal host — plausible physical ranges of the model's terms for MEMS parts (docs/fit.md,
// "What the data must support"). A term whose posterior 1-sigma exceeds its range is not
// determined by the session: the fit holds it at nominal and names it in a warning instead of
// installing an estimate the data cannot support.
#pragma once

#include <string>

namespace sc::fit {

// Magnitude of the vertical Earth rate is at most the Earth rate; without a latitude the fit
// models it as one unknown v = W sin(lat), uniform on [-W, W]: a prior of variance W^2 / 3.
constexpr double kLatPriorVarFactor = 1.0 / 3.0;

// Plausible range (one-sided bound on |value - nominal|) of a parameter by its entry name
// ("acc.bias.x.c1", "gyr.g_sens.0.0", ...), in the parameter's own unit. 0 for unknown names.
double plausible_range(const std::string &name);

}  // namespace sc::fit
