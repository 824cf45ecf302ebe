// strapcal host — plausible ranges of the model's terms (see priors.hpp). The figures bound
// what MEMS datasheets of consumer and industrial parts give, with a margin; they decide only
// whether an estimate is supported at all (posterior sigma below the range), never its value.
#include "fit/priors.hpp"

#include <cstring>

namespace sc::fit {
namespace {

struct Range {
  const char *prefix;  // name prefix; the temperature order is the last character for biases
  const char *suffix;  // "" or the ending that selects a sub-group
  double range;
};

// Accelerometer: offsets up to 200 mg, bias tempco up to 2 mg/degC (and its curvature), scale
// and misalignment errors up to 10 % / 3 deg, scale tempco up to 0.1 %/degC. Gyroscope:
// offsets up to 30 deg/s, bias tempco up to 0.3 deg/s/degC, g-sensitivity up to 0.1 deg/s/g
// (0.1 * pi/180 / 9.80665 = 1.78e-4 (rad/s)/(m/s^2)). Accelerometer K2 up to 5 mg/g^2
// (5e-3 / 9.80665 per m/s^2); gyro G2 up to 0.1 (deg/s)/g^2 (1.8e-5 (rad/s)/(m/s^2)^2).
constexpr Range kRanges[] = {
    {"acc.bias.", ".c0", 2.0},    {"acc.bias.", ".c1", 0.02},     {"acc.bias.", ".c2", 2e-3},
    {"acc.bias.", ".c3", 2e-4},   {"acc.scale_tc.", ".s1", 1e-3}, {"acc.scale_tc.", ".s2", 1e-4},
    {"gyr.bias.", ".c0", 0.5},    {"gyr.bias.", ".c1", 5e-3},     {"gyr.bias.", ".c2", 5e-4},
    {"gyr.bias.", ".c3", 5e-5},   {"gyr.scale_tc.", ".s1", 1e-3}, {"gyr.scale_tc.", ".s2", 1e-4},
    {"gyr.g_sens.", "", 1.78e-4}, {"acc.k2.", "", 5.1e-4},        {"gyr.g_sens2.", "", 1.8e-5},
};

bool ends_with(const std::string &s, const char *suf) {
  const std::size_t n = std::strlen(suf);
  return s.size() >= n && s.compare(s.size() - n, n, suf) == 0;
}

}  // namespace

double plausible_range(const std::string &name) {
  if (name.rfind("acc.m.", 0) == 0 || name.rfind("gyr.m.", 0) == 0) {
    // "acc.m.i.j": diagonal 1 +- 0.1, off-diagonal +- 0.05 (3 deg).
    return name.size() >= 9 && name[6] == name[8] ? 0.1 : 0.05;
  }
  for (const auto &r : kRanges)
    if (name.rfind(r.prefix, 0) == 0 && ends_with(name, r.suffix)) return r.range;
  return 0;
}

}  // namespace sc::fit
