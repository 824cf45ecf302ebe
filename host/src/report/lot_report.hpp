// strapcal host — the lot report of `strapcal batch`: one self-contained HTML file in the style
// of the calibration report (report.hpp; gnuplot SVG plots inlined) with the distribution of
// every parameter across the units, the outliers, the residual after calibration per unit and
// the pass/fail of every unit against the limits. docs/db.md, "Batch".
#pragma once

#include <cmath>
#include <string>
#include <vector>

namespace sc::report {

struct LotUnit {
  std::string serial, session;
  bool fitted = false;         // the fit produced a parameter set
  std::string error;           // why not (the fit's message)
  std::vector<double> values;  // one per LotInput::params (fitted units)
  double g_rms_after_mps2 = 0, dir_rms_after_deg = 0, rest_rate_rms_after_dph = 0;
  std::vector<std::string> failures;  // limits not met (empty: pass)
};

struct LotParam {
  std::string name, unit;
  // The limits that apply to it (the bounds of every matching pattern); NaN: none.
  double limit_min = NAN, limit_max = NAN;
};

struct LotInput {
  std::string title = "strapcal lot report";
  std::string source;  // the directory
  std::string limits;  // the limits file, or "" (none)
  std::vector<LotParam> params;
  std::vector<LotUnit> units;
};

// A unit's value is an outlier when its robust z, |x - median| / (1.4826 MAD), exceeds this
// (about 3e-4 two-sided for a normal population: a lot of hundreds shows few by chance).
constexpr double kOutlierRobustZ = 3.5;

// Indices of the outlying units of parameter k (fitted units only).
std::vector<std::size_t> lot_outliers(const LotInput &in, std::size_t k);

std::string render_lot_report(const LotInput &in);
void write_lot_report(const std::string &path, const LotInput &in);

}  // namespace sc::report
