// strapcal host — sessions from ROS bags (ros_import.hpp).
#include "importers/ros_import.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "io/error.hpp"
#include "importers/ros_bag.hpp"
#include "io/time_quality.hpp"
#include "io/printf.hpp"

namespace sc {
namespace {

bool all_zero_stamps(const ros::Topic &t) {
  if (!t.imu.empty())
    return std::all_of(t.imu.begin(), t.imu.end(), [](const auto &m) { return m.stamp_ns == 0; });
  return std::all_of(t.temp.begin(), t.temp.end(), [](const auto &m) { return m.stamp_ns == 0; });
}

std::string topics_of(const ros::Bag &bag, bool (*pred)(const std::string &)) {
  std::string out;
  for (const auto &t : bag.topics)
    if (pred(t.type)) out += (out.empty() ? "" : ", ") + t.name;
  return out.empty() ? "none" : out;
}

const ros::Topic &pick(const ros::Bag &bag, const std::string &name,
                       bool (*pred)(const std::string &), const char *type, const char *opt) {
  const ros::Topic *found = nullptr;
  std::size_t n = 0;
  for (const auto &t : bag.topics) {
    if (!pred(t.type)) continue;
    ++n;
    if (name.empty() || t.name == name) found = &t;
  }
  if (!name.empty() && !found) {
    for (const auto &t : bag.topics)
      if (t.name == name)
        throw Error(bag.name + ": " + opt + " " + name + " is of type " + t.type + ", not " + type +
                    " (" + type + " topics: " + topics_of(bag, pred) + ")");
    throw Error(bag.name + ": " + opt + " " + name + ": no such topic (" + type +
                " topics: " + topics_of(bag, pred) + ")");
  }
  if (n == 0)
    throw Error(bag.name + ": no " + type + " topic (strapcal import BAG --list shows the topics)");
  if (n > 1 && name.empty())
    throw Error(bag.name + ": " + std::to_string(n) + " " + type + " topics (" +
                topics_of(bag, pred) + "): choose one with " + opt);
  if (found->encoding != "cdr" && found->encoding != "ros1")
    throw Error(bag.name + ": topic " + found->name + ": encoding \"" + found->encoding +
                "\": only cdr (ROS 2) and ros1 messages are decoded");
  return *found;
}

}  // namespace

Session ros_bag_session(const std::string &path, const LogOptions &o, std::string *summary) {
  if (o.instance >= 0 || o.device_id >= 0)
    throw Error(
        "--instance and --device-id apply to ULog and DataFlash logs; a ROS bag's IMU "
        "is chosen with --topic");
  if (o.allow_truncated)
    throw Error("--allow-truncated applies to ULog and DataFlash logs, not to ROS bags");
  const ros::Bag bag = ros::read_bag(path);
  const ros::Topic &it = pick(bag, o.topic, ros::is_imu_type, "sensor_msgs/Imu", "--topic");
  const ros::Topic *tt = nullptr;
  if (!o.temp_topic.empty())
    tt = &pick(bag, o.temp_topic, ros::is_temperature_type, "sensor_msgs/Temperature",
               "--temp-topic");
  const std::string where = path + ": topic " + it.name;
  if (it.imu.size() < 2) throw Error(where + ": " + std::to_string(it.imu.size()) + " messages");
  const bool recv = all_zero_stamps(it);
  auto imu_t = [&](const ros::ImuMsg &m) { return recv ? m.recv_ns : m.stamp_ns; };
  for (std::size_t i = 1; i < it.imu.size(); ++i)
    if (imu_t(it.imu[i]) <= imu_t(it.imu[i - 1]))
      throw Error(where + ": message " + std::to_string(i) + ": " +
                  (recv ? "receive time " : "header.stamp ") + std::to_string(imu_t(it.imu[i])) +
                  " ns does not increase (after " + std::to_string(imu_t(it.imu[i - 1])) + " ns)");
  // Temperature matching clock: stamps when both topics have them.
  const bool t_recv = tt && (recv || all_zero_stamps(*tt));
  // Relative times are made in integers: 1.7e18 ns is not exact in a double (256 ns steps).
  std::vector<Sample> smp;
  std::vector<std::int64_t> t_ns;
  smp.reserve(it.imu.size());
  t_ns.reserve(it.imu.size());
  std::size_t before_temp = 0, j = 0;
  for (const ros::ImuMsg &m : it.imu) {
    Sample s;
    s.t_s = 0;  // from t_ns below
    for (int k = 0; k < 3; ++k) {
      s.acc[k] = m.acc_mps2[k];
      s.gyr[k] = m.gyr_rad_s[k];
    }
    if (tt) {
      const std::int64_t t = t_recv ? m.recv_ns : m.stamp_ns;
      auto tt_t = [&](std::size_t i) {
        return t_recv ? tt->temp[i].recv_ns : tt->temp[i].stamp_ns;
      };
      while (j < tt->temp.size() && tt_t(j) <= t) ++j;
      if (j == 0) {
        ++before_temp;
        continue;
      }
      s.temp_degc = tt->temp[j - 1].temp_degc;
    }
    smp.push_back(s);
    t_ns.push_back(imu_t(m));
  }
  // The temperature readings must be in time order for "nearest earlier" to mean that.
  if (tt)
    for (std::size_t i = 1; i < tt->temp.size(); ++i) {
      const auto a = t_recv ? tt->temp[i - 1].recv_ns : tt->temp[i - 1].stamp_ns;
      const auto b = t_recv ? tt->temp[i].recv_ns : tt->temp[i].stamp_ns;
      if (b < a)
        throw Error(path + ": topic " + tt->name + ": message " + std::to_string(i) +
                    ": time goes back (" + std::to_string(b) + " ns after " + std::to_string(a) +
                    " ns)");
    }
  if (smp.size() < 2)
    throw Error(where + ": " + std::to_string(smp.size()) + " samples after the first reading of " +
                (tt ? tt->name : std::string("the temperature topic")));
  Session s;
  s.source = path;
  const std::int64_t t0_ns = t_ns.front();
  s.t0_s = static_cast<double>(t0_ns) * 1e-9;
  for (std::size_t i = 0; i < smp.size(); ++i)
    smp[i].t_s = static_cast<double>(t_ns[i] - t0_ns) * 1e-9;
  s.samples = std::move(smp);
  s.acc_unit = AccUnit::Mps2;
  s.gyr_unit = GyrUnit::RadS;
  s.has_temp = tt != nullptr;
  for (const Sample &x : s.samples)
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(x.acc[k]) || !std::isfinite(x.gyr[k]) || !std::isfinite(x.temp_degc))
        throw Error(where + ": NaN or infinity at t = " + text::printf_line("%.9f", x.t_s) + " s");
  std::size_t long_gap = SIZE_MAX;
  s.time = measure_time_quality(s, o.max_gap_s, &long_gap);
  if (long_gap != SIZE_MAX)
    throw Error(where + ": sample " + std::to_string(long_gap) +
                " (t = " + text::printf_line("%.9f", s.samples[long_gap].t_s) + " s): " +
                long_gap_message(s.samples[long_gap].t_s - s.samples[long_gap - 1].t_s, s.time));
  if (summary) {
    std::string text =
        path + ": " + bag.format + "\n  " + it.name + " (" + it.type +
        "): " + std::to_string(s.samples.size()) +
        " samples (angular_velocity rad/s, linear_acceleration m/s^2), timed by " +
        (recv ? "the bag's receive times (every header.stamp is zero)" : "header.stamp") +
        "\n  temperature: ";
    if (tt)
      text += tt->name + " (" + std::to_string(tt->temp.size()) +
              " readings), the nearest earlier reading by " +
              (t_recv ? "receive time" : "header.stamp") + "; " + std::to_string(before_temp) +
              " IMU samples before the first reading left out\n";
    else
      text += "none (--temp-topic names a sensor_msgs/Temperature topic; the bag has: " +
              topics_of(bag, ros::is_temperature_type) + ")\n";
    *summary = text + "  " + describe(s.time) + "\n  units: acc m/s^2, gyr rad/s" +
               (s.has_temp ? ", temperature degC\n" : ", no temperature\n");
  }
  return s;
}

