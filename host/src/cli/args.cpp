// strapcal — validation of physical command arguments (cli/args.hpp).
#include "cli/args.hpp"

#include <cmath>
#include <cstdio>

#include "io/error.hpp"
#include "io/printf.hpp"

namespace sc::cli {
namespace {

std::string with_unit(const std::string &unit) { return unit.empty() ? "" : " " + unit; }

}  // namespace

double check_range(const std::string &opt, double v, double lo, double hi,
                   const std::string &unit) {
  if (!std::isfinite(v))
    throw Error(opt + " " + text::g(v, 9) + with_unit(unit) + ": not a finite number");
  if (v < lo || v > hi)
    throw Error(opt + " " + text::g(v, 9) + with_unit(unit) + ": out of range: must be within " +
                text::g(lo, 9) + ".." + text::g(hi, 9) + with_unit(unit));
  return v;
}

double check_positive(const std::string &opt, double v, double hi, const std::string &unit) {
  if (!std::isfinite(v))
    throw Error(opt + " " + text::g(v, 9) + with_unit(unit) + ": not a finite number");
  if (!(v > 0) || v > hi)
    throw Error(opt + " " + text::g(v, 9) + with_unit(unit) +
                ": out of range: must be > 0 and <= " + text::g(hi, 9) + with_unit(unit));
  return v;
}

double check_latitude_deg(const std::string &opt, double v) {
  return check_range(opt, v, -kLatMaxDeg, kLatMaxDeg, "deg");
}

double check_altitude_m(const std::string &opt, double v) {
  return check_range(opt, v, kAltMinM, kAltMaxM, "m");
}

double check_gravity_mps2(const std::string &opt, double v) {
  return check_range(opt, v, kGravityMinMps2, kGravityMaxMps2, "m/s^2");
}

double check_temperature_degc(const std::string &opt, double v) {
  return check_range(opt, v, kTempMinDegc, kTempMaxDegc, "degC");
}

std::uint64_t parse_unsigned(const std::string &opt, const std::string &text, std::uint64_t max) {
  if (text.empty() || text.size() > 20)
    throw Error(opt + " \"" + text.substr(0, 40) + "\": expected an unsigned integer");
  std::uint64_t v = 0;
  for (char c : text) {
    if (c < '0' || c > '9')
      throw Error(opt + " \"" + text + "\": expected an unsigned integer (0.." +
                  std::to_string(max) + ")");
    const auto d = static_cast<std::uint64_t>(c - '0');
    if (v > (max - d) / 10)
      throw Error(opt + " " + text + ": out of range: must be within 0.." + std::to_string(max));
    v = v * 10 + d;
  }
  return v;
}

}  // namespace sc::cli
