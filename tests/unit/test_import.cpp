// strapcal import (importers/import.hpp): the layouts loggers write, read through options alone.
// - Real recordings of tests/data/real/ (other people's files, as published): sample count,
//   rate, units, encoding and the first values as the file has them.
// - Count encodings derived in memory from a real int16 session: offset binary (16 and 20 bits)
//   and two's complement written unsigned are detected and undone exactly.
// - Epoch times with jitter and dropped samples: exact relative times, the time-quality figures
//   against what the generator put in, and the gap policy (short gaps counted, long ones an
//   error naming the line unless --max-gap-s allows them).
// - Every malformed input is one "<file>:<line>: <problem>" error.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "io/error.hpp"
#include "importers/import.hpp"
#include "io/session_csv.hpp"
#include "io/text_scan.hpp"

#ifndef SC_TEST_DATA_DIR
#error "SC_TEST_DATA_DIR must point to tests/data"
#endif

namespace {

const std::string kReal = std::string(SC_TEST_DATA_DIR) + "/real/";

sc::ImportOptions opts(const std::string &columns, double rate_hz = 0) {
  sc::ImportOptions o;
  o.columns = sc::parse_column_list(columns);
  o.rate_hz = rate_hz;
  return o;
}

sc::Session imp(const std::string &text, const sc::ImportOptions &o,
                sc::ImportReport *r = nullptr) {
  return sc::import_session(text.data(), text.size(), "in.txt", o, r);
}

// Import must fail with "in.txt:<line>: ..." (line > 0) or "in.txt: ..." (line 0) containing
// `what`, on one line.
void expect_error(const std::string &text, const sc::ImportOptions &o, int line,
                  const std::string &what) {
  try {
    imp(text, o);
    ADD_FAILURE() << "accepted:\n" << text.substr(0, 400);
  } catch (const sc::Error &e) {
    const std::string msg = e.what();
    const std::string prefix = line > 0 ? "in.txt:" + std::to_string(line) + ": " : "in.txt: ";
    EXPECT_EQ(msg.compare(0, prefix.size(), prefix), 0) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line: " << msg;
  }
}

// Non-blank, non-comment lines of a file, split on blanks/commas/tabs (an independent reading
// of the file to compare with).
std::vector<std::vector<std::string>> rows_of(const std::string &path) {
  std::ifstream f(path);
  std::vector<std::vector<std::string>> out;
  std::string line;
  while (std::getline(f, line)) {
    for (char &c : line)
      if (c == ',' || c == '\t' || c == '\r') c = ' ';
    std::istringstream is(line);
    std::vector<std::string> row;
    std::string w;
    while (is >> w) row.push_back(w);
    if (!row.empty()) out.push_back(row);
  }
  return out;
}

double mean_norm(const sc::Session &s, bool acc) {
  double sum = 0;
  for (const auto &x : s.samples) {
    const double *v = acc ? x.acc : x.gyr;
    sum += std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  }
  return sum / static_cast<double>(s.samples.size());
}

// ---- real recordings ----------------------------------------------------------------------------

TEST(ImportReal, MikoffMpu9150SpaceSeparatedNoHeaderNoTime) {
  const char *files[] = {"imu0.log", "imu1.log", "imu2.log", "imu3.log", "imu4.log"};
  for (const char *f : files) {
    const std::string path = kReal + "mikoff_mpu9150/" + f;
    const auto rows = rows_of(path);
    sc::ImportReport r;
    const sc::Session s = sc::import_session_file(
        path, opts("acc_x_mps2,acc_y_mps2,acc_z_mps2,gyr_x_rad_s,gyr_y_rad_s,gyr_z_rad_s", 100),
        &r);
    ASSERT_EQ(s.samples.size(), rows.size()) << f;
    EXPECT_GE(s.samples.size(), 15931u);  // PROVENANCE.txt: 15,931-15,969 rows
    EXPECT_LE(s.samples.size(), 15969u);
    EXPECT_EQ(r.sep, sc::text::Sep::Blanks);
    EXPECT_EQ(r.header_line, 0u);
    EXPECT_EQ(r.metadata_lines, 0u);
    EXPECT_EQ(r.file_columns, 6u);
    EXPECT_EQ(s.acc_unit, sc::AccUnit::Mps2);
    EXPECT_EQ(s.gyr_unit, sc::GyrUnit::RadS);
    EXPECT_FALSE(s.has_temp);
    EXPECT_TRUE(s.time.from_rate);
    EXPECT_EQ(s.time.rate_hz, 100.0);
    EXPECT_DOUBLE_EQ(s.samples.back().t_s, static_cast<double>(rows.size() - 1) / 100.0);
    // First and last rows exactly as written.
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(s.samples.front().acc[k], std::stod(rows.front()[std::size_t(k)])) << f;
      EXPECT_EQ(s.samples.back().gyr[k], std::stod(rows.back()[std::size_t(k) + 3])) << f;
    }
    // Units: gravity in m/s^2, rates of a hand-turned box in rad/s.
    EXPECT_NEAR(mean_norm(s, true), 9.8, 0.3) << f;
    EXPECT_LT(mean_norm(s, false), 1.0) << f;
  }
}