std::string ros_bag_list(const std::string &path, const LogOptions &) {
  const ros::Bag bag = ros::read_bag(path);
  std::string out =
      path + ": " + bag.format + ", " + std::to_string(bag.topics.size()) + " topics\n";
  for (const auto &t : bag.topics) {
    out += "  " + t.name + " (" + (t.type.empty() ? "no schema" : t.type) + ", " + t.encoding +
           "): " + std::to_string(t.messages) + " messages";
    if (t.messages >= 2 && t.last_ns > t.first_ns)
      out += ", rate " +
             text::printf_line("%.1f", (t.messages - 1) / ((t.last_ns - t.first_ns) * 1e-9)) +
             " Hz, " + text::printf_line("%.3f", (t.last_ns - t.first_ns) * 1e-9) + " s";
    if (ros::is_imu_type(t.type))
      out += std::string(", IMU (--topic)") +
             (all_zero_stamps(t) ? ", header.stamp zero (receive times used)" : "") +
             (!t.imu.empty() && t.imu.front().orientation_cov[0] == -1 ? ", no orientation" : "");
    if (ros::is_temperature_type(t.type) && !t.temp.empty()) {
      double lo = INFINITY, hi = -INFINITY;
      for (const auto &m : t.temp) {
        lo = std::min(lo, m.temp_degc);
        hi = std::max(hi, m.temp_degc);
      }
      out += ", temperature " + text::printf_line("%.2f", lo) + ".." +
             text::printf_line("%.2f", hi) + " degC (--temp-topic)";
    }
    out += "\n";
  }
  return out;
}

}  // namespace sc
