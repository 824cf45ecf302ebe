// The multi-position sessions of tests/data/real/ (recorded by other people with real parts),
// read through `strapcal import` options alone (tests/data/real/README.md), for the fit tests
// and the real-data benchmark.
#pragma once

#include <string>
#include <vector>

#include "importers/import.hpp"

#ifndef SC_SOURCE_DIR
#error "SC_SOURCE_DIR must be defined (tests/CMakeLists.txt)"
#endif

namespace sc::test {

struct RealSession {
  std::string file;  // under tests/data/real/
  std::string columns;
  double rate_hz = 100;
};

inline std::vector<RealSession> real_multiposition_sessions() {
  const std::string mik = "acc_x_mps2,acc_y_mps2,acc_z_mps2,gyr_x_rad_s,gyr_y_rad_s,gyr_z_rad_s";
  const std::string mpu = "acc_x_lsb,acc_y_lsb,acc_z_lsb,gyr_x_lsb,gyr_y_lsb,gyr_z_lsb";
  return {
      {"mikoff_mpu9150/imu0.log", mik}, {"mikoff_mpu9150/imu1.log", mik},
      {"mikoff_mpu9150/imu2.log", mik}, {"mikoff_mpu9150/imu3.log", mik},
      {"mikoff_mpu9150/imu4.log", mik}, {"tomisuarez2_mpu6050/example_data_calibration.csv", mpu}};
}

inline Session load_real(const RealSession &r) {
  ImportOptions o;
  o.columns = parse_column_list(r.columns);
  o.rate_hz = r.rate_hz;
  return import_session_file(std::string(SC_SOURCE_DIR) + "/tests/data/real/" + r.file, o);
}

}  // namespace sc::test