TEST(ImportReal, Tomisuarez2Mpu6050MetadataHeaderInt16) {
  struct F {
    const char *name;
    bool multi_pose;
  };
  const F files[] = {{"example_data_calibration.csv", true},
                     {"example_data_tinit_calc.csv", false},
                     {"imu_static_test.csv", false},
                     {"imu_90_x_rot.csv", false}};
  const std::string cols = "acc_x_lsb,acc_y_lsb,acc_z_lsb,gyr_x_lsb,gyr_y_lsb,gyr_z_lsb";
  for (const F &f : files) {
    const std::string path = kReal + "tomisuarez2_mpu6050/" + f.name;
    const auto rows = rows_of(path);  // 4 metadata lines and the header among them
    sc::ImportReport r;
    const sc::Session s = sc::import_session_file(path, opts(cols, 100), &r);
    ASSERT_EQ(s.samples.size(), rows.size() - 5) << f.name;
    EXPECT_EQ(r.sep, sc::text::Sep::Comma);
    EXPECT_EQ(r.metadata_lines, 4u) << f.name;  // Fs, Logging Type, Initialization/Waiting time
    EXPECT_EQ(r.header_line, 5u);
    EXPECT_EQ(r.first_data_line, 6u);
    EXPECT_EQ(s.acc_unit, sc::AccUnit::Lsb);
    EXPECT_EQ(s.gyr_unit, sc::GyrUnit::Lsb);
    EXPECT_EQ(s.acc_encoding, sc::CountEncoding::Signed) << f.name;
    EXPECT_EQ(s.gyr_encoding, sc::CountEncoding::Signed) << f.name;
    EXPECT_EQ(s.time.rate_hz, 100.0);
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(s.samples.front().acc[k], std::stod(rows[5][std::size_t(k)]));
      EXPECT_EQ(s.samples.back().gyr[k], std::stod(rows.back()[std::size_t(k) + 3]));
    }
    // int16 counts of a +-2 g part (16384 per g): the norm at rest is about 16384.
    if (!f.multi_pose) {
      EXPECT_NEAR(mean_norm(s, true), 16384, 1500) << f.name;
    }
    // The same with the metadata skipped explicitly.
    sc::ImportOptions o = opts(cols, 100);
    o.skip_lines = 4;
    const sc::Session s2 = sc::import_session_file(path, o, &r);
    EXPECT_EQ(s2.samples.size(), s.samples.size());
    EXPECT_EQ(r.header_line, 5u);
    // --skip-lines 3 leaves a metadata line between the skipped lines and the header: an error.
    o.skip_lines = 3;
    EXPECT_THROW(sc::import_session_file(path, o), sc::Error);
  }
  // The calibration file's gyro saturates at the int16 limit during turns (PROVENANCE.txt).
  const sc::Session c = sc::import_session_file(
      kReal + "tomisuarez2_mpu6050/example_data_calibration.csv", opts(cols, 100));
  std::size_t sat = 0;
  for (const auto &x : c.samples)
    for (double g : x.gyr) sat += std::abs(g) >= 32767;
  EXPECT_GT(sat, 0u);
}

