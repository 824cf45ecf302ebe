// strapcal host — the fit methods' shared set-up (context.hpp; docs/fit.md).
#include "fit/context.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "io/error.hpp"
#include "io/printf.hpp"
#include "io/session_csv.hpp"

namespace sc::fit {

namespace {

// The rate table alone may take gravity and the latitude from its log (table_lat_deg): a table
// station states where it stands; a hand-held session has no such record.
bool log_latitude(const Session &s, FitMethod method) {
  return method == FitMethod::RateTable && std::isfinite(s.table_geom.lat_deg);
}

void resolve_gravity(const Session &s, const FitOptions &opt, FitContext &c) {
  if (opt.g_mps2 > 0) {
    c.g_mps2 = opt.g_mps2;
    c.g_source = GravitySource::Given;
  } else if (opt.has_lat) {
    c.g_mps2 = normal_gravity_mps2(opt.lat_deg, opt.alt_m);
    c.g_source = GravitySource::NormalAtLatitude;
  } else if (log_latitude(s, c.method)) {
    c.g_mps2 = normal_gravity_mps2(s.table_geom.lat_deg, opt.alt_m);
    c.g_source = GravitySource::TableLogLatitude;
  } else {
    c.g_mps2 = kStandardGravity_mps2;
    c.g_source = GravitySource::Standard;
    // The rate table's text names the log's latitude as a source too (and has always been
    // shorter); each method's text is kept as it was printed.
    const std::string g = text::printf_line("%.5f", kStandardGravity_mps2);
    c.warnings.push_back(
        c.method == FitMethod::RateTable
            ? "local gravity not given (--g or --lat/--alt, or table_lat_deg in the log): "
              "standard gravity " +
                  g + " m/s^2 assumed"
            : "local gravity not given (--g or --lat/--alt): standard gravity " + g +
                  " m/s^2 assumed; an error of dg in g becomes a common scale error dg/g of the "
                  "accelerometer");
  }
}

// The latitude, and what its absence costs each method. The rate table says nothing here: its
// Earth-rate warning depends on the log's geometry too (stage_gyr_table.cpp, build_model).
void resolve_latitude(const Session &s, const FitOptions &opt, FitContext &c) {
  if (opt.has_lat) {
    c.has_lat = true;
    c.lat_deg = opt.lat_deg;
  } else if (log_latitude(s, c.method)) {
    c.has_lat = true;
    c.lat_deg = s.table_geom.lat_deg;
  } else if (c.method == FitMethod::Scalar) {
    c.warnings.push_back(
        "latitude not given (--lat): the vertical Earth rate is one unknown bounded by the "
        "Earth rate (15.04 deg/h), which it cannot be told from the isotropic part of the "
        "g-sensitivity: expect up to 15 deg/h of Earth rate in the rest rate after calibration");
  } else if (c.method == FitMethod::Faces) {
    c.warnings.push_back(
        "latitude not given (--lat): the Earth rate (15.04 deg/h) is an unknown rate of that "
        "size at every face, included in the gyro uncertainties");
  }
}

void resolve_temperatures(const Session &s, const FitOptions &opt, FitContext &c) {
  double mn = 25.0, mx = 25.0;
  if (s.has_temp) {
    mn = std::numeric_limits<double>::infinity();
    mx = -mn;
    for (const auto &x : s.samples) {
      mn = std::min(mn, x.temp_degc);
      mx = std::max(mx, x.temp_degc);
    }
    if (!std::isfinite(mn) || !std::isfinite(mx))
      throw Error(s.source + ": temperature is not finite");
  }
  c.session_t_min_degc = mn;
  c.session_t_max_degc = mx;
  c.t_ref_degc = std::round(0.5 * (mn + mx) * 10.0) / 10.0;
  if (std::isfinite(opt.t_ref_degc)) {
    if (s.has_temp && (opt.t_ref_degc < mn - 0.5 || opt.t_ref_degc > mx + 0.5))
      throw Error(
          s.source + ": reference temperature " + text::printf_line("%.2f degC", opt.t_ref_degc) +
          " is outside the session's range " + text::printf_line("%.2f..%.2f degC", mn, mx));
    c.t_ref_degc = opt.t_ref_degc;
  }
  // Calibrated range at least 1 degC wide about the session's temperature; outside it the
  // firmware clamps and flags (never a silent extrapolation).
  const double mid = 0.5 * (mn + mx);
  const bool narrow = mx - mn < 1.0;
  c.t_min_degc = std::floor((narrow ? mid - 0.5 : mn) * 100.0) / 100.0;
  c.t_max_degc = std::ceil((narrow ? mid + 0.5 : mx) * 100.0) / 100.0;
  c.t_min_degc = std::min(c.t_min_degc, c.t_ref_degc);  // a given T_ref up to 0.5 degC outside
  c.t_max_degc = std::max(c.t_max_degc, c.t_ref_degc);
}

void resolve_weights(const Session &s, const FitOptions &opt, FitContext &c) {
  c.acc_weight_mps2 =
      s.acc_unit == AccUnit::Lsb ? std::max(0.0, opt.acc_lsb_mps2) : acc_unit_to_mps2(s.acc_unit);
  c.gyr_weight_rad_s =
      s.gyr_unit == GyrUnit::Lsb ? std::max(0.0, opt.gyr_lsb_rad_s) : gyr_unit_to_rad_s(s.gyr_unit);
}

}  // namespace

FitContext resolve_context(const Session &s, const FitOptions &opt, FitMethod method) {
  FitContext c;
  c.method = method;
  resolve_gravity(s, opt, c);
  resolve_latitude(s, opt, c);
  resolve_temperatures(s, opt, c);
  resolve_weights(s, opt, c);
  return c;
}

void record_context(const FitContext &ctx, FitResult &res) {
  res.warnings.insert(res.warnings.end(), ctx.warnings.begin(), ctx.warnings.end());
  res.g_mps2 = ctx.g_mps2;
  res.session_t_min_degc = ctx.session_t_min_degc;
  res.session_t_max_degc = ctx.session_t_max_degc;
}

}  // namespace sc::fit
