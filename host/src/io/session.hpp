// strapcal host — a recorded (or simulated) session: raw samples and temperature.
// Reading and writing live in io/session_csv.{hpp,cpp} (session CSV of docs/formats.md and the
// two-file imu_tk format).
#pragma once

#include <string>
#include <vector>

namespace sc {

enum class AccUnit { Lsb, Mps2, G };
enum class GyrUnit { Lsb, RadS, Dps };

struct Sample {
  double t_s = 0;
  double acc[3] = {0, 0, 0};  // in Session::acc_unit
  double gyr[3] = {0, 0, 0};  // in Session::gyr_unit
  double temp_degc = 0;
};

struct Session {
  AccUnit acc_unit = AccUnit::Lsb;
  GyrUnit gyr_unit = GyrUnit::Lsb;
  bool has_temp = true;  // false for imu_tk input: temperature unknown (taken as T_ref)
  std::vector<Sample> samples;
  std::string source;  // file name(s), for messages and provenance
};

}  // namespace sc