TEST(ImportReal, TofupilotThermalTabSeparatedMicrosecondEpoch) {
  const std::string path = kReal + "tofupilot_thermal/imu_raw_data.csv";
  const auto rows = rows_of(path);
  sc::ImportReport r;
  const sc::Session s = sc::import_session_file(
      path,
      opts("t_us,gyr_x_rad_s,gyr_y_rad_s,gyr_z_rad_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,-,"
           "temp_degc"),
      &r);
  ASSERT_EQ(s.samples.size(), rows.size() - 1);
  EXPECT_EQ(s.samples.size(), 8400u);  // PROVENANCE.txt
  EXPECT_EQ(r.sep, sc::text::Sep::Tab);
  EXPECT_EQ(r.header_line, 1u);
  EXPECT_EQ(r.time_column, "t_us");
  EXPECT_TRUE(s.has_temp);
  EXPECT_EQ(s.acc_unit, sc::AccUnit::Mps2);
  // Times relative to the first sample, exactly: integer microseconds subtracted as integers.
  const long long us0 = std::stoll(rows[1][0]);
  EXPECT_EQ(s.t0_s, static_cast<double>(us0) / 1e6);
  EXPECT_EQ(s.samples[0].t_s, 0.0);
  for (std::size_t i : {std::size_t(1), std::size_t(4321), s.samples.size() - 1})
    EXPECT_EQ(s.samples[i].t_s, static_cast<double>(std::stoll(rows[i + 1][0]) - us0) / 1e6);
  // PROVENANCE.txt: 1.98 Hz (median step 0.505 s, max 0.511 s), no gaps, 70.7 minutes.
  EXPECT_FALSE(s.time.from_rate);
  EXPECT_NEAR(s.time.rate_hz, 1.98, 0.01);
  EXPECT_EQ(s.time.gaps, 0u);
  EXPECT_EQ(s.time.dropped, 0u);
  EXPECT_LT(s.time.jitter_max_s, 0.01);
  EXPECT_GT(s.time.jitter_rms_s, 0.0);
  EXPECT_NEAR(s.samples.back().t_s / 60, 70.7, 0.1);
  EXPECT_NEAR(s.samples[0].temp_degc, 51.6, 0.05);
  EXPECT_NEAR(s.samples[0].acc[2], -9.55, 0.01);  // z down
  EXPECT_EQ(s.samples[0].gyr[0], std::stod(rows[1][1]));
}

TEST(ImportReal, RoundTripThroughTheSessionCsv) {
  const std::string path = kReal + "tofupilot_thermal/imu_raw_data.csv";
  const sc::Session a = sc::import_session_file(
      path, opts("t_us,gyr_x_rad_s,gyr_y_rad_s,gyr_z_rad_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,-,"
                 "temp_degc"));
  const std::string text = sc::session_csv_text(a, "imported");
  const sc::Session b = sc::parse_session_csv(text.data(), text.size(), "rt.csv");
  ASSERT_EQ(a.samples.size(), b.samples.size());
  EXPECT_EQ(b.t0_s, a.t0_s);  // "# t0_s = ..." comment
  EXPECT_EQ(b.has_temp, true);
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    ASSERT_EQ(a.samples[i].t_s, b.samples[i].t_s);
    for (int k = 0; k < 3; ++k) {
      ASSERT_EQ(a.samples[i].acc[k], b.samples[i].acc[k]);
      ASSERT_EQ(a.samples[i].gyr[k], b.samples[i].gyr[k]);
    }
    ASSERT_EQ(a.samples[i].temp_degc, b.samples[i].temp_degc);
  }
  EXPECT_EQ(b.time.gaps, a.time.gaps);
  EXPECT_DOUBLE_EQ(b.time.rate_hz, a.time.rate_hz);
  // Importing the written session CSV (native names in the header) gives the same again.
  const sc::Session c = imp(text, sc::ImportOptions{});
  ASSERT_EQ(c.samples.size(), a.samples.size());
  EXPECT_EQ(c.samples.back().t_s, a.samples.back().t_s);
  EXPECT_EQ(c.samples.back().temp_degc, a.samples.back().temp_degc);
}

// ---- count encodings ----------------------------------------------------------------------------

// The tomisuarez2 calibration session (int16 counts, two's complement, signed) written again
// with every count mapped by `f`, with a t_s column.
std::string remapped(const sc::Session &s, long long (*f)(long long)) {
  std::string out = "t_s;ax;ay;az;gx;gy;gz\n";
  char b[160];
  for (std::size_t i = 0; i < s.samples.size(); ++i) {
    const auto &x = s.samples[i];
    std::snprintf(b, sizeof b, "%.2f;%lld;%lld;%lld;%lld;%lld;%lld\n", 0.01 * double(i),
                  f(std::llround(x.acc[0])), f(std::llround(x.acc[1])), f(std::llround(x.acc[2])),
                  f(std::llround(x.gyr[0])), f(std::llround(x.gyr[1])), f(std::llround(x.gyr[2])));
    out += b;
  }
  return out;
}

