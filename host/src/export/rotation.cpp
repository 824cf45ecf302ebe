#include "export/rotation.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "io/constants.hpp"
#include "io/error.hpp"

namespace sc::exporter {

namespace {

// Roll, pitch, yaw in degrees of each entry, in enum order (PX4 rot_lookup; ArduPilot's
// rotations.h lists the same angles for 0..40). 38 is left out (see the header).
struct Row {
  int id;
  const char *px4;
  int roll, pitch, yaw;
};
constexpr Row kRows[] = {
    {0, "NONE", 0, 0, 0},
    {1, "YAW_45", 0, 0, 45},
    {2, "YAW_90", 0, 0, 90},
    {3, "YAW_135", 0, 0, 135},
    {4, "YAW_180", 0, 0, 180},
    {5, "YAW_225", 0, 0, 225},
    {6, "YAW_270", 0, 0, 270},
    {7, "YAW_315", 0, 0, 315},
    {8, "ROLL_180", 180, 0, 0},
    {9, "ROLL_180_YAW_45", 180, 0, 45},
    {10, "ROLL_180_YAW_90", 180, 0, 90},
    {11, "ROLL_180_YAW_135", 180, 0, 135},
    {12, "PITCH_180", 0, 180, 0},
    {13, "ROLL_180_YAW_225", 180, 0, 225},
    {14, "ROLL_180_YAW_270", 180, 0, 270},
    {15, "ROLL_180_YAW_315", 180, 0, 315},
    {16, "ROLL_90", 90, 0, 0},
    {17, "ROLL_90_YAW_45", 90, 0, 45},
    {18, "ROLL_90_YAW_90", 90, 0, 90},
    {19, "ROLL_90_YAW_135", 90, 0, 135},
    {20, "ROLL_270", 270, 0, 0},
    {21, "ROLL_270_YAW_45", 270, 0, 45},
    {22, "ROLL_270_YAW_90", 270, 0, 90},
    {23, "ROLL_270_YAW_135", 270, 0, 135},
    {24, "PITCH_90", 0, 90, 0},
    {25, "PITCH_270", 0, 270, 0},
    {26, "PITCH_180_YAW_90", 0, 180, 90},
    {27, "PITCH_180_YAW_270", 0, 180, 270},
    {28, "ROLL_90_PITCH_90", 90, 90, 0},
    {29, "ROLL_180_PITCH_90", 180, 90, 0},
    {30, "ROLL_270_PITCH_90", 270, 90, 0},
    {31, "ROLL_90_PITCH_180", 90, 180, 0},
    {32, "ROLL_270_PITCH_180", 270, 180, 0},
    {33, "ROLL_90_PITCH_270", 90, 270, 0},
    {34, "ROLL_180_PITCH_270", 180, 270, 0},
    {35, "ROLL_270_PITCH_270", 270, 270, 0},
    {36, "ROLL_90_PITCH_180_YAW_90", 90, 180, 90},
    {37, "ROLL_90_YAW_270", 90, 0, 270},
    {39, "PITCH_315", 0, 315, 0},
    {40, "ROLL_90_PITCH_315", 90, 315, 0},
    // PX4 only (ArduPilot numbers 41.. differently).
    {41, "ROLL_270_YAW_180", 270, 0, 180},
    {42, "ROLL_270_YAW_270", 270, 0, 270},
    {43, "PITCH_90_YAW_180", 0, 90, 180},
    {44, "PITCH_9_YAW_180", 0, 9, 180},
    {45, "PITCH_45", 0, 45, 0},
    {46, "ROLL_270_YAW_225", 270, 0, 225},
    {47, "ROLL_270_YAW_315", 270, 0, 315},
};

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// sin/cos of a whole number of degrees, exact at multiples of 90 (so the matrices of the
// 90-degree rotations are exact permutations).
void sincos_deg(int deg, double &s, double &c) {
  const int d = ((deg % 360) + 360) % 360;
  if (d % 90 == 0) {
    const double ss[4] = {0, 1, 0, -1}, cc[4] = {1, 0, -1, 0};
    s = ss[d / 90];
    c = cc[d / 90];
    return;
  }
  const double a = d * kPi / 180.0;
  s = std::sin(a);
  c = std::cos(a);
}

SensorRotation make(const Row &row) {
  SensorRotation r;
  r.id = row.id;
  r.px4_name = std::string("ROTATION_") + row.px4;
  r.roll_deg = row.roll;
  r.pitch_deg = row.pitch;
  r.yaw_deg = row.yaw;
  if (row.id <= 40) {
    if (row.id == 0) {
      r.ardupilot_name = "None";
    } else {
      if (row.yaw) r.ardupilot_name += "Yaw" + std::to_string(row.yaw);
      if (row.pitch) r.ardupilot_name += "Pitch" + std::to_string(row.pitch);
      if (row.roll) r.ardupilot_name += "Roll" + std::to_string(row.roll);
    }
  }
  double sr, cr, sp, cp, sy, cy;
  sincos_deg(row.roll, sr, cr);
  sincos_deg(row.pitch, sp, cp);
  sincos_deg(row.yaw, sy, cy);
  // Rz(yaw) Ry(pitch) Rx(roll).
  const double m[3][3] = {{cp * cy, sr * sp * cy - cr * sy, cr * sp * cy + sr * sy},
                          {cp * sy, sr * sp * sy + cr * cy, cr * sp * sy - sr * cy},
                          {-sp, sr * cp, cr * cp}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.r[i][j] = m[i][j];
  return r;
}

// ArduPilot's older label order: roll, pitch, yaw ("Roll180Yaw90").
std::string old_ardupilot_name(const SensorRotation &r) {
  if (r.id == 0 || r.ardupilot_name.empty()) return r.ardupilot_name;
  std::string s;
  if (r.roll_deg != 0) s += "Roll" + std::to_string(static_cast<int>(r.roll_deg));
  if (r.pitch_deg != 0) s += "Pitch" + std::to_string(static_cast<int>(r.pitch_deg));
  if (r.yaw_deg != 0) s += "Yaw" + std::to_string(static_cast<int>(r.yaw_deg));
  return s;
}

}  // namespace

const std::vector<SensorRotation> &all_rotations() {
  static const std::vector<SensorRotation> v = [] {
    std::vector<SensorRotation> out;
    for (const Row &row : kRows) out.push_back(make(row));
    return out;
  }();
  return v;
}

SensorRotation rotation_by_name(const std::string &name) {
  const std::string n = lower(name);
  bool numeric = !n.empty() && n.size() <= 2 &&
                 std::all_of(n.begin(), n.end(), [](char c) { return c >= '0' && c <= '9'; });
  for (const auto &r : all_rotations()) {
    if (numeric && r.id <= 40 && std::to_string(r.id) == n) return r;
    if (n == lower(r.px4_name) || (!r.ardupilot_name.empty() && n == lower(r.ardupilot_name)) ||
        (!r.ardupilot_name.empty() && n == lower(old_ardupilot_name(r))))
      return r;
  }
  throw Error("unknown rotation '" + name +
              "': give a PX4 name (ROTATION_YAW_90), an ArduPilot label (Yaw90, Yaw90Roll180) or "
              "the number 0..40 (38 is not offered: PX4 and ArduPilot differ on its angles)");
}

}  // namespace sc::exporter
