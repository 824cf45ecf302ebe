#include "io/params_json.hpp"

#include <cmath>
#include <cstdio>
#include <set>

#include "io/error.hpp"
#include "io/files.hpp"
#include "sc/host_version.hpp"
#include "sc/image.h"

namespace sc {
namespace {

using nlohmann::json;
constexpr const char *kSchema = "strapcal-params/2";
// Version 1 files (before K2, G2 and overload detection) are read as that model: the new terms
// zero and no saturation detection, so a calibration written by an older tool means what it meant.
constexpr const char *kSchemaV1 = "strapcal-params/1";

json vec3(const double v[3]) { return json::array({v[0], v[1], v[2]}); }
json mat3(const double m[3][3]) { return json::array({vec3(m[0]), vec3(m[1]), vec3(m[2])}); }

json triad_to_json(const sc_triad_params_t &t, const char *unit) {
  json j;
  j[std::string("lsb_weight_") + unit] = t.lsb_weight;
  json b = json::array();
  json s = json::array();
  for (int i = 0; i < SC_AXES; ++i) {
    b.push_back(json::array({t.bias[i][0], t.bias[i][1], t.bias[i][2], t.bias[i][3]}));
    s.push_back(json::array({t.scale_tc[i][0], t.scale_tc[i][1]}));
  }
  j[std::string("bias_") + unit] = b;
  j["m"] = mat3(t.m);
  j["scale_tc"] = s;
  j["sat_counts"] = t.sat_counts;
  return j;
}

// The temperature fields must fit the image's format, whichever command reads them: finite, T_min <
// T_max, T_ref within [T_min, T_max], and the polynomial variable tau = (T - T_ref) / 128 degC
// within (-1, 1) over the range (sc/fixed.h, SC_TAU_SPAN_DEGC). Every loop over the range is then
// bounded (at most 2 * 128 degC).
void check_temperatures(const sc_params_t &p) {
  const auto f = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.9g", v);
    return std::string(b);
  };
  if (!(p.t_min_degc < p.t_max_degc))
    throw Error("temperature: t_min_degc " + f(p.t_min_degc) + " is not below t_max_degc " +
                f(p.t_max_degc));
  if (p.t_ref_degc < p.t_min_degc || p.t_ref_degc > p.t_max_degc)
    throw Error("temperature: t_ref_degc " + f(p.t_ref_degc) + " is outside t_min..t_max (" +
                f(p.t_min_degc) + ".." + f(p.t_max_degc) + " degC)");
  if (!(p.t_max_degc - p.t_ref_degc < SC_TAU_SPAN_DEGC) ||
      !(p.t_ref_degc - p.t_min_degc < SC_TAU_SPAN_DEGC))
    throw Error("temperature: the range " + f(p.t_min_degc) + ".." + f(p.t_max_degc) +
                " degC reaches " + f(SC_TAU_SPAN_DEGC) + " degC or more from t_ref_degc " +
                f(p.t_ref_degc) + ", beyond the image's format (|T - T_ref| < 128 degC)");
}

double num(const json &j, const std::string &where) {
  if (!j.is_number()) throw Error(where + ": expected a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) throw Error(where + ": not finite");
  return v;
}

const json &member(const json &j, const std::string &key, const std::string &where) {
  if (!j.is_object()) throw Error(where + ": expected an object");
  auto it = j.find(key);
  if (it == j.end()) throw Error(where + ": missing \"" + key + "\"");
  return *it;
}

void numbers(const json &j, double *out, std::size_t n, const std::string &where) {
  if (!j.is_array() || j.size() != n)
    throw Error(where + ": expected an array of " + std::to_string(n) + " numbers");
  for (std::size_t i = 0; i < n; ++i) out[i] = num(j[i], where + "[" + std::to_string(i) + "]");
}

void matrix(const json &j, double m[3][3], const std::string &where) {
  if (!j.is_array() || j.size() != 3) throw Error(where + ": expected a 3x3 array");
  for (std::size_t i = 0; i < 3; ++i) numbers(j[i], m[i], 3, where + "[" + std::to_string(i) + "]");
}

void int_count(const json &j, std::int32_t &out, const std::string &where) {
  if (!j.is_number_integer() || j.get<std::int64_t>() < 0 || j.get<std::int64_t>() > 0x7FFFFFFF)
    throw Error(where + ": expected an integer count 0..2147483647");
  out = static_cast<std::int32_t>(j.get<std::int64_t>());
}

void only_keys(const json &j, const std::set<std::string> &allowed, const std::string &where) {
  for (auto it = j.begin(); it != j.end(); ++it)
    if (!allowed.count(it.key()))
      throw Error(where + ": unknown key " + quote_for_message(it.key()));
}

void triad_from_json(const json &j, const std::string &unit, sc_triad_params_t &t,
                     const std::string &where, std::set<std::string> allowed, bool v2) {
  allowed.insert({"lsb_weight_" + unit, "bias_" + unit, "m", "scale_tc"});
  if (v2) allowed.insert("sat_counts");
  if (!j.is_object()) throw Error(where + ": expected an object");
  only_keys(j, allowed, where);
  t.lsb_weight = num(member(j, "lsb_weight_" + unit, where), where + ".lsb_weight_" + unit);
  const json &b = member(j, "bias_" + unit, where);
  const json &s = member(j, "scale_tc", where);
  if (!b.is_array() || b.size() != 3) throw Error(where + ".bias_" + unit + ": expected 3 rows");
  if (!s.is_array() || s.size() != 3) throw Error(where + ".scale_tc: expected 3 rows");
  for (std::size_t i = 0; i < 3; ++i) {
    numbers(b[i], t.bias[i], 4, where + ".bias_" + unit + "[" + std::to_string(i) + "]");
    numbers(s[i], t.scale_tc[i], 2, where + ".scale_tc[" + std::to_string(i) + "]");
  }
  matrix(member(j, "m", where), t.m, where + ".m");
  if (v2) int_count(member(j, "sat_counts", where), t.sat_counts, where + ".sat_counts");
}

}  // namespace

std::string quote_for_message(const std::string &field, std::size_t max_chars) {
  static const char *hex = "0123456789abcdef";
  std::string out = "\"";
  std::size_t i = 0;
  for (; i < field.size() && i < max_chars; ++i) {
    const auto c = static_cast<unsigned char>(field[i]);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c < 0x20 || c > 0x7E) {
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 0xF];
    } else {
      out += static_cast<char>(c);
    }
  }
  out += '"';
  if (i < field.size()) out += "... (" + std::to_string(field.size()) + " bytes)";
  return out;
}