const sc::Session &calibration_session() {
  static const sc::Session s = sc::import_session_file(
      kReal + "tomisuarez2_mpu6050/example_data_calibration.csv",
      opts("acc_x_lsb,acc_y_lsb,acc_z_lsb,gyr_x_lsb,gyr_y_lsb,gyr_z_lsb", 100));
  return s;
}

void expect_same_counts(const sc::Session &a, const sc::Session &b) {
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t i = 0; i < a.samples.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      ASSERT_EQ(a.samples[i].acc[k], b.samples[i].acc[k]) << i;
      ASSERT_EQ(a.samples[i].gyr[k], b.samples[i].gyr[k]) << i;
    }
}

const std::string kLsbCols = "t_s,acc_x_lsb,acc_y_lsb,acc_z_lsb,gyr_x_lsb,gyr_y_lsb,gyr_z_lsb";

TEST(ImportEncoding, OffsetBinary16DetectedAndUndone) {
  const sc::Session &ref = calibration_session();
  const std::string text = remapped(ref, [](long long v) { return v + 32768; });
  sc::ImportReport r;
  const sc::Session s = imp(text, opts(kLsbCols), &r);
  EXPECT_EQ(r.sep, sc::text::Sep::Semicolon);
  EXPECT_EQ(s.acc_encoding, sc::CountEncoding::OffsetBinary);
  EXPECT_EQ(s.gyr_encoding, sc::CountEncoding::OffsetBinary);
  EXPECT_EQ(s.acc_bits, 16);
  EXPECT_EQ(s.gyr_bits, 16);
  expect_same_counts(ref, s);
  EXPECT_NE(sc::describe_import(s, r).find("offset binary, 16 bits"), std::string::npos);
  // Given explicitly: the same.
  sc::ImportOptions o = opts(kLsbCols);
  o.encoding = sc::EncodingChoice::Offset;
  o.bits = 16;
  expect_same_counts(ref, imp(text, o));
  o.bits = 0;  // width detected
  expect_same_counts(ref, imp(text, o));
  // Forced two's complement: nothing converted.
  o.encoding = sc::EncodingChoice::Twos;
  const sc::Session t = imp(text, o);
  EXPECT_EQ(t.samples[0].acc[0], ref.samples[0].acc[0] + 32768);
  EXPECT_EQ(t.acc_encoding, sc::CountEncoding::Signed);
}

TEST(ImportEncoding, OffsetBinary20BitsDetected) {
  const sc::Session &ref = calibration_session();
  const std::string text = remapped(ref, [](long long v) { return v + (1LL << 19); });
  const sc::Session s = imp(text, opts(kLsbCols));
  EXPECT_EQ(s.acc_encoding, sc::CountEncoding::OffsetBinary);
  EXPECT_EQ(s.acc_bits, 20);
  EXPECT_EQ(s.gyr_bits, 20);
  expect_same_counts(ref, s);
}

TEST(ImportEncoding, TwosComplementWrittenUnsignedDetectedAndUndone) {
  const sc::Session &ref = calibration_session();
  const std::string text = remapped(ref, [](long long v) { return v < 0 ? v + 65536 : v; });
  const sc::Session s = imp(text, opts(kLsbCols));
  EXPECT_EQ(s.acc_encoding, sc::CountEncoding::TwosUnsigned);
  EXPECT_EQ(s.gyr_encoding, sc::CountEncoding::TwosUnsigned);
  EXPECT_EQ(s.gyr_bits, 16);
  expect_same_counts(ref, s);
  sc::ImportOptions o = opts(kLsbCols);
  o.encoding = sc::EncodingChoice::Twos;
  o.bits = 16;
  expect_same_counts(ref, imp(text, o));
}

TEST(ImportEncoding, SignedCountsAreLeftAlone) {
  const sc::Session &ref = calibration_session();
  const sc::Session s = imp(remapped(ref, [](long long v) { return v; }), opts(kLsbCols));
  EXPECT_EQ(s.acc_encoding, sc::CountEncoding::Signed);
  EXPECT_EQ(s.gyr_encoding, sc::CountEncoding::Signed);
  expect_same_counts(ref, s);
}

