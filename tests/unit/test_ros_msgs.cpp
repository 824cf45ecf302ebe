// Hand-built CDR and ROS 1 messages through the decoders of host/src/importers/ros_msgs.hpp: the
// alignment after a string of every length modulo 8, both byte orders, truncation and the
// encapsulations that are refused. (The bags written by the Python libraries are checked in
// tests/ros/run_ros.sh.)
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "io/error.hpp"
#include "importers/ros_msgs.hpp"
#include "io/session_csv.hpp"

namespace {

// A CDR writer with the alignment rules the decoder documents (relative to after the 4-byte
// encapsulation header), independent of it.
struct Cdr {
  std::vector<std::uint8_t> b;
  bool big;
  explicit Cdr(bool big_endian) : big(big_endian) {
    b = {0x00, static_cast<std::uint8_t>(big ? 0x00 : 0x01), 0x00, 0x00};
  }
  void align(std::size_t k) {
    while ((b.size() - 4) % k) b.push_back(0xEE);  // padding bytes must be ignored
  }
  void put(const void *p, std::size_t k) {
    align(k);
    const auto *c = static_cast<const std::uint8_t *>(p);
    for (std::size_t i = 0; i < k; ++i) b.push_back(c[big ? k - 1 - i : i]);
  }
  void u32(std::uint32_t v) { put(&v, 4); }
  void f64(double v) { put(&v, 8); }
  void str(const std::string &s) {
    u32(static_cast<std::uint32_t>(s.size() + 1));
    for (char ch : s) b.push_back(static_cast<std::uint8_t>(ch));
    b.push_back(0);
  }
};

std::vector<std::uint8_t> imu_cdr(bool big, const std::string &frame) {
  Cdr c(big);
  c.u32(1734000000u);  // sec
  c.u32(123456789u);   // nanosec
  c.str(frame);
  for (int i = 0; i < 4; ++i) c.f64(i == 3 ? 1.0 : 0.1 * i);
  for (int i = 0; i < 9; ++i) c.f64(i == 0 ? -1.0 : 0.0);
  c.f64(0.01);
  c.f64(-0.02);
  c.f64(0.03);
  for (int i = 0; i < 9; ++i) c.f64(1e-6 * i);
  c.f64(0.5);
  c.f64(-0.25);
  c.f64(9.80665);
  for (int i = 0; i < 9; ++i) c.f64(2e-6 * i);
  return c.b;
}

TEST(RosMsgs, ImuCdrEveryAlignmentBothByteOrders) {
  for (bool big : {false, true}) {
    for (std::size_t len = 0; len < 9; ++len) {
      const auto b = imu_cdr(big, std::string(len, 'f'));
      const sc::ros::ImuMsg m = sc::ros::decode_imu_cdr(b.data(), b.size(), "t");
      EXPECT_EQ(m.stamp_ns, 1734000000123456789LL) << big << " " << len;
      EXPECT_EQ(m.orientation[1], 0.1);
      EXPECT_EQ(m.orientation[3], 1.0);
      EXPECT_EQ(m.orientation_cov[0], -1.0);
      EXPECT_EQ(m.gyr_rad_s[0], 0.01);
      EXPECT_EQ(m.gyr_rad_s[1], -0.02);
      EXPECT_EQ(m.gyr_rad_s[2], 0.03);
      EXPECT_EQ(m.gyr_cov[8], 8e-6);
      EXPECT_EQ(m.acc_mps2[0], 0.5);
      EXPECT_EQ(m.acc_mps2[1], -0.25);
      EXPECT_EQ(m.acc_mps2[2], 9.80665);
      EXPECT_EQ(m.acc_cov[4], 8e-6);
    }
  }
}

TEST(RosMsgs, TemperatureCdr) {
  Cdr c(false);
  c.u32(5);
  c.u32(7);
  c.str("thermo");
  c.f64(31.5);
  c.f64(0.04);
  const auto t = sc::ros::decode_temperature_cdr(c.b.data(), c.b.size(), "t");
  EXPECT_EQ(t.stamp_ns, 5000000007LL);
  EXPECT_EQ(t.temp_degc, 31.5);
  EXPECT_EQ(t.variance, 0.04);
}

std::string error_of(const std::vector<std::uint8_t> &b) {
  try {
    sc::ros::decode_imu_cdr(b.data(), b.size(), "bag.db3: messages row id 3 (/imu)");
  } catch (const sc::Error &e) {
    EXPECT_EQ(e.code(), sc::ErrorCode::BadInput);
    return e.what();
  }
  return "";
}

TEST(RosMsgs, TruncatedAndRefused) {
  const auto full = imu_cdr(false, "imu");
  // Every cut is an error naming the row and the byte.
  for (std::size_t n = 0; n < full.size(); ++n) {
    const std::vector<std::uint8_t> cut(full.begin(), full.begin() + static_cast<long>(n));
    const std::string e = error_of(cut);
    EXPECT_NE(e.find("bag.db3: messages row id 3 (/imu): CDR byte "), std::string::npos) << e;
    EXPECT_NE(e.find("truncated"), std::string::npos) << n << ": " << e;
  }
  EXPECT_EQ(error_of(full), "");
  auto x = full;
  x[1] = 0x03;  // PL_CDR_LE
  EXPECT_NE(error_of(x).find("CDR byte 0: encapsulation 00 03"), std::string::npos);
  x = full;
  x[1] = 0x07;  // XCDR2 little-endian
  EXPECT_NE(error_of(x).find("encapsulation 00 07"), std::string::npos);
  x = full;
  x[16 + 3] = 'Z';  // frame_id's NUL (its length at byte 12, the bytes from 16)
  EXPECT_NE(error_of(x).find("CDR byte 12: header.frame_id: a string of 4 bytes without its NUL"),
            std::string::npos)
      << error_of(x);
}

TEST(RosMsgs, Ros1PackedLittleEndian) {
  std::vector<std::uint8_t> b;
  auto put = [&](const void *p, std::size_t k) {
    const auto *c = static_cast<const std::uint8_t *>(p);
    b.insert(b.end(), c, c + k);
  };
  const std::uint32_t seq = 9, sec = 100, nsec = 42, len = 3;
  put(&seq, 4);
  put(&sec, 4);
  put(&nsec, 4);
  put(&len, 4);
  put("imu", 3);  // no NUL, no padding after
  for (int i = 0; i < 4 + 9 + 3 + 9 + 3 + 9; ++i) {
    const double v = i + 0.5;
    put(&v, 8);
  }
  const auto m = sc::ros::decode_imu_ros1(b.data(), b.size(), "r");
  EXPECT_EQ(m.stamp_ns, 100000000042LL);
  EXPECT_EQ(m.orientation[0], 0.5);
  EXPECT_EQ(m.gyr_rad_s[0], 13.5);
  EXPECT_EQ(m.acc_mps2[2], 27.5);
  EXPECT_EQ(m.acc_cov[8], 36.5);
  b.pop_back();
  EXPECT_THROW(sc::ros::decode_imu_ros1(b.data(), b.size(), "r"), sc::Error);
}

TEST(SessionCsv, DeviceIdsRoundTrip) {
  sc::Session s;
  s.acc_unit = sc::AccUnit::Mps2;
  s.gyr_unit = sc::GyrUnit::RadS;
  s.has_temp = false;
  for (int i = 0; i < 10; ++i) {
    sc::Sample x;
    x.t_s = 0.01 * i;
    x.acc[2] = 9.8;
    s.samples.push_back(x);
  }
  s.acc_device_id = 2490378u;
  s.gyr_device_id = 4294967295u;
  const std::string text = sc::session_csv_text(s, "test");
  EXPECT_NE(text.find("# device_id_acc = 2490378\n"), std::string::npos) << text;
  const sc::Session r = sc::parse_session_csv(text.data(), text.size(), "s.csv", 0);
  EXPECT_EQ(r.acc_device_id, 2490378u);
  EXPECT_EQ(r.gyr_device_id, 4294967295u);
  // Without ids, no lines and zeros back.
  s.acc_device_id = s.gyr_device_id = 0;
  const std::string t2 = sc::session_csv_text(s, "test");
  EXPECT_EQ(t2.find("device_id"), std::string::npos);
  const sc::Session r2 = sc::parse_session_csv(t2.data(), t2.size(), "s.csv", 0);
  EXPECT_EQ(r2.acc_device_id, 0u);
}

}  // namespace
