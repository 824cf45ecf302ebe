// strapcal host — the autopilots' sensor rotations (docs/export.md, "Rotation").
//
// PX4 (src/lib/conversion/rotation.h, enum Rotation and rot_lookup) and ArduPilot
// (libraries/AP_Math/rotations.h, enum Rotation; AHRS_ORIENTATION's @Values labels) number the
// same rotations 0..40 alike; both build the matrix from roll, pitch and yaw in degrees as
// R = Rz(yaw) Ry(pitch) Rx(roll) and rotate a vector v as R v. A driver's chip-to-board rotation
// (PX4: the driver's -R option; ArduPilot: the backend's _accel_orientation / _gyro_orientation
// set in the board's hwdef) is one of these, and both autopilots apply their offsets and scales
// after it, in the board frame.
//
// Accepted names: PX4's "ROTATION_YAW_90", ArduPilot's labels in either order ("Yaw90Roll180",
// as AHRS_ORIENTATION lists them since 4.1, and "Roll180Yaw90" of older releases), compared
// case-insensitively. Not offered: 38 (PX4 rounds its angles to whole degrees, ArduPilot does
// not, so the two disagree), ArduPilot's 41 and above and PX4's 41 and above (the two enums
// differ there) except by PX4 name, and custom rotations.
#pragma once

#include <string>
#include <vector>

namespace sc::exporter {

struct SensorRotation {
  int id = 0;                  // the enum value shared by PX4 and ArduPilot (PX4-only for >= 41)
  std::string px4_name;        // ROTATION_ROLL_180_YAW_90
  std::string ardupilot_name;  // Yaw90Roll180 (empty when ArduPilot has no such entry)
  double roll_deg = 0, pitch_deg = 0, yaw_deg = 0;
  double r[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};  // v_board = r v_chip
};

// The rotation of that name (or of that number, for 0..40 but 38); throws sc::Error naming the
// accepted forms otherwise.
SensorRotation rotation_by_name(const std::string &name);
// All rotations offered, for the help text and the tests.
const std::vector<SensorRotation> &all_rotations();

}  // namespace sc::exporter