TEST(ImportEncoding, AmbiguousOrOutOfRangeCountsAreErrors) {
  // An accelerometer alone (gyro in dps), every axis positive: a corner-up pose in two's
  // complement or offset binary near zero? Auto refuses to guess; --encoding twos reads it.
  std::string t;
  for (int i = 0; i < 50; ++i)
    t += std::to_string(i) + "," + std::to_string(1180 + i % 3) + ",1182," +
         std::to_string(1185 - i % 2) + ",0.1,-0.2,0.05\n";
  const std::string cols = "t_ms,acc_x_lsb,acc_y_lsb,acc_z_lsb,gyr_x_dps,gyr_y_dps,gyr_z_dps";
  expect_error(t, opts(cols), 0, "give --encoding");
  sc::ImportOptions o = opts(cols);
  o.encoding = sc::EncodingChoice::Twos;
  EXPECT_EQ(imp(t, o).samples[0].acc[0], 1180);
  // A count outside the stated width names its line.
  const sc::Session &ref = calibration_session();
  std::string text = remapped(ref, [](long long v) { return v + 32768; });
  text.replace(text.find('\n', 200) + 1, 0, "9.99;70000;1;2;3;4;5\n");
  o = opts(kLsbCols);
  o.encoding = sc::EncodingChoice::Offset;
  o.bits = 16;
  // The inserted row breaks the time order first; give it a valid time by checking the width
  // error on a copy whose times are all rewritten by the rate instead.
  sc::ImportOptions r = opts("-,acc_x_lsb,acc_y_lsb,acc_z_lsb,gyr_x_lsb,gyr_y_lsb,gyr_z_lsb", 100);
  r.encoding = sc::EncodingChoice::Offset;
  r.bits = 16;
  const std::size_t line = static_cast<std::size_t>(
      std::count(text.begin(), text.begin() + static_cast<long>(text.find("9.99;")), '\n') + 1);
  expect_error(text, r, static_cast<int>(line), "does not fit offset binary, 16 bits");
  // Encoding options on a file without counts.
  expect_error(
      "t_s,acc_x_g,acc_y_g,acc_z_g,gyr_x_dps,gyr_y_dps,gyr_z_dps\n0,0,0,1,0,0,0\n",
      [] {
        sc::ImportOptions x;
        x.encoding = sc::EncodingChoice::Offset;
        return x;
      }(),
      0, "apply to counts");
}

// ---- time ---------------------------------------------------------------------------------------

struct Epoch {
  std::string text;
  std::vector<long long> us;  // the timestamps written, microseconds
};

// 100 Hz from 1.7e9 s, timestamps jittered uniformly by +-jitter_us, runs of samples dropped
// after the given indices (index, count). Written as "<s>.<6 digits>" (decimal seconds) or as
// integer microseconds.
Epoch epoch_file(bool decimal, long long jitter_us, std::vector<std::pair<int, int>> drops,
                 int n = 3000) {
  std::mt19937_64 eng(42);
  std::uniform_int_distribution<long long> u(-jitter_us, jitter_us);
  Epoch e;
  e.text = decimal ? "t_s,acc_x_lsb,acc_y_lsb,acc_z_lsb,gyr_x_lsb,gyr_y_lsb,gyr_z_lsb\n"
                   : "t_us,acc_x_lsb,acc_y_lsb,acc_z_lsb,gyr_x_lsb,gyr_y_lsb,gyr_z_lsb\n";
  std::size_t d = 0;
  for (int i = 0; i < n; ++i) {
    const long long us = 1700000000LL * 1000000 + 123456 + 10000LL * i + u(eng);
    if (d < drops.size() && i > drops[d].first && i <= drops[d].first + drops[d].second) {
      if (i == drops[d].first + drops[d].second) ++d;
      continue;
    }
    char b[128];
    if (decimal)
      std::snprintf(b, sizeof b, "%lld.%06lld,%d,2,2048,-3,4,%d\n", us / 1000000, us % 1000000,
                    i % 7, i % 5);
    else
      std::snprintf(b, sizeof b, "%lld,%d,2,2048,-3,4,%d\n", us, i % 7, i % 5);
    e.text += b;
    e.us.push_back(us);
  }
  return e;
}

