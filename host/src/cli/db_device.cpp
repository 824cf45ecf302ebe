// strapcal host — device operation records (db_device.hpp).
#include "cli/db_device.hpp"

#include <cmath>
#include <cstdio>

#include "io/error.hpp"

namespace sc::cli {

void record_device(const DbOptions &o, const std::string &kind, const std::string &port_text,
                   const sc::transport::DeviceInfo &d, const nlohmann::json &stats) {
  if (sc::db::url_from(o.url).empty() && !o.required) return;
  sc::db::RunRecord rec;
  rec.kind = kind;
  rec.serial = d.serial;
  rec.method = port_text;
  static const char *hex = "0123456789abcdef";
  for (std::uint8_t b : d.image) {
    rec.image_hex += hex[b >> 4];
    rec.image_hex += hex[b & 15];
  }
  nlohmann::json st = stats.is_object() ? stats : nlohmann::json::object();
  st["firmware"] = d.fw_version;
  st["image_sequence"] = d.status.image_seq;
  st["cal_id"] = d.status.cal_id;
  st["image_bytes"] = d.image.size();
  st["field_bias_rad_s"] = {std::ldexp(d.field_bias_q22[0], -22),
                            std::ldexp(d.field_bias_q22[1], -22),
                            std::ldexp(d.field_bias_q22[2], -22)};
  rec.stats = st;
  record_run(o, rec);
}

void record_device_read_back(const DbOptions &o, const std::string &kind,
                             const sc::transport::PortUri &port, const nlohmann::json &stats) {
  if (sc::db::url_from(o.url).empty() && !o.required) return;
  sc::transport::DeviceInfo d;
  try {
    d = sc::transport::read_device(port);
  } catch (const sc::Error &e) {
    if (o.required) throw;
    std::fprintf(stderr, "strapcal: warning: not recorded in the database: read back: %s\n",
                 e.what());
    return;
  }
  record_device(o, kind, port.text, d, stats);
}

nlohmann::json routine_json(const sc::transport::RoutineRecord &r) {
  nlohmann::json b = nlohmann::json::array(), s = nlohmann::json::array();
  for (int i = 0; i < 3; ++i) {
    b.push_back(std::ldexp(r.bias_rad_s[i], -22));
    s.push_back(std::ldexp(r.sigma_rad_s[i], -22));
  }
  return {{"routine_bias_rad_s", b},
          {"routine_sigma_rad_s", s},
          {"positions", r.positions},
          {"committed", r.committed}};
}

}  // namespace sc::cli
