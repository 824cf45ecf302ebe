// strapcal host — read, zero and record over DroneCAN (transport/ops_dronecan.hpp).
#include "transport/ops_dronecan.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "io/printf.hpp"
#include "sc/wire.h"

namespace sc::transport {

namespace {

const char *health_name(unsigned h) {
  static const char *const names[] = {"OK", "WARNING", "ERROR", "CRITICAL"};
  return names[h & 3u];
}

const char *mode_name(unsigned m) {
  switch (m) {
    case SC_DCAN_MODE_OPERATIONAL: return "OPERATIONAL";
    case SC_DCAN_MODE_INITIALIZATION: return "INITIALIZATION";
    case SC_DCAN_MODE_MAINTENANCE: return "MAINTENANCE";
    case 3: return "SOFTWARE_UPDATE";
    default: return "OFFLINE";
  }
}

sc_dcan_value_t int_value(std::int64_t x) {
  sc_dcan_value_t v{};
  v.kind = SC_DCAN_VAL_INT;
  v.i = x;
  return v;
}

std::string node_name(std::uint8_t node) { return "DroneCAN node " + std::to_string(node); }

}  // namespace

std::unique_ptr<DronecanClient> open_dronecan(const PortUri &port) {
  return std::make_unique<DronecanClient>(open_dronecan_socket(port.path), port.dcan_host);
}

std::string dronecan_read_report(DronecanClient &c, std::uint8_t node) {
  const sc_dcan_node_info_t info = c.node_info(node);
  std::string out = sc::text::printf_line("node       %u on %s\n", node, c.where().c_str());
  out += sc::text::printf_line("name       %s\n", info.name);
  out += sc::text::printf_line("software   %u.%u", info.sw_major, info.sw_minor);
  if (info.sw_flags & 1u) out += sc::text::printf_line(", vcs commit %08x", info.vcs_commit);
  if (info.sw_flags & 2u)
    out += sc::text::printf_line(", image crc 0x%08llx",
                                 static_cast<unsigned long long>(info.image_crc));
  out += sc::text::printf_line("\nhardware   %u.%u, unique id ", info.hw_major, info.hw_minor);
  for (const auto b : info.unique_id) out += sc::text::printf_line("%02x", b);
  const sc_dcan_node_status_t &st = info.status;
  out += sc::text::printf_line(
      "\nstatus     health %s, mode %s, uptime %u s, vendor status 0x%04x\n",
      health_name(st.health), mode_name(st.mode), st.uptime_sec, st.vendor_status);
  for (const auto &p : c.params(node)) {
    out += sc::text::printf_line("param %2u   %-28s %s", p.index, p.name.c_str(),
                                 dcan_value_text(p.value).c_str());
    if (p.def.kind != SC_DCAN_VAL_EMPTY) out += " (default " + dcan_value_text(p.def);
    if (p.min.kind != SC_DCAN_VAL_EMPTY || p.max.kind != SC_DCAN_VAL_EMPTY)
      out += std::string(p.def.kind != SC_DCAN_VAL_EMPTY ? ", " : " (") + "range " +
             dcan_value_text(p.min) + ".." + dcan_value_text(p.max);
    if (p.def.kind != SC_DCAN_VAL_EMPTY || p.min.kind != SC_DCAN_VAL_EMPTY ||
        p.max.kind != SC_DCAN_VAL_EMPTY)
      out += ")";
    out += "\n";
  }
  return out;
}

DcanZeroResult dronecan_zero(DronecanClient &c, std::uint8_t node, double lat_deg,
                             double duration_s,
                             const std::function<void(const std::string &)> &info) {
  if (!(lat_deg >= -90.0 && lat_deg <= 90.0))
    throw sc::Error("--lat " + std::to_string(lat_deg) + ": use -90..90 degrees");
  const long dur = std::lround(duration_s);
  if (dur < 1 || dur > 3600)
    throw sc::Error("--duration: the DroneCAN trigger takes 1..3600 whole seconds");
  auto bias = [&](DcanParam *src) {
    std::uint32_t b[3];
    for (int i = 0; i < 3; ++i)
      b[i] = c.param(node, std::string("field.bias_") + "xyz"[i] + "_rad_s").value.f32;
    *src = c.param(node, "field.source");
    return std::vector<std::uint32_t>(b, b + 3);
  };
  DcanParam src0;
  const auto before = bias(&src0);
  const sc_dcan_value_t lat = int_value(std::llround(lat_deg * 1e6));
  const sc_dcan_value_t d = int_value(dur);
  if (c.param(node, "field.zero_rate_lat_udeg", &lat).value.i != lat.i ||
      c.param(node, "field.zero_rate_duration_s", &d).value.i != d.i)
    throw sc::Error(sc::ErrorCode::DeviceRefused,
                    node_name(node) + " refused the zero-rate latitude or duration");
  sc_dcan_value_t go{};
  go.kind = SC_DCAN_VAL_BOOL;
  go.i = 1;
  if (c.param(node, "field.zero_rate", &go).value.i != 1)
    throw sc::Error(sc::ErrorCode::DeviceRefused,
                    node_name(node) +
                        " refused the zero-rate trigger: no active image, or a routine or a "
                        "flash write is in progress (UDS); retry when it is idle");
  if (info) info("zero-rate: measuring for " + std::to_string(dur) + " s; keep the sensor still");
  const std::int64_t t0 = now_ms();
  const std::int64_t limit = t0 + (dur + 60) * 1000;
  for (;;) {
    (void)c.listen(500);
    if (c.param(node, "field.zero_rate").value.i == 0) break;
    if (now_ms() > limit)
      throw sc::Error(sc::ErrorCode::Transport, node_name(node) +
                                                    ": the zero-rate routine did not end within " +
                                                    std::to_string(dur + 60) + " s");
  }
  DcanParam src1;
  const auto after = bias(&src1);
  if (src1.value.i != SC_FIELD_SRC_ZERO_RATE || (src0.value.i == src1.value.i && before == after))
    throw sc::Error(sc::ErrorCode::DeviceRefused,
                    node_name(node) +
                        ": the zero-rate routine stored no field bias (the sensor moved or the "
                        "window was too noisy: keep it still and retry; `strapcal zero` over UDS "
                        "reports which gate)");
  DcanZeroResult r;
  for (int i = 0; i < 3; ++i) r.bias_rad_s[i] = dcan_f32(after[static_cast<std::size_t>(i)]);
  r.seconds = static_cast<double>(now_ms() - t0) / 1000.0;
  return r;
}

Recording dronecan_record(DronecanClient &c, std::uint8_t node, const RecordOptions &opt,
                          const std::string &source) {
  if (!opt.compensated || !opt.also_raw_path.empty())
    throw sc::Error("a DroneCAN port records compensated RawIMU only: without --raw/--also-raw");
  const DcanParam rate = c.param(node, "imu.rawimu_rate_hz");
  if (rate.value.i <= 0)
    throw sc::Error(sc::ErrorCode::DeviceRefused,
                    node_name(node) +
                        " publishes no RawIMU (imu.rawimu_rate_hz is 0): set it "
                        "from a ground station or the DroneCAN GUI tool first");
  Recording rec;
  rec.rate_hz = static_cast<std::uint16_t>(rate.value.i);
  rec.main.acc_unit = AccUnit::Mps2;
  rec.main.gyr_unit = GyrUnit::RadS;
  rec.main.has_temp = false;  // RawIMU carries no temperature
  rec.main.source = source;
  std::uint64_t ts0 = 0, last = 0;
  bool first = true, stop = false;
  const std::int64_t t_begin = now_ms();
  const std::int64_t end = t_begin + static_cast<std::int64_t>(opt.duration_s * 1000);
  std::int64_t last_rx = now_ms();
  while (now_ms() < end) {
    const int slice = static_cast<int>(std::min<std::int64_t>(200, end - now_ms()));
    c.rawimu(node, std::max(slice, 1), [&](const sc_dcan_rawimu_t &m, std::uint8_t) {
      last_rx = now_ms();
      if (!first && m.timestamp_us < last) {  // a restart: the sample clock began again
        rec.restarted = true;
        rec.restarted_after_s = static_cast<double>(now_ms() - t_begin) / 1000.0;
        return false;
      }
      const double dt = dcan_f32(m.interval_f32);
      if (!(dt > 0)) return true;
      if (first) ts0 = m.timestamp_us;
      if (!first)
        rec.missed += static_cast<std::uint64_t>(std::max<long long>(
            0, std::llround(static_cast<double>(m.timestamp_us - last) * 1e-6 / dt) - 1));
      first = false;
      last = m.timestamp_us;
      Sample s;
      s.t_s = static_cast<double>(m.timestamp_us - ts0) * 1e-6;
      s.temp_degc = std::nan("");
      for (int i = 0; i < 3; ++i) {
        s.acc[i] = dcan_f32(m.acc_integral_f32[i]) / dt;
        s.gyr[i] = dcan_f32(m.rate_integral_f32[i]) / dt;
      }
      rec.main.samples.push_back(s);
      stop = opt.on_sample && !opt.on_sample(rec.main.samples.back());
      return !stop;
    });
    if (rec.restarted || stop) break;
    if (now_ms() - last_rx > 2000)
      throw sc::Error(sc::ErrorCode::Transport,
                      "no RawIMU from " + node_name(node) + " on " + c.where() +
                          " for 2 s: an uncalibrated node publishes none (flash an image)");
  }
  if (rec.main.samples.empty())
    throw sc::Error(sc::ErrorCode::Transport, "no RawIMU recorded from " + node_name(node));
  return rec;
}

}  // namespace sc::transport