TEST(ImportTime, EpochWithJitterAndDroppedSamples) {
  // Jitter +-2 ms on a 10 ms period (steps 6..14 ms), runs of 1, 3 and 7 samples dropped.
  for (bool decimal : {true, false}) {
    const Epoch e = epoch_file(decimal, 2000, {{500, 1}, {1200, 3}, {2500, 7}});
    const sc::Session s = imp(e.text, sc::ImportOptions{});
    ASSERT_EQ(s.samples.size(), e.us.size());
    EXPECT_EQ(s.samples.size(), 3000u - 11u);
    // Relative times exact to far below a microsecond (a plain double of 1.7e9 s is only good
    // to 0.24 us: this catches an importer that parses the epoch as one double).
    EXPECT_EQ(s.t0_s, static_cast<double>(e.us[0]) / 1e6);
    double worst = 0;
    for (std::size_t i = 0; i < e.us.size(); ++i)
      worst = std::max(worst, std::abs(s.samples[i].t_s - double(e.us[i] - e.us[0]) / 1e6));
    EXPECT_LT(worst, 1e-12) << (decimal ? "decimal seconds" : "integer microseconds");
    const sc::TimeQuality &q = s.time;
    EXPECT_FALSE(q.from_rate);
    EXPECT_NEAR(q.rate_hz, 100.0, 0.5);
    EXPECT_EQ(q.gaps, 3u);
    EXPECT_EQ(q.dropped, 11u);
    EXPECT_NEAR(q.longest_gap_s, 0.08, 0.0041);
    // Uniform +-a on each timestamp: the step deviation has rms a*sqrt(2/3) and is below 2a.
    EXPECT_NEAR(q.jitter_rms_s, 0.002 * std::sqrt(2.0 / 3.0), 0.0002);
    EXPECT_LE(q.jitter_max_s, 0.004 + 1e-9);
    EXPECT_GT(q.jitter_max_s, 0.003);
    EXPECT_EQ(q.max_gap_s, 0.1);
  }
}

TEST(ImportTime, JitterOfNearlyHalfAPeriodIsNotAGap) {
  // Every sample late by a random 0..4.9 ms on a 10 ms period (steps 5.1..14.9 ms), and one
  // isolated sample 4.9 ms late: no step counts as a gap. The nominal step is the median, so
  // this holds while late samples are spread at random (a strictly alternating late/on-time
  // pattern would make the median one of the two modes: not a logger's behaviour).
  std::mt19937_64 eng(7);
  std::uniform_real_distribution<double> late(0.0, 4.9);
  for (bool random : {true, false}) {
    std::string t = "t_ms,acc_x_g,acc_y_g,acc_z_g,gyr_x_dps,gyr_y_dps,gyr_z_dps\n";
    for (int i = 0; i < 400; ++i) {
      char b[96];
      const double d = random ? late(eng) : (i == 200 ? 4.9 : 0.0);
      std::snprintf(b, sizeof b, "%.4f,0,0,1,0,0,0\n", 10.0 * i + d);
      t += b;
    }
    const sc::Session s = imp(t, sc::ImportOptions{});
    EXPECT_EQ(s.time.gaps, 0u) << random;
    EXPECT_EQ(s.time.dropped, 0u);
    EXPECT_LT(s.time.jitter_max_s, 0.0051) << random;
    EXPECT_GT(s.time.jitter_max_s, random ? 0.003 : 0.0048) << random;
    EXPECT_NEAR(s.time.rate_hz, 100, random ? 5.0 : 1e-6);
  }
}

TEST(ImportTime, LongGapIsAnErrorNamingTheLineUnlessAllowed) {
  // 0.5 s missing at 100 Hz (the default limit is 0.1 s): samples 1001..1049 dropped, so the
  // row after the gap is the 1002nd data row, on line 1003 (header on line 1).
  const Epoch e = epoch_file(false, 0, {{1000, 49}});
  expect_error(e.text, sc::ImportOptions{}, 1003, "gap of 0.5 s before this row");
  expect_error(e.text, sc::ImportOptions{}, 1003, "--max-gap-s");
  sc::ImportOptions o;
  o.max_gap_s = 1.0;
  const sc::Session s = imp(e.text, o);
  EXPECT_EQ(s.time.gaps, 1u);
  EXPECT_EQ(s.time.dropped, 49u);
  EXPECT_DOUBLE_EQ(s.time.longest_gap_s, 0.5);
  // At 2 Hz the limit is 5 steps (2.5 s): a 2 s gap passes, a 3 s one does not.
  auto slow = [](double gap_s) {
    std::string t = "t_s,acc_x_g,acc_y_g,acc_z_g,gyr_x_dps,gyr_y_dps,gyr_z_dps\n";
    for (int i = 0; i < 40; ++i)
      t += std::to_string(0.5 * i + (i >= 20 ? gap_s - 0.5 : 0.0)) + ",0,0,1,0,0,0\n";
    return t;
  };
  EXPECT_EQ(imp(slow(2.0), sc::ImportOptions{}).time.dropped, 3u);
  expect_error(slow(3.0), sc::ImportOptions{}, 22, "limit of 2.5 s");
}