std::string serial_string(const sc_params_t &p) {
  std::size_t n = 0;
  while (n < SC_SERIAL_LEN && p.serial[n] != '\0') ++n;
  return std::string(p.serial, n);
}

void set_serial(sc_params_t &p, const std::string &s) {
  if (s.size() > SC_SERIAL_LEN)
    throw Error("serial " + quote_for_message(s) + " is longer than " +
                std::to_string(SC_SERIAL_LEN));
  for (char c : s)
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7E)
      throw Error("serial " + quote_for_message(s) + " is not printable ASCII");
  for (std::size_t i = 0; i < SC_SERIAL_LEN; ++i) p.serial[i] = i < s.size() ? s[i] : '\0';
}

json params_to_json(const sc_params_t &p) {
  json j;
  j["schema"] = kSchema;
  j["serial"] = serial_string(p);
  j["calibration_id"] = p.cal_id;
  j["image_format_version"] = SC_IMAGE_VERSION;
  j["tool_version"] = kToolVersion;
  j["temperature"] = {
      {"t_ref_degc", p.t_ref_degc}, {"t_min_degc", p.t_min_degc}, {"t_max_degc", p.t_max_degc}};
  j["accelerometer"] = triad_to_json(p.acc, "mps2");
  j["accelerometer"]["k2_s2_per_m"] = vec3(p.acc_k2_s2_per_m);
  json g = triad_to_json(p.gyr, "rad_s");
  g["g_sens_rad_s_per_mps2"] = mat3(p.g_sens_rad_s_per_mps2);
  json g2 = json::array();
  for (const auto &row : p.g_sens2_rad_s_per_mps2sq)
    g2.push_back(json::array({row[0], row[1], row[2], row[3], row[4], row[5]}));
  g["g_sens2_rad_s_per_mps2sq"] = g2;
  j["overload"] = {{"hold_s", p.overload_hold_s}};
  g["field_bias_rad_s"] = vec3(p.field_bias_rad_s);
  j["gyroscope"] = g;
  return j;
}

