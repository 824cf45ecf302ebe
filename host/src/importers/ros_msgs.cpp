// strapcal host — sensor_msgs/Imu and sensor_msgs/Temperature decoders (ros_msgs.hpp).
#include "importers/ros_msgs.hpp"

#include <cstdio>
#include <cstring>

#include "io/error.hpp"

namespace sc::ros {
namespace {

// A cursor over one serialized message. `base` is where alignment counts from (CDR: the byte
// after the encapsulation header; ROS 1: no alignment, align == false).
class Reader {
 public:
  Reader(const std::uint8_t *d, std::size_t n, std::size_t start, bool big, bool align,
         const std::string &where, const char *kind)
      : d_(d),
        n_(n),
        pos_(start),
        base_(start),
        big_(big),
        align_(align),
        where_(where),
        kind_(kind) {}

  void need(std::size_t k, const char *what) {
    if (pos_ > n_ || n_ - pos_ < k)
      throw Error(where_ + ": " + kind_ + " byte " + std::to_string(pos_) + ": truncated: " + what +
                  " needs " + std::to_string(k) + " bytes, the message has " +
                  std::to_string(n_ > pos_ ? n_ - pos_ : 0) + " more (of " + std::to_string(n_) +
                  ")");
  }
  void align(std::size_t k) {
    if (!align_) return;
    const std::size_t rel = pos_ - base_;
    pos_ += (k - rel % k) % k;
  }
  std::uint64_t raw(std::size_t k, const char *what) {
    align(k);
    need(k, what);
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < k; ++i) {
      const std::uint64_t b = d_[pos_ + i];
      v |= big_ ? b << (8 * (k - 1 - i)) : b << (8 * i);
    }
    pos_ += k;
    return v;
  }
  std::uint32_t u32(const char *what) { return static_cast<std::uint32_t>(raw(4, what)); }
  std::int32_t i32(const char *what) {
    const std::uint32_t u = u32(what);
    std::int32_t v;
    std::memcpy(&v, &u, sizeof v);
    return v;
  }
  double f64(const char *what) {
    const std::uint64_t u = raw(8, what);
    double v;
    std::memcpy(&v, &u, sizeof v);
    return v;
  }
  // A string: CDR counts the NUL (length >= 1), ROS 1 does not.
  void skip_string(bool counts_nul, const char *what) {
    const std::size_t at = pos_;
    const std::uint32_t len = u32(what);
    need(len, what);
    if (counts_nul && (len == 0 || d_[pos_ + len - 1] != 0))
      throw Error(where_ + ": " + kind_ + " byte " + std::to_string(at) + ": " + what +
                  ": a string of " + std::to_string(len) + " bytes without its NUL (not CDR?)");
    pos_ += len;
  }
  std::size_t pos() const { return pos_; }

 private:
  const std::uint8_t *d_;
  std::size_t n_, pos_, base_;
  bool big_, align_;
  const std::string &where_;
  const char *kind_;
};

// The CDR encapsulation header: big-endian or little-endian plain CDR.
Reader cdr_reader(const std::uint8_t *d, std::size_t n, const std::string &where) {
  if (n < 4)
    throw Error(where + ": CDR byte 0: truncated: " + std::to_string(n) +
                " bytes, not even the 4-byte encapsulation header");
  if (d[0] != 0 || d[1] > 1) {
    char b[80];
    std::snprintf(b, sizeof b, "%02x %02x", d[0], d[1]);
    throw Error(where + ": CDR byte 0: encapsulation " + b +
                ": only plain CDR (00 00 big-endian, 00 01 little-endian) is read");
  }
  return Reader(d, n, 4, d[1] == 0, true, where, "CDR");
}

std::int64_t stamp_ns(std::int64_t sec, std::uint32_t nsec) {
  return sec * 1000000000LL + static_cast<std::int64_t>(nsec);
}

void read_imu_body(Reader &r, ImuMsg &m) {
  for (double &v : m.orientation) v = r.f64("orientation");
  for (double &v : m.orientation_cov) v = r.f64("orientation_covariance");
  for (double &v : m.gyr_rad_s) v = r.f64("angular_velocity");
  for (double &v : m.gyr_cov) v = r.f64("angular_velocity_covariance");
  for (double &v : m.acc_mps2) v = r.f64("linear_acceleration");
  for (double &v : m.acc_cov) v = r.f64("linear_acceleration_covariance");
}

}  // namespace

bool is_imu_type(const std::string &type) {
  return type == "sensor_msgs/msg/Imu" || type == "sensor_msgs/Imu";
}

bool is_temperature_type(const std::string &type) {
  return type == "sensor_msgs/msg/Temperature" || type == "sensor_msgs/Temperature";
}

ImuMsg decode_imu_cdr(const std::uint8_t *data, std::size_t size, const std::string &where) {
  Reader r = cdr_reader(data, size, where);
  ImuMsg m;
  const std::int32_t sec = r.i32("header.stamp.sec");
  m.stamp_ns = stamp_ns(sec, r.u32("header.stamp.nanosec"));
  r.skip_string(true, "header.frame_id");
  read_imu_body(r, m);
  return m;
}

TempMsg decode_temperature_cdr(const std::uint8_t *data, std::size_t size,
                               const std::string &where) {
  Reader r = cdr_reader(data, size, where);
  TempMsg m;
  const std::int32_t sec = r.i32("header.stamp.sec");
  m.stamp_ns = stamp_ns(sec, r.u32("header.stamp.nanosec"));
  r.skip_string(true, "header.frame_id");
  m.temp_degc = r.f64("temperature");
  m.variance = r.f64("variance");
  return m;
}

ImuMsg decode_imu_ros1(const std::uint8_t *data, std::size_t size, const std::string &where) {
  Reader r(data, size, 0, false, false, where, "message");
  ImuMsg m;
  r.u32("header.seq");
  const std::uint32_t sec = r.u32("header.stamp.secs");
  m.stamp_ns = stamp_ns(sec, r.u32("header.stamp.nsecs"));
  r.skip_string(false, "header.frame_id");
  read_imu_body(r, m);
  return m;
}

TempMsg decode_temperature_ros1(const std::uint8_t *data, std::size_t size,
                                const std::string &where) {
  Reader r(data, size, 0, false, false, where, "message");
  TempMsg m;
  r.u32("header.seq");
  const std::uint32_t sec = r.u32("header.stamp.secs");
  m.stamp_ns = stamp_ns(sec, r.u32("header.stamp.nsecs"));
  r.skip_string(false, "header.frame_id");
  m.temp_degc = r.f64("temperature");
  m.variance = r.f64("variance");
  return m;
}

}  // namespace sc::ros