// ---- malformed input ----------------------------------------------------------------------------

const std::string kHead = "t_s,acc_x_lsb,acc_y_lsb,acc_z_lsb,gyr_x_lsb,gyr_y_lsb,gyr_z_lsb\n";

std::string good_rows(int n, int t0 = 0) {
  std::string s;
  for (int i = t0; i < t0 + n; ++i)
    s += std::to_string(0.01 * i) + "," + std::to_string(i % 9 - 4) + ",-2,2048,-3,4,5\n";
  return s;
}

TEST(ImportBad, EachProblemIsOneErrorNamingFileAndLine) {
  const sc::ImportOptions none;
  expect_error("", none, 1, "empty file");
  expect_error("# only\n\n", none, 1, "empty file");
  expect_error(kHead, none, 1, "no rows of numbers");
  // A NaN cell, an infinity, text, an empty field: the line and the column are named.
  expect_error(kHead + good_rows(5) + "0.05,1,2,nan,4,5,6\n" + good_rows(5, 6), none, 7,
               "NaN or infinity in field 4 (acc_z_lsb)");
  expect_error(kHead + good_rows(300) + "3.00,1,2,3,inf,5,6\n", none, 302, "NaN or infinity");
  expect_error(kHead + good_rows(300) + "3.00,1,2,3,x4,5,6\n", none, 302,
               "not a number in field 5");
  // The same text in a column that is used, inside the detection sample: named as well.
  expect_error(kHead + good_rows(5) + "0.05,1,2,3,x4,5,6\n" + good_rows(5, 6), none, 7,
               "not a number in field 5 (gyr_x_lsb)");
  expect_error(kHead + good_rows(300) + "3.00,1,,3,4,5,6\n", none, 302, "empty field");
  // Truncated and long rows.
  expect_error(kHead + good_rows(300) + "3.00,1,2,3", none, 302, "truncated row: 4 of 7 fields");
  expect_error(kHead + good_rows(300) + "3.00,1,2,3,4,5,6,7\n", none, 302, "too many fields");
  // A row that is not numbers among the first rows (inside the detection sample).
  expect_error(kHead + good_rows(5) + "oops,1,2\n" + good_rows(5, 6), none, 7,
               "not a row of 7 numbers");
  // Time order.
  expect_error(kHead + good_rows(300) + "2.50,1,2,3,4,5,6\n", none, 302, "not sorted");
  expect_error(kHead + good_rows(300) + "2.99,1,2,3,4,5,6\n", none, 302, "repeated timestamp");
  // Columns: unknown name in the header, a count that does not match, no time and no rate,
  // time and rate both.
  expect_error("t_s,ax,ay,az,gx,gy,gz\n" + good_rows(5), none, 1, "unknown column \"ax\"");
  expect_error(kHead + good_rows(5),
               opts("acc_x_lsb,acc_y_lsb,acc_z_lsb,gyr_x_lsb,gyr_y_lsb,gyr_z_lsb", 100), 2,
               "the file has 7 columns (comma separated), --columns lists 6");
  expect_error(kHead + good_rows(5),
               opts("-,acc_x_lsb,acc_y_lsb,acc_z_lsb,gyr_x_lsb,gyr_y_lsb,gyr_z_lsb"), 0,
               "no time column: give --rate");
  expect_error(kHead + good_rows(5), opts(kLsbCols, 100), 0, "exclude each other");
  expect_error(good_rows(5), none, 1, "no header row: name the file's columns with --columns");
  // Two header-like rows above the data: metadata cannot be told from the header.
  expect_error("name,a,b,c,d,e,f\n" + kHead + good_rows(5), none, 1, "--skip-lines");
  sc::ImportOptions skip;
  skip.skip_lines = 1;
  EXPECT_EQ(imp("name,a,b,c,d,e,f\n" + kHead + good_rows(5), skip).samples.size(), 5u);
}