sc_params_t params_from_json(const json &j) {
  sc_params_t p{};
  if (!j.is_object()) throw Error("parameters: expected a JSON object");
  const json &schema = member(j, "schema", "parameters");
  if (!schema.is_string() || (schema.get_ref<const std::string &>() != kSchema &&
                              schema.get_ref<const std::string &>() != kSchemaV1))
    throw Error(std::string("parameters: schema is not \"") + kSchema + "\" (nor \"" + kSchemaV1 +
                "\")");
  const bool v2 = schema.get_ref<const std::string &>() == kSchema;
  const json &serial = member(j, "serial", "parameters");
  if (!serial.is_string()) throw Error("parameters.serial: expected a string");
  set_serial(p, serial.get<std::string>());
  const json &id = member(j, "calibration_id", "parameters");
  if (!id.is_number_unsigned() || id.get<std::uint64_t>() > 0xFFFFFFFFull)
    throw Error("parameters.calibration_id: expected an unsigned 32-bit integer");
  p.cal_id = static_cast<std::uint32_t>(id.get<std::uint64_t>());
  const json &t = member(j, "temperature", "parameters");
  only_keys(t, {"t_ref_degc", "t_min_degc", "t_max_degc"}, "parameters.temperature");
  p.t_ref_degc = num(member(t, "t_ref_degc", "temperature"), "temperature.t_ref_degc");
  p.t_min_degc = num(member(t, "t_min_degc", "temperature"), "temperature.t_min_degc");
  p.t_max_degc = num(member(t, "t_max_degc", "temperature"), "temperature.t_max_degc");
  check_temperatures(p);
  const json &a = member(j, "accelerometer", "parameters");
  triad_from_json(a, "mps2", p.acc, "accelerometer",
                  v2 ? std::set<std::string>{"k2_s2_per_m"} : std::set<std::string>{}, v2);
  const json &g = member(j, "gyroscope", "parameters");
  std::set<std::string> gyr_keys{"g_sens_rad_s_per_mps2", "field_bias_rad_s"};
  if (v2) gyr_keys.insert("g_sens2_rad_s_per_mps2sq");
  triad_from_json(g, "rad_s", p.gyr, "gyroscope", gyr_keys, v2);
  matrix(member(g, "g_sens_rad_s_per_mps2", "gyroscope"), p.g_sens_rad_s_per_mps2,
         "gyroscope.g_sens_rad_s_per_mps2");
  if (v2) {
    numbers(member(a, "k2_s2_per_m", "accelerometer"), p.acc_k2_s2_per_m, 3,
            "accelerometer.k2_s2_per_m");
    const json &g2 = member(g, "g_sens2_rad_s_per_mps2sq", "gyroscope");
    if (!g2.is_array() || g2.size() != 3)
      throw Error("gyroscope.g_sens2_rad_s_per_mps2sq: expected 3 rows");
    for (std::size_t i = 0; i < 3; ++i)
      numbers(g2[i], p.g_sens2_rad_s_per_mps2sq[i], SC_GSENS2_TERMS,
              "gyroscope.g_sens2_rad_s_per_mps2sq[" + std::to_string(i) + "]");
    const json &ov = member(j, "overload", "parameters");
    only_keys(ov, {"hold_s"}, "parameters.overload");
    p.overload_hold_s = num(member(ov, "hold_s", "overload"), "overload.hold_s");
    if (p.overload_hold_s < 0.0 || p.overload_hold_s > 60.0)
      throw Error("overload.hold_s: expected 0..60 s");
  }
  numbers(member(g, "field_bias_rad_s", "gyroscope"), p.field_bias_rad_s, 3,
          "gyroscope.field_bias_rad_s");
  return p;
}

void check_json_depth(const std::string &text, const std::string &path, std::size_t max_depth) {
  std::size_t depth = 0;
  bool in_string = false, escaped = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (escaped)
        escaped = false;
      else if (c == '\\')
        escaped = true;
      else if (c == '"')
        in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > max_depth)
        throw Error(path + ": JSON nested deeper than " + std::to_string(max_depth) +
                    " levels (at byte " + std::to_string(i) + ")");
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
}

ParamsFile load_params_file(const std::string &path) {
  return parse_params_text(read_file_text(path), path);
}

ParamsFile parse_params_text(const std::string &text, const std::string &path) {
  json j;
  check_json_depth(text, path);
  try {
    j = json::parse(text);
  } catch (const json::out_of_range &e) {
    // e.g. a number such as 1e400 that no double holds (nlohmann's out_of_range.406)
    throw Error(path + ": a number is out of the range of a double (|x| < 1.8e308): " +
                quote_for_message(e.what()));
  } catch (const json::exception &e) {
    throw Error(path + ": not valid JSON: " + quote_for_message(e.what(), 200));
  }
  ParamsFile f;
  try {
    f.params = params_from_json(j);
  } catch (const Error &e) {
    throw Error(e.code(), path + ": " + e.what());
  }
  for (const char *k : {"provenance", "uncertainty", "fit", "warnings"})
    if (j.contains(k)) f.extra[k] = j[k];
  return f;
}

void save_params_file(const std::string &path, const ParamsFile &f) {
  json j = params_to_json(f.params);
  for (auto it = f.extra.begin(); it != f.extra.end(); ++it) j[it.key()] = it.value();
  write_file_atomic(path, j.dump(2) + "\n");
}

}  // namespace sc
