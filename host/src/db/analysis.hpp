// strapcal host — what the database commands compute from a unit's runs (docs/db.md): the
// change of every parameter between two fits in units of their combined sigma, and the
// repeatability of the parameters over several fits.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "db/db.hpp"

namespace sc::db {

// One parameter fitted in both runs: z = (to - from) / sqrt(sigma_from^2 + sigma_to^2), the
// change in units of the combined 1-sigma of the two (independent) fits.
struct ParamChange {
  std::string name, unit;
  double from = 0, to = 0, sigma_combined = 0, z = 0;
};
// Sorted by |z|, largest first. Parameters with a zero combined sigma are left out.
std::vector<ParamChange> changes(const RunRecord &from, const RunRecord &to);

// One parameter over n >= 2 fits: the scatter (sample standard deviation) of its values against
// the rms of its fitted sigmas. ratio ~ 1: the sigmas describe the run-to-run spread; >> 1: the
// unit, the fixture or the model is not repeatable (or the sigmas are too small).
struct Repeatability {
  std::string name, unit;
  std::size_t n = 0;
  double mean = 0, scatter = 0, rms_sigma = 0, ratio = 0;
};
// Over every parameter fitted in all the runs.
std::vector<Repeatability> repeatability(const std::vector<RunRecord> &runs);

// The median of the ratios (0 when empty).
double median_ratio(const std::vector<Repeatability> &r);

}  // namespace sc::db
