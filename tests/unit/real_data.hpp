// Test-only readers for the real recordings in tests/data/real/ (the project's importer is a
// separate feature; these only build a sc::Session the way the files are documented in their
// PROVENANCE.txt): no time column (t_s = i / rate), no temperature.
#pragma once

#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "io/session.hpp"

#ifndef SC_SOURCE_DIR
#error "SC_SOURCE_DIR must be defined (tests/CMakeLists.txt)"
#endif

namespace sc::testdata {

inline std::string real_path(const std::string &rel) {
  return std::string(SC_SOURCE_DIR) + "/tests/data/real/" + rel;
}

// Six numbers per line (ax ay az gx gy gz), separated by `sep` (' ' = any whitespace), after
// `skip_lines` lines (metadata and header).
inline Session read_six_columns(const std::string &path, char sep, int skip_lines, AccUnit au,
                                GyrUnit gu, double rate_hz) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error("cannot open " + path);
  Session s;
  s.acc_unit = au;
  s.gyr_unit = gu;
  s.has_temp = false;
  s.source = path;
  std::string line;
  for (int i = 0; i < skip_lines && std::getline(f, line); ++i) {
  }
  std::size_t row = 0;
  while (std::getline(f, line)) {
    if (line.empty() || line == "\r") continue;
    if (sep != ' ')
      for (auto &c : line)
        if (c == sep) c = ' ';
    std::istringstream is(line);
    Sample x;
    for (double &a : x.acc) is >> a;
    for (double &g : x.gyr) is >> g;
    if (!is) throw std::runtime_error(path + ": bad line " + std::to_string(row + 1));
    x.t_s = static_cast<double>(row) / rate_hz;
    s.samples.push_back(x);
    ++row;
  }
  return s;
}

// mikoff_mpu9150/imuN.log: space separated, m/s^2 and rad/s, 100 Hz.
inline Session mikoff(int n) {
  return read_six_columns(real_path("mikoff_mpu9150/imu" + std::to_string(n) + ".log"), ' ', 0,
                          AccUnit::Mps2, GyrUnit::RadS, 100.0);
}

// tomisuarez2_mpu6050/<file>: 4 metadata lines and a header, int16 counts, 100 Hz.
inline Session tomisuarez(const std::string &file) {
  return read_six_columns(real_path("tomisuarez2_mpu6050/" + file), ',', 5, AccUnit::Lsb,
                          GyrUnit::Lsb, 100.0);
}

}  // namespace sc::testdata
