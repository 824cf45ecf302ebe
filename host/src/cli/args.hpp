// strapcal — one validation layer for the physical arguments of the commands. Every check
// refuses a value that is not finite or outside its range with an
// sc::Error that names the option, the value, the range and the unit, e.g.
//   "--lat 200 deg: out of range: must be within -90..90 deg"
// so that a wrong argument never turns into a wrong result with exit status 0.
#pragma once

#include <cstdint>
#include <string>

namespace sc::cli {

// The value if it is finite and within [lo, hi], else an sc::Error naming opt and unit.
double check_range(const std::string &opt, double v, double lo, double hi, const std::string &unit);
// The value if it is finite and > 0 (and <= hi), else an sc::Error.
double check_positive(const std::string &opt, double v, double hi, const std::string &unit);

// Ranges that several commands share (documented in docs/formats.md and the --help texts).
constexpr double kLatMaxDeg = 90.0;
// From the Dead Sea shore (-430 m) with margin to a stratospheric balloon: the WGS-84 normal
// gravity formula used below is a second-order expansion in height, good well past 20 km.
constexpr double kAltMinM = -1000.0;
constexpr double kAltMaxM = 20000.0;
// Local gravity anywhere on or near the Earth's surface (9.76 at the equator on a mountain,
// 9.84 at the poles below sea level), with margin.
constexpr double kGravityMinMps2 = 9.7;
constexpr double kGravityMaxMps2 = 9.9;
// Temperatures a MEMS part is calibrated at (the image's Q16.16 format holds far more, its
// range rule |T - T_ref| < 128 degC holds within this window).
constexpr double kTempMinDegc = -100.0;
constexpr double kTempMaxDegc = 200.0;

double check_latitude_deg(const std::string &opt, double v);
double check_altitude_m(const std::string &opt, double v);
double check_gravity_mps2(const std::string &opt, double v);
double check_temperature_degc(const std::string &opt, double v);

// An unsigned decimal integer (no sign, no exponent, no trailing text) <= max.
std::uint64_t parse_unsigned(const std::string &opt, const std::string &text, std::uint64_t max);

}  // namespace sc::cli