TEST(ImportBad, ColumnListErrors) {
  auto err = [](const std::string &spec, const std::string &what) {
    try {
      sc::parse_column_list(spec);
      ADD_FAILURE() << spec;
    } catch (const sc::Error &e) {
      EXPECT_EQ(std::string(e.what()).rfind("--columns: ", 0), 0u) << e.what();
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  err("", "empty");
  err("acc_x_lsb,acc_y_lsb,acc_z_lsb,gyr_x_lsb,gyr_y_lsb", "missing column gyr_z");
  err("acc_x_lsb,acc_y_lsb,acc_z_mps2,gyr_x_lsb,gyr_y_lsb,gyr_z_lsb", "mix units");
  err("acc_x_lsb,acc_x_lsb,acc_z_lsb,gyr_x_lsb,gyr_y_lsb,gyr_z_lsb", "repeated");
  err("t_s,t_us,acc_x_lsb,acc_y_lsb,acc_z_lsb,gyr_x_lsb,gyr_y_lsb,gyr_z_lsb", "more than one time");
  err("acc_x_mg,acc_y_lsb,acc_z_lsb,gyr_x_lsb,gyr_y_lsb,gyr_z_lsb", "unknown column \"acc_x_mg\"");
  // Blanks as separators of the list are accepted too.
  EXPECT_EQ(sc::parse_column_list("- acc_x_g acc_y_g acc_z_g gyr_x_dps gyr_y_dps gyr_z_dps").size(),
            7u);
}

TEST(ImportBad, HugeOrBinaryFieldIsQuotedShortAndEscaped) {
  // A 5 MB field with control bytes: the message stays short, escapes the bytes, gives the size.
  std::string junk(5 * 1000 * 1000, 'z');
  junk[3] = '\x01';
  junk[4] = '\xff';
  const std::string text = kHead + good_rows(3) + "0.03,1,2," + junk + ",4,5,6\n";
  try {
    imp(text, sc::ImportOptions{});
    ADD_FAILURE();
  } catch (const sc::Error &e) {
    const std::string m = e.what();
    EXPECT_LT(m.size(), 250u) << m.size();
    EXPECT_NE(m.find("zzz\\x01\\xFF"), std::string::npos) << m;
    EXPECT_NE(m.find("(5000000 bytes)"), std::string::npos) << m;
    EXPECT_EQ(m.rfind("in.txt:5: ", 0), 0u) << m;
  }
}

TEST(ImportAccepts, BomCrlfCommentsSemicolonsBlankRunsAndSkippedColumns) {
  // BOM, CRLF, comment and blank lines, a semicolon file with text in a skipped column.
  const std::string t =
      "\xEF\xBB\xBF# exported by a logger\r\n"
      "time;ax;ay;az;gx;gy;gz;status;mx\r\n"
      "0.000; 1; 2; 3; 4; 5; 6;OK;0.1\r\n"
      "\r\n"
      "0.010; 1; 2; 3; 4; 5; 6;OK;0.2\r\n"
      "# mid-file comment\r\n"
      "0.020; 1; 2; 3; 4; 5; 6;OK;0.3\r\n";
  sc::ImportReport r;
  // The status column is text: skipped by --columns, never parsed.
  const sc::ImportOptions o =
      opts("t_s,acc_x_lsb,acc_y_lsb,acc_z_lsb,gyr_x_lsb,gyr_y_lsb,gyr_z_lsb,-,-");
  const sc::Session s = imp(t, o, &r);
  EXPECT_EQ(r.sep, sc::text::Sep::Semicolon);
  EXPECT_EQ(r.header_line, 2u);
  ASSERT_EQ(s.samples.size(), 3u);
  EXPECT_EQ(s.samples[2].t_s, 0.02);
  EXPECT_EQ(s.samples[2].gyr[2], 6);
  // Runs of blanks and tabs, no header, milliseconds.
  const sc::Session b = imp("  0   1\t 2 3  4 5 6\n10 1 2 3 4 5 6  \n20\t1 2 3 4 5 6\n",
                            opts("t_ms acc_x_lsb acc_y_lsb acc_z_lsb gyr_x_lsb gyr_y_lsb "
                                 "gyr_z_lsb"));
  ASSERT_EQ(b.samples.size(), 3u);
  EXPECT_EQ(b.samples[1].t_s, 0.01);
  EXPECT_EQ(b.samples[2].acc[1], 2);
}

}  // namespace
