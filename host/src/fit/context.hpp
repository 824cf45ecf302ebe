// strapcal host — the set-up every fit method shares, resolved once from the session and the
// options (docs/fit.md: "Gravity", "Latitude", "Reference temperature", "Count weights"):
// gravity and where it came from, the latitude, T_ref and the calibrated temperature range,
// the count weights the options or the columns' units fix. The scalar (engine_setup.cpp), the
// six-face (faces.cpp) and the rate-table (stage_gyr_table.cpp) methods call resolve_context;
// what each method estimates itself (a count weight from its rests, faces or rates) stays there.
#pragma once

#include <string>
#include <vector>

#include "fit/fit.hpp"
#include "io/session.hpp"

namespace sc::fit {

// Where gravity came from: --g, normal gravity at --lat/--alt, normal gravity at the rate-table
// log's latitude (table_lat_deg, at --alt), or standard gravity (with a warning).
enum class GravitySource { Given, NormalAtLatitude, TableLogLatitude, Standard };

struct FitContext {
  FitMethod method = FitMethod::Scalar;  // the method being fitted (never Auto)
  double g_mps2 = kStandardGravity_mps2;
  GravitySource g_source = GravitySource::Standard;
  // The latitude: from --lat; for the rate table also from the log (table_lat_deg).
  bool has_lat = false;
  double lat_deg = 0;
  // The session's temperature range (25 degC without a temperature column), T_ref (given, or
  // the range's midpoint rounded to 0.1 degC) and the calibrated range: the session's, at least
  // 1 degC wide about its midpoint, to 0.01 degC outwards, widened to include T_ref.
  double session_t_min_degc = 25, session_t_max_degc = 25;
  double t_ref_degc = 25, t_min_degc = 25, t_max_degc = 25;
  // Count weights fixed by the options (--acc-lsb, --gyr-lsb) or by the columns' units; 0: an
  // `lsb` column without the option, which the method estimates (and warns about) itself.
  double acc_weight_mps2 = 0, gyr_weight_rad_s = 0;
  // What the set-up assumed (standard gravity, an unknown latitude), in the method's words.
  std::vector<std::string> warnings;
};

// Resolves the context of `method` (Scalar, Faces or RateTable). Throws sc::Error (one line)
// for a temperature that is not finite or a given T_ref more than 0.5 degC outside the session.
FitContext resolve_context(const Session &s, const FitOptions &opt, FitMethod method);

// Copies the context into a result: its warnings (appended), gravity and the session's range.
void record_context(const FitContext &ctx, FitResult &res);

}  // namespace sc::fit
