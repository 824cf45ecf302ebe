// strapcal host — sessions from autopilot logs (log_import.hpp).
#include "importers/log_import.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cerrno>
#include <cstring>
#include <fstream>

#include "importers/dataflash.hpp"
#include "io/error.hpp"
#include "importers/ros_bag.hpp"
#include "importers/ros_import.hpp"
#include "io/time_quality.hpp"
#include "importers/ulog.hpp"
#include "io/printf.hpp"

namespace sc {
namespace {

// The whole file, read in one go (a 100 MB log in a fraction of a second).
std::vector<std::uint8_t> read_log_bytes(const std::string &path) {
  std::FILE *f = std::fopen(path.c_str(), "rb");
  if (!f) throw Error(path + ": cannot open: " + std::strerror(errno));
  std::vector<std::uint8_t> data;
  std::uint8_t buf[1 << 16];
  std::size_t n = 0;
  if (std::fseek(f, 0, SEEK_END) == 0) {
    const long size = std::ftell(f);
    if (size > 0) data.reserve(static_cast<std::size_t>(size));
    std::rewind(f);
  }
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) data.insert(data.end(), buf, buf + n);
  const bool bad = std::ferror(f) != 0;
  std::fclose(f);
  if (bad) throw Error(path + ": read error");
  return data;
}

// One sensor's stream: times (us) and three axes, optional temperature.
struct Stream {
  const std::vector<std::uint64_t> *t = nullptr;
  const std::vector<float> *v[3] = {nullptr, nullptr, nullptr};
  const std::vector<float> *temp = nullptr;  // null or empty: none
  std::size_t size() const { return t ? t->size() : 0; }
};

bool all_finite(const std::vector<float> *v) {
  if (!v || v->empty()) return false;
  return std::all_of(v->begin(), v->end(), [](float x) { return std::isfinite(x); });
}

double median_step_us(const std::vector<std::uint64_t> &t) {
  if (t.size() < 2) return 0;
  std::vector<double> d(t.size() - 1);
  for (std::size_t i = 1; i < t.size(); ++i)
    d[i - 1] = static_cast<double>(t[i]) - static_cast<double>(t[i - 1]);
  std::nth_element(d.begin(), d.begin() + static_cast<long>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

void check_increasing(const std::vector<std::uint64_t> &t, const std::string &what) {
  for (std::size_t i = 1; i < t.size(); ++i)
    if (t[i] <= t[i - 1])
      throw Error(what + ": sample " + std::to_string(i) + ": time " + std::to_string(t[i]) +
                  " us does not increase (after " + std::to_string(t[i - 1]) + " us)");
}

// Gyro time base, accel interpolated (log_import.hpp). *temp_from receives the source used.
std::vector<Sample> pair_streams(const Stream &g, const Stream &a, const std::string &what,
                                 std::string *temp_from, std::size_t *left_out) {
  check_increasing(*g.t, what + " (gyro)");
  check_increasing(*a.t, what + " (accel)");
  const bool g_temp = all_finite(g.temp), a_temp = !g_temp && all_finite(a.temp);
  *temp_from = g_temp ? "gyro" : a_temp ? "accelerometer (interpolated)" : "";
  const double max_span = kGapStepFactor * median_step_us(*a.t);
  std::vector<Sample> out;
  out.reserve(g.size());
  std::size_t j = 0, dropped = 0;
  const auto &at = *a.t;
  for (std::size_t i = 0; i < g.size(); ++i) {
    const std::uint64_t t = (*g.t)[i];
    while (j + 1 < at.size() && at[j + 1] <= t) ++j;
    if (at.empty() || t < at[0] || t > at.back()) {
      ++dropped;
      continue;
    }
    Sample s;
    s.t_s = static_cast<double>(t);  // made relative by the caller
    if (t == at[j] || j + 1 >= at.size()) {
      for (int k = 0; k < 3; ++k) s.acc[k] = (*a.v[k])[j];
      if (a_temp) s.temp_degc = (*a.temp)[j];
    } else {
      const double span = static_cast<double>(at[j + 1] - at[j]);
      if (span > max_span) {
        ++dropped;
        continue;
      }
      const double w = static_cast<double>(t - at[j]) / span;
      for (int k = 0; k < 3; ++k) s.acc[k] = (1 - w) * (*a.v[k])[j] + w * (*a.v[k])[j + 1];
      if (a_temp) s.temp_degc = (1 - w) * (*a.temp)[j] + w * (*a.temp)[j + 1];
    }
    for (int k = 0; k < 3; ++k) s.gyr[k] = (*g.v[k])[i];
    if (g_temp) s.temp_degc = (*g.temp)[i];
    out.push_back(s);
  }
  *left_out = dropped;
  return out;
}

std::string dev_str(std::uint32_t id) {
  char b[48];
  std::snprintf(b, sizeof b, "%u (0x%06x)", id, id);
  return b;
}

// Relative times, time quality, the gap policy.
void finish(Session &s, const std::vector<Sample> &in, double max_gap_s, const std::string &what) {
  if (in.size() < 2) throw Error(what + ": " + std::to_string(in.size()) + " samples");
  const double t0_us = in.front().t_s;
  s.samples = in;
  for (Sample &x : s.samples) x.t_s = (x.t_s - t0_us) * 1e-6;
  s.t0_s = t0_us * 1e-6;
  s.acc_unit = AccUnit::Mps2;
  s.gyr_unit = GyrUnit::RadS;
  std::size_t long_gap = SIZE_MAX;
  s.time = measure_time_quality(s, max_gap_s, &long_gap);
  if (long_gap != SIZE_MAX)
    throw Error(what + ": sample " + std::to_string(long_gap) +
                " (t = " + text::printf_line("%.6f", s.samples[long_gap].t_s) + " s): " +
                long_gap_message(s.samples[long_gap].t_s - s.samples[long_gap - 1].t_s, s.time));
}

const ulog::ImuSeries *find_series(const ulog::Log &log, const std::string &topic, int inst) {
  for (const auto &s : log.imu)
    if (s.topic == topic && s.instance == inst && !s.t_us.empty()) return &s;
  return nullptr;
}

std::string temp_range(const std::vector<float> &t) {
  if (t.empty()) return "no temperature field";
  float lo = INFINITY, hi = -INFINITY;
  std::size_t bad = 0;
  for (float x : t) {
    if (!std::isfinite(x)) {
      ++bad;
      continue;
    }
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
  if (bad == t.size()) return "temperature NaN";
  std::string r = "temperature " + text::printf_line("%.2f", lo) + ".." +
                  text::printf_line("%.2f", hi) + " degC";
  if (bad) r += " (" + std::to_string(bad) + " not finite)";
  return r;
}

std::string rate_str(std::size_t n, std::uint64_t first, std::uint64_t last) {
  if (n < 2 || last <= first) return "rate -";
  return "rate " + text::printf_line("%.1f", (n - 1) / ((last - first) * 1e-6)) + " Hz";
}

ulog::Log load_ulog(const std::vector<std::uint8_t> &bytes, const std::string &path,
                    const LogOptions &o) {
  return ulog::parse(bytes.data(), bytes.size(), path, o.allow_truncated);
}

std::string ulog_head(const ulog::Log &log) {
  std::string h = log.name + ": PX4 ULog v" + std::to_string(log.version);
  auto it = log.info.find("sys_name");
  if (it != log.info.end()) h += ", " + it->second;
  it = log.info.find("ver_hw");
  if (it != log.info.end()) h += " " + it->second;
  h += "\n";
  if (log.dropouts)
    h += "  " + std::to_string(log.dropouts) + " logger dropouts, " +
         text::printf_line("%.3f", log.dropout_s) + " s in all (they show as gaps)\n";
  if (log.appended_parts)
    h += "  appended data: " + std::to_string(log.appended_parts) + " part(s) followed\n";
  if (log.truncated_bytes)
    h += "  truncated: the last " + std::to_string(log.truncated_bytes) +
         " bytes (a cut message) were not read (--allow-truncated)\n";
  return h;
}

Session ulog_session(const std::vector<std::uint8_t> &bytes, const std::string &path,
                     const LogOptions &o, std::string *summary) {
  const ulog::Log log = load_ulog(bytes, path, o);
  int inst = o.instance < 0 ? 0 : o.instance;
  if (o.device_id >= 0) {
    if (o.instance >= 0) throw Error("--instance and --device-id: give one of them");
    inst = -1;
    for (const auto &s : log.imu)
      if ((s.topic == "sensor_accel" || s.topic == "sensor_gyro") &&
          s.device_id == static_cast<std::uint64_t>(o.device_id))
        inst = s.instance;
    if (inst < 0)
      throw Error(path + ": no sensor_accel or sensor_gyro with device id " +
                  std::to_string(o.device_id) + " (strapcal import LOG --list shows them)");
  }
  if (!o.topic.empty() && o.topic != "sensor_combined" && o.topic != "sensor_accel" &&
      o.topic != "sensor_gyro")
    throw Error("--topic for a ULog: sensor_accel (with sensor_gyro) or sensor_combined");
  const ulog::ImuSeries *g = find_series(log, "sensor_gyro", inst);
  const ulog::ImuSeries *a = find_series(log, "sensor_accel", inst);
  const std::string where = path + ": instance " + std::to_string(inst);
  Session s;
  s.source = path;
  std::string text = ulog_head(log);
  if (o.topic != "sensor_combined" && g && a) {
    Stream gs{&g->t_us, {&g->a[0], &g->a[1], &g->a[2]}, &g->temp_degc};
    Stream as{&a->t_us, {&a->a[0], &a->a[1], &a->a[2]}, &a->temp_degc};
    std::string temp_from;
    std::size_t left_out = 0;
    const auto smp =
        pair_streams(gs, as, where + " sensor_gyro/sensor_accel", &temp_from, &left_out);
    finish(s, smp, o.max_gap_s, where + " sensor_gyro/sensor_accel");
    s.has_temp = !temp_from.empty();
    s.acc_device_id = a->device_id;  // to the session CSV, the fit's JSON and the export
    s.gyr_device_id = g->device_id;
    text += "  sensor_gyro + sensor_accel instance " + std::to_string(inst) + " (gyro device id " +
            dev_str(g->device_id) + ", accel device id " + dev_str(a->device_id) +
            "): " + std::to_string(s.samples.size()) + " samples on the gyro's times (" +
            std::to_string(g->t_us.size()) + " gyro, " + std::to_string(a->t_us.size()) +
            " accel messages; " + std::to_string(left_out) +
            " gyro samples outside the accel's span or across an accel gap left out), accel "
            "interpolated linearly\n  temperature: " +
            (s.has_temp ? "from the " + temp_from : std::string("none (not finite)")) + "\n";
    const ulog::ImuSeries *c = find_series(log, "sensor_combined", inst);
    if (c && c->t_us.size() > 10 * s.samples.size())
      text += "  note: sensor_combined instance " + std::to_string(inst) + " has " +
              std::to_string(c->t_us.size()) +
              " samples (--topic sensor_combined; it has no temperature)\n";
    if (g->device_id_changed || a->device_id_changed)
      text += "  warning: the device id changed during the log\n";
  } else {
    if (o.topic == "sensor_accel" || o.topic == "sensor_gyro")
      throw Error(where + ": no sensor_gyro and sensor_accel data for it");
    const ulog::ImuSeries *c = find_series(log, "sensor_combined", inst);
    if (!c)
      throw Error(where + ": no sensor_gyro/sensor_accel pair and no sensor_combined data " +
                  "(strapcal import LOG --list shows what the log holds)");
    check_increasing(c->t_us, where + " sensor_combined");
    std::vector<Sample> smp(c->t_us.size());
    for (std::size_t i = 0; i < smp.size(); ++i) {
      smp[i].t_s = static_cast<double>(c->t_us[i]);
      for (int k = 0; k < 3; ++k) {
        smp[i].gyr[k] = c->a[k][i];
        smp[i].acc[k] = c->b[k][i];
      }
    }
    finish(s, smp, o.max_gap_s, where + " sensor_combined");
    s.has_temp = false;
    text += "  sensor_combined instance " + std::to_string(inst) + ": " +
            std::to_string(s.samples.size()) +
            " samples (gyro_rad and accelerometer_m_s2, timed by timestamp)\n  temperature: "
            "none (sensor_combined has no IMU temperature; sensor_gyro/sensor_accel have)\n";
  }
  for (const Sample &x : s.samples)
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(x.acc[k]) || !std::isfinite(x.gyr[k]))
        throw Error(where + ": NaN or infinity at t = " + text::printf_line("%.6f", x.t_s) + " s");
  if (summary)
    *summary = text + "  " + describe(s.time) + "\n  units: acc m/s^2, gyr rad/s" +
               (s.has_temp ? ", temperature degC\n" : ", no temperature\n");
  return s;
}

std::string ulog_list(const std::vector<std::uint8_t> &bytes, const std::string &path,
                      const LogOptions &o) {
  const ulog::Log log = load_ulog(bytes, path, o);
  std::string out = ulog_head(log);
  if (log.imu.empty()) out += "  no sensor_accel, sensor_gyro or sensor_combined data\n";
  for (const auto &s : log.imu) {
    out += "  " + s.topic + " instance " + std::to_string(s.instance) + ": " +
           std::to_string(s.t_us.size()) + " samples";
    if (!s.t_us.empty()) {
      out += ", " + rate_str(s.t_us.size(), s.t_us.front(), s.t_us.back()) + ", " +
             text::printf_line("%.3f", (s.t_us.back() - s.t_us.front()) * 1e-6) + " s";
    }
    if (s.topic != "sensor_combined")
      out += ", device id " + dev_str(s.device_id) + ", " + temp_range(s.temp_degc);
    else
      out += ", no temperature";
    out += "\n";
  }
  std::size_t others = 0;
  for (const auto &t : log.topics)
    if (t.topic != "sensor_accel" && t.topic != "sensor_gyro" && t.topic != "sensor_combined")
      ++others;
  out += "  " + std::to_string(others) + " other subscriptions (" +
         std::to_string(log.topics.size()) + " in all)\n";
  return out;
}

dataflash::Log load_df(const std::vector<std::uint8_t> &bytes, const std::string &path,
                       const LogOptions &o) {
  return dataflash::parse(bytes.data(), bytes.size(), path, o.allow_truncated);
}

std::string df_head(const dataflash::Log &log) {
  std::size_t n = 0;
  for (const auto &c : log.counts) n += c.second;
  std::string h = log.name + ": ArduPilot DataFlash log, " + std::to_string(n) + " records of " +
                  std::to_string(log.counts.size()) + " types\n";
  if (log.truncated_bytes)
    h += "  truncated: the last " + std::to_string(log.truncated_bytes) +
         " bytes (a cut record) were not read (--allow-truncated)\n";
  return h;
}

Session dataflash_session(const std::vector<std::uint8_t> &bytes, const std::string &path,
                          const LogOptions &o, std::string *summary) {
  const dataflash::Log log = load_df(bytes, path, o);
  if (o.device_id >= 0)
    throw Error("--device-id: a DataFlash log's IMU records carry no device id; use --instance");
  if (!o.topic.empty() && o.topic != "IMU" && o.topic != "ISBD")
    throw Error(
        "--topic for a DataFlash log: IMU (IMU/IMU2/IMU3 records) or ISBD (batch "
        "sampler)");
  const int inst = o.instance < 0 ? 0 : o.instance;
  const std::string where = path + ": instance " + std::to_string(inst);
  const dataflash::ImuRecords *imu = nullptr;
  for (const auto &r : log.imu)
    if (r.instance == inst) imu = &r;
  Session s;
  s.source = path;
  std::string text = df_head(log);
  if (o.topic == "ISBD") {
    const dataflash::BatchSamples *g = nullptr, *a = nullptr;
    for (const auto &b : log.isb)
      if (b.instance == inst) (b.gyro ? g : a) = &b;
    if (!g || !a || g->t_us.empty() || a->t_us.empty())
      throw Error(where + ": no ISBH/ISBD batch samples of both gyro and accel");
    // Temperature from the IMU records of the instance, interpolated to the batch times.
    const std::vector<float> none;
    std::vector<float> gt;
    if (imu && all_finite(&imu->temp_degc) && imu->t_us.size() >= 2) {
      gt.resize(g->t_us.size());
      std::size_t j = 0;
      for (std::size_t i = 0; i < gt.size(); ++i) {
        const std::uint64_t t = g->t_us[i];
        while (j + 2 < imu->t_us.size() && imu->t_us[j + 1] <= t) ++j;
        const double t0 = static_cast<double>(imu->t_us[j]),
                     t1 = static_cast<double>(imu->t_us[j + 1]);
        double w = (static_cast<double>(t) - t0) / (t1 - t0);
        w = std::min(1.0, std::max(0.0, w));  // held at the ends
        gt[i] = static_cast<float>((1 - w) * imu->temp_degc[j] + w * imu->temp_degc[j + 1]);
      }
    }
    Stream gs{&g->t_us, {&g->v[0], &g->v[1], &g->v[2]}, &gt};
    Stream as{&a->t_us, {&a->v[0], &a->v[1], &a->v[2]}, &none};
    std::string temp_from;
    std::size_t left_out = 0;
    const auto smp = pair_streams(gs, as, where + " ISBD", &temp_from, &left_out);
    finish(s, smp, o.max_gap_s, where + " ISBD");
    s.has_temp = !temp_from.empty();
    text += "  ISBD batch samples instance " + std::to_string(inst) + ": " +
            std::to_string(s.samples.size()) + " samples on the gyro's times (" +
            std::to_string(g->t_us.size()) + " gyro, " + std::to_string(a->t_us.size()) +
            " accel; " + std::to_string(left_out) +
            " left out), accel interpolated linearly\n  temperature: " +
            (s.has_temp ? "T of the IMU records, interpolated" : "none") + "\n";
  } else {
    if (!imu)
      throw Error(where + ": no IMU records for it (strapcal import LOG --list shows them)");
    check_increasing(imu->t_us, where + " " + imu->name);
    std::vector<Sample> smp(imu->t_us.size());
    const bool temp = all_finite(&imu->temp_degc);
    for (std::size_t i = 0; i < smp.size(); ++i) {
      smp[i].t_s = static_cast<double>(imu->t_us[i]);
      for (int k = 0; k < 3; ++k) {
        smp[i].gyr[k] = imu->gyr[k][i];
        smp[i].acc[k] = imu->acc[k][i];
      }
      if (temp) smp[i].temp_degc = imu->temp_degc[i];
    }
    finish(s, smp, o.max_gap_s, where + " " + imu->name);
    s.has_temp = temp;
    text += "  " + imu->name + " records, instance " + std::to_string(inst) + ": " +
            std::to_string(s.samples.size()) +
            " samples (GyrX/Y/Z rad/s, AccX/Y/Z m/s^2, timed by TimeUS)\n  temperature: " +
            (temp ? "T" : "none") + "\n";
  }
  if (summary)
    *summary = text + "  " + describe(s.time) + "\n  units: acc m/s^2, gyr rad/s" +
               (s.has_temp ? ", temperature degC\n" : ", no temperature\n");
  return s;
}

std::string dataflash_list(const std::vector<std::uint8_t> &bytes, const std::string &path,
                           const LogOptions &o) {
  const dataflash::Log log = load_df(bytes, path, o);
  std::string out = df_head(log);
  if (log.imu.empty()) out += "  no IMU records\n";
  for (const auto &r : log.imu)
    out += "  " + r.name + " instance " + std::to_string(r.instance) + ": " +
           std::to_string(r.t_us.size()) + " samples, " +
           rate_str(r.t_us.size(), r.t_us.empty() ? 0 : r.t_us.front(),
                    r.t_us.empty() ? 0 : r.t_us.back()) +
           ", " + temp_range(r.temp_degc) + ", no device id\n";
  for (const auto &b : log.isb)
    out += std::string("  ISBD ") + (b.gyro ? "gyro" : "accel") + " instance " +
           std::to_string(b.instance) + ": " + std::to_string(b.t_us.size()) + " samples in " +
           std::to_string(b.batches) + " batches, " + text::printf_line("%.1f", b.rate_hz) +
           " Hz (--topic ISBD)\n";
  return out;
}

}  // namespace

LogFormat detect_log_format(const std::string &path) {
  if (ros::detect_bag(path) != ros::BagKind::None) return LogFormat::RosBag;
  std::ifstream f(path, std::ios::binary);
  std::uint8_t b[16] = {0};
  f.read(reinterpret_cast<char *>(b), sizeof b);
  const auto n = static_cast<std::size_t>(f.gcount());
  if (ulog::has_magic(b, n)) return LogFormat::ULog;
  if (dataflash::has_magic(b, n)) return LogFormat::DataFlash;
  return LogFormat::None;
}

Session read_log_session(const std::string &path, const LogOptions &o, std::string *summary) {
  const LogFormat f = detect_log_format(path);
  if (!o.temp_topic.empty() && f != LogFormat::RosBag && f != LogFormat::None)
    throw Error(
        "--temp-topic applies to ROS bags; a ULog or DataFlash log has its IMU's own "
        "temperature");
  if (f == LogFormat::RosBag) return ros_bag_session(path, o, summary);
  if (f == LogFormat::None) throw Error(path + ": not a PX4 ULog or an ArduPilot DataFlash log");
  return read_log_session_bytes(read_log_bytes(path), path, o, summary);
}

Session read_log_session_bytes(const std::vector<std::uint8_t> &bytes, const std::string &name,
                               const LogOptions &o, std::string *summary) {
  if (ulog::has_magic(bytes.data(), bytes.size())) return ulog_session(bytes, name, o, summary);
  if (dataflash::has_magic(bytes.data(), bytes.size()))
    return dataflash_session(bytes, name, o, summary);
  throw Error(name + ": not a PX4 ULog or an ArduPilot DataFlash log");
}

std::string list_log(const std::string &path, const LogOptions &o) {
  switch (detect_log_format(path)) {
    case LogFormat::RosBag: return ros_bag_list(path, o);
    case LogFormat::ULog:
    case LogFormat::DataFlash: return list_log_bytes(read_log_bytes(path), path, o);
    case LogFormat::None: break;
  }
  throw Error(path + ": --list: not a PX4 ULog or an ArduPilot DataFlash log");
}

std::string list_log_bytes(const std::vector<std::uint8_t> &bytes, const std::string &name,
                           const LogOptions &o) {
  if (ulog::has_magic(bytes.data(), bytes.size())) return ulog_list(bytes, name, o);
  if (dataflash::has_magic(bytes.data(), bytes.size())) return dataflash_list(bytes, name, o);
  throw Error(name + ": --list: not a PX4 ULog or an ArduPilot DataFlash log");
}

}  // namespace sc
