// Session CSV and imu_tk readers/writers: exact round trips, the accepted variations (comments,
// CRLF, blanks, column order, no temperature), and one test per kind of bad input, each checking
// that the single error line names the file, the line and the problem.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>

#include <unistd.h>

#include "expect_error_code.hpp"
#include "io/error.hpp"
#include "io/files.hpp"
#include "io/session_csv.hpp"
#include "sim/sim.hpp"

namespace {

const std::string kHeader =
    "t_s,acc_x_lsb,acc_y_lsb,acc_z_lsb,gyr_x_lsb,gyr_y_lsb,gyr_z_lsb,temp_degc\n";

sc::Session parse(const std::string &text, const std::string &name = "s.csv") {
  return sc::parse_session_csv(text.data(), text.size(), name);
}

// Parsing must fail with "<name>:<line>: ..." containing `what`.
void expect_error(const std::string &text, int line, const std::string &what) {
  try {
    parse(text, "bad.csv");
    ADD_FAILURE() << "accepted:\n" << text;
  } catch (const sc::Error &e) {
    const std::string msg = e.what();
    const std::string prefix = "bad.csv:" + std::to_string(line) + ": ";
    EXPECT_EQ(msg.compare(0, prefix.size(), prefix), 0) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line: " << msg;
  }
}

std::string rows(int n, double dt = 0.01, double t0 = 0) {
  std::string s;
  for (int i = 0; i < n; ++i) {
    char b[128];
    std::snprintf(b, sizeof b, "%.17g,%d,%d,%d,%d,%d,%d,25.5\n", t0 + i * dt, i, -i, 2000 + i, 3,
                  -4, 5);
    s += b;
  }
  return s;
}

bool same(const sc::Session &a, const sc::Session &b) {
  if (a.acc_unit != b.acc_unit || a.gyr_unit != b.gyr_unit || a.has_temp != b.has_temp ||
      a.samples.size() != b.samples.size())
    return false;
  for (std::size_t k = 0; k < a.samples.size(); ++k) {
    const sc::Sample &x = a.samples[k], &y = b.samples[k];
    if (x.t_s != y.t_s) return false;
    for (int i = 0; i < 3; ++i)
      if (x.acc[i] != y.acc[i] || x.gyr[i] != y.gyr[i]) return false;
    if (a.has_temp && x.temp_degc != y.temp_degc) return false;
  }
  return true;
}

std::string tmp_path(const std::string &leaf) {
  const char *d = std::getenv("TMPDIR");
  return std::string(d ? d : "/tmp") + "/sc_test_session_csv_" + std::to_string(::getpid()) + "_" +
         leaf;
}

TEST(SessionCsv, SimulatedSessionRoundTripsExactlyThroughAFile) {
  sc::sim::Config cfg;
  cfg.seed = 3;
  const auto r = sc::sim::simulate(sc::sim::random_unit(3), sc::sim::default_plan(), cfg);
  const std::string path = tmp_path("rt.csv");
  sc::write_session_csv(path, r.session, "simulated\nsecond comment line");
  const sc::Session back = sc::read_session_csv(path);
  EXPECT_TRUE(same(r.session, back));
  EXPECT_EQ(back.source, path);
  std::remove(path.c_str());
}

TEST(SessionCsv, PhysicalUnitsRoundTripBitExactly) {
  // Arbitrary doubles (full mantissas, tiny and large exponents) survive write + read.
  std::mt19937_64 eng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  for (auto units : {std::make_pair(sc::AccUnit::Mps2, sc::GyrUnit::RadS),
                     std::make_pair(sc::AccUnit::G, sc::GyrUnit::Dps)}) {
    sc::Session s;
    s.acc_unit = units.first;
    s.gyr_unit = units.second;
    double t = 1e-3;
    for (int k = 0; k < 2000; ++k) {
      sc::Sample x;
      t += 0.01 * (1 + 0.1 * u(eng));
      x.t_s = t;
      for (int i = 0; i < 3; ++i) {
        x.acc[i] = u(eng) * std::pow(10.0, (k % 40) - 20);
        x.gyr[i] = u(eng) * 1e-7;
      }
      x.temp_degc = 25 + u(eng);
      s.samples.push_back(x);
    }
    const std::string text = sc::session_csv_text(s);
    EXPECT_TRUE(same(s, parse(text)));
  }
}

TEST(SessionCsv, AcceptsCommentsCrlfBlanksAnyColumnOrderAndNoTemperature) {
  const std::string text =
      "# recorded by hand\r\n"
      " gyr_z_dps , t_s,acc_y_g,acc_x_g,acc_z_g,gyr_x_dps,gyr_y_dps\r\n"
      "0.5, 0 ,0.1,0.2,1.0,+1,-2\r\n"
      "# a comment between rows\n"
      "\n"
      "0.25,0.01,1e-3,-0.5E1,1.,2,3\n"
      "-1,0.02,0,0,0,0,0";  // no final newline
  const sc::Session s = parse(text);
  EXPECT_EQ(s.acc_unit, sc::AccUnit::G);
  EXPECT_EQ(s.gyr_unit, sc::GyrUnit::Dps);
  EXPECT_FALSE(s.has_temp);
  ASSERT_EQ(s.samples.size(), 3u);
  EXPECT_EQ(s.samples[0].gyr[2], 0.5);
  EXPECT_EQ(s.samples[0].acc[0], 0.2);
  EXPECT_EQ(s.samples[0].gyr[0], 1.0);
  EXPECT_EQ(s.samples[1].t_s, 0.01);
  EXPECT_EQ(s.samples[1].acc[0], -5.0);
  EXPECT_EQ(s.samples[1].acc[1], 1e-3);
  EXPECT_TRUE(std::isnan(s.samples[1].temp_degc));
  EXPECT_EQ(s.samples[2].gyr[2], -1.0);
  // Unit factors.
  EXPECT_EQ(sc::acc_unit_to_mps2(sc::AccUnit::G), 9.80665);
  EXPECT_NEAR(sc::gyr_unit_to_rad_s(sc::GyrUnit::Dps), 0.017453292519943295, 1e-18);
  EXPECT_ERROR_CODE(sc::acc_unit_to_mps2(sc::AccUnit::Lsb), sc::ErrorCode::BadInput);
}

TEST(SessionCsvBad, EmptyFile) {
  expect_error("", 1, "empty file");
  expect_error("# only a comment\n\n", 2, "empty file");
}
TEST(SessionCsvBad, HeaderWithoutRows) {
  expect_error(std::string("# c\n") + kHeader, 3, "no data rows");
}
TEST(SessionCsvBad, UnknownColumn) {
  expect_error("t_s,acc_x_lsb,acc_y_lsb,acc_z_lsb,gyr_x_lsb,gyr_y_lsb,gyr_z_lsb,mag_x_ut\n", 1,
               "unknown column \"mag_x_ut\"");
  expect_error("time,acc_x_lsb\n", 1, "unknown column \"time\"");
}
TEST(SessionCsvBad, UnknownUnit) {
  expect_error("# c\nt_s,acc_x_mg,acc_y_mg,acc_z_mg,gyr_x_lsb,gyr_y_lsb,gyr_z_lsb\n", 2,
               "unknown unit \"mg\"");
  expect_error("t_s,acc_x_lsb,acc_y_lsb,acc_z_lsb,gyr_x_rpm,gyr_y_lsb,gyr_z_lsb\n", 1,
               "unknown unit \"rpm\"");
}
TEST(SessionCsvBad, MissingRepeatedOrMixedColumns) {
  expect_error("t_s,acc_x_lsb,acc_y_lsb,acc_z_lsb,gyr_x_lsb,gyr_y_lsb\n0,1,2,3,4,5\n", 1,
               "missing column gyr_z");
  expect_error("t_s,acc_x_lsb,acc_x_lsb,acc_z_lsb,gyr_x_lsb,gyr_y_lsb,gyr_z_lsb\n", 1,
               "repeated column \"acc_x_lsb\"");
  expect_error("t_s,acc_x_lsb,acc_y_g,acc_z_lsb,gyr_x_lsb,gyr_y_lsb,gyr_z_lsb\n", 1, "mix units");
}
TEST(SessionCsvBad, NaN) {
  expect_error(kHeader + rows(3) + "0.03,1,2,nan,4,5,6,25\n", 5, "NaN or infinity");
}
TEST(SessionCsvBad, Infinity) {
  expect_error(kHeader + rows(3) + "0.03,1,2,3,4,5,6,-inf\n", 5, "NaN or infinity");
  expect_error(kHeader + rows(1) + "0.01,1,2,3,4,5,6,1e999\n", 3, "out of range");
}
TEST(SessionCsvBad, TruncatedRow) {
  std::string t = kHeader + rows(4);
  t += "0.04,1,2,3,4";  // the file ends mid-row
  expect_error(t, 6, "truncated row: 5 of 8 fields");
  expect_error(kHeader + rows(2) + "0.02,1,2,3,4,5,6,25,7\n", 4, "too many fields");
  expect_error(kHeader + rows(2) + "0.02,1,2,,4,5,6,25\n", 4, "empty field");
}
TEST(SessionCsvBad, NotANumber) {
  expect_error(kHeader + "0,1,2,3,4,5,6,25\n0.01,1,2,3x,4,5,6,25\n", 3, "not a number");
  expect_error(kHeader + "0,1,2,3,4,5,six,25\n", 2, "not a number in field 7 (gyr_z)");
}
TEST(SessionCsvBad, UnsortedTimestamps) {
  expect_error(kHeader + rows(5) + "0.02,1,2,3,4,5,6,25\n", 7, "not sorted");
}
TEST(SessionCsvBad, RepeatedTimestamp) {
  expect_error(kHeader + rows(5) + "0.04,1,2,3,4,5,6,25\n", 7, "repeated timestamp");
}
TEST(SessionCsvBad, Gap) {
  // Policy (io/time_quality.hpp): gaps up to the limit (default: the longer of 0.1 s and 5
  // median steps) are accepted and counted; a longer one is an error on the row after it. A
  // comment line before it must not shift the line number.
  // 10 ms steps, then 60 ms (5 samples dropped): accepted and counted.
  const sc::Session s = parse(kHeader + rows(10) + "# note\n" + rows(5, 0.01, 0.15));
  EXPECT_EQ(s.time.gaps, 1u);
  EXPECT_EQ(s.time.dropped, 5u);
  EXPECT_NEAR(s.time.longest_gap_s, 0.06, 1e-12);
  EXPECT_NEAR(s.time.rate_hz, 100, 1e-6);
  // 10 ms steps, then 0.2 s: beyond the 0.1 s limit.
  expect_error(kHeader + rows(10) + "# note\n" + rows(5, 0.01, 0.29), 13, "gap of 0.2 s");
  // ... unless the limit is raised.
  const std::string t = kHeader + rows(10) + rows(5, 0.01, 0.29);
  EXPECT_EQ(sc::parse_session_csv(t.data(), t.size(), "s.csv", 0.25).time.dropped, 19u);
}
TEST(SessionCsvBad, LongFieldsAreQuotedShortWithBytesEscaped) {
  // A damaged 2 MB field with control bytes must not be printed whole.
  std::string junk(2000000, '7');
  junk[2] = '\x02';
  const std::string text = kHeader + rows(2) + "0.02,1,2," + junk + "x,4,5,6,25\n";
  try {
    parse(text, "bad.csv");
    ADD_FAILURE();
  } catch (const sc::Error &e) {
    const std::string m = e.what();
    EXPECT_LT(m.size(), 200u);
    EXPECT_EQ(m.rfind("bad.csv:4: not a number in field 4 (acc_z): \"77\\x02777", 0), 0u) << m;
    EXPECT_NE(m.find("(2000001 bytes)"), std::string::npos) << m;
  }
  // The same in a header.
  expect_error(std::string(300, 'q') + "\n", 1, "...\" (300 bytes)");
}
TEST(SessionCsv, ByteOrderMarkAndEpochComment) {
  const std::string text = "\xEF\xBB\xBF# t0_s = 1700000000.25\n" + kHeader + rows(3);
  const sc::Session s = parse(text);
  EXPECT_EQ(s.samples.size(), 3u);
  EXPECT_EQ(s.t0_s, 1700000000.25);
  // The writer emits t0_s, and the text reads back to the same.
  const std::string w = sc::session_csv_text(s);
  EXPECT_NE(w.find("# t0_s = 1700000000.25\n"), std::string::npos);
  EXPECT_EQ(parse(w).t0_s, s.t0_s);
}
TEST(SessionCsvBad, NothingReturnedAndFileNamedFromDisk) {
  const std::string path = tmp_path("bad.csv");
  const std::string text = kHeader + rows(3) + "0.03,1,2,3,4,5,6,nan\n";
  sc::write_file_atomic(path, text);
  try {
    sc::read_session_csv(path);
    ADD_FAILURE();
  } catch (const sc::Error &e) {
    EXPECT_EQ(std::string(e.what()).rfind(path + ":5: ", 0), 0u) << e.what();
  }
  std::remove(path.c_str());
  EXPECT_ERROR_CODE(sc::read_session_csv(path), sc::ErrorCode::Io);  // missing file
}

TEST(SessionCsvWriter, RefusesWhatTheReaderWouldReject) {
  sc::Session s;
  s.samples.resize(2);
  s.samples[1].t_s = 0.01;
  s.samples[1].acc[1] = std::nan("");
  EXPECT_ERROR_CODE(sc::session_csv_text(s), sc::ErrorCode::BadInput);
  s.samples[1].acc[1] = 0;
  s.samples[1].t_s = 0;
  EXPECT_ERROR_CODE(sc::session_csv_text(s), sc::ErrorCode::BadInput);
}

// ---- imu_tk
// --------------------------------------------------------------------------------------

std::string tk_rows(int n, double dt, double t0, double jitter = 0, int skip = -1) {
  std::string s;
  for (int i = 0; i < n; ++i) {
    if (i == skip) continue;
    char b[128];
    std::snprintf(b, sizeof b, "%.9f %d\t%d  %d\n", t0 + i * dt + ((i % 2) ? jitter : -jitter), i,
                  2 * i, -i);
    s += b;
  }
  return s;
}

sc::Session tk(const std::string &a, const std::string &g) {
  return sc::parse_imutk(a.data(), a.size(), "acc.txt", g.data(), g.size(), "gyr.txt");
}

TEST(ImuTk, MatchesByTimestampAndDropsUnpairedEnds) {
  // Gyro starts 3 samples later and ends 2 earlier, with 1 ms jitter on a 10 ms period.
  const std::string a = tk_rows(100, 0.01, 0.0);
  const std::string g = "# gyro\n" + tk_rows(95, 0.01, 0.03, 0.001);
  const sc::Session s = tk(a, g);
  ASSERT_EQ(s.samples.size(), 95u);
  EXPECT_FALSE(s.has_temp);
  EXPECT_EQ(s.acc_unit, sc::AccUnit::Lsb);
  EXPECT_EQ(s.samples[0].t_s, 0.03);  // accelerometer time
  EXPECT_EQ(s.samples[0].acc[0], 3);
  EXPECT_EQ(s.samples[0].gyr[0], 0);
  EXPECT_EQ(s.samples[94].acc[0], 97);
  EXPECT_EQ(s.samples[94].gyr[1], 188);
  EXPECT_TRUE(std::isnan(s.samples[5].temp_degc));
}

TEST(ImuTk, WriteReadRoundTrip) {
  sc::sim::Config cfg;
  sc::sim::Plan p = sc::sim::static_plan(5);
  const auto r = sc::sim::simulate(sc::sim::random_unit(1), p, cfg);
  const std::string pa = tmp_path("acc.txt"), pg = tmp_path("gyr.txt");
  sc::write_imutk(pa, pg, r.session);
  const sc::Session s = sc::read_imutk(pa, pg);
  sc::Session ref = r.session;
  ref.has_temp = false;
  EXPECT_TRUE(same(ref, s));
  std::remove(pa.c_str());
  std::remove(pg.c_str());
}

TEST(ImuTkBad, UnmatchedSampleInsideIsAnError) {
  // A gyro sample missing in the middle: the accelerometer sample at t = 0.5 has no partner.
  const std::string a = tk_rows(100, 0.01, 0.0);
  const std::string g = tk_rows(100, 0.01, 0.0, 0.0, 50);
  try {
    tk(a, g);
    ADD_FAILURE();
  } catch (const sc::Error &e) {
    EXPECT_EQ(std::string(e.what()).rfind("acc.txt:51: no gyro sample", 0), 0u) << e.what();
  }
}

TEST(ImuTkBad, EachKindNamesFileAndLine) {
  const std::string good = tk_rows(10, 0.01, 0.0);
  auto err = [&](const std::string &bad_gyr, const std::string &expect) {
    try {
      tk(good, bad_gyr);
      ADD_FAILURE() << bad_gyr;
    } catch (const sc::Error &e) {
      EXPECT_EQ(std::string(e.what()).rfind(expect, 0), 0u) << e.what();
    }
  };
  err("", "gyr.txt:1: empty file");
  err(tk_rows(3, 0.01, 0) + "0.03 1 2\n", "gyr.txt:4: truncated row");
  err(tk_rows(3, 0.01, 0) + "0.03 1 2 3 4\n", "gyr.txt:4: too many fields");
  err(tk_rows(3, 0.01, 0) + "0.03 1 nan 3\n", "gyr.txt:4: NaN or infinity");
  err(tk_rows(3, 0.01, 0) + "0.01 1 2 3\n", "gyr.txt:4: timestamps not sorted");
  err(tk_rows(3, 0.01, 0) + "0.02 1 2 3\n", "gyr.txt:4: repeated timestamp");
  err(tk_rows(3, 0.01, 0) + "0.5 1 2 3\n", "gyr.txt:4: gap of 0.48 s");
}

}  // namespace
