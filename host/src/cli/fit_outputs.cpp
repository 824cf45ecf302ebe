// strapcal host — fit outputs that need the firmware core, the tool version or the input files
// (fit_outputs.hpp).
#include "cli/fit_outputs.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <regex>

#include "cli/db_record.hpp"
#include "io/error.hpp"
#include "io/files.hpp"
#include "sc/comp.h"
#include "sc/host_version.hpp"
#include "sc/params.h"

namespace sc::cli {

using nlohmann::json;

void settle_saturation(sc::fit::FitResult &r, const sc::Session &s) {
  if (s.acc_unit != sc::AccUnit::Lsb || s.gyr_unit != sc::GyrUnit::Lsb) return;
  double max_a = 0, max_g = 0;
  for (const auto &x : s.samples)
    for (int i = 0; i < 3; ++i) {
      max_a = std::max(max_a, std::abs(x.acc[i]));
      max_g = std::max(max_g, std::abs(x.gyr[i]));
    }
  const auto settle = [&](sc_triad_params_t &t, double max_counts, const char *key) {
    if (t.sat_counts <= 0 || max_counts <= static_cast<double>(t.sat_counts) + 1.0) return;
    char b[320];
    std::snprintf(b, sizeof b,
                  "saturation: %s counts reach %.0f, beyond the int16 full scale %d: saturation "
                  "detection is off for this triad (sat_counts 0); set %s.sat_counts to the "
                  "part's full-scale count and encode the image again to turn it on",
                  key, max_counts, static_cast<int>(t.sat_counts), key);
    t.sat_counts = 0;
    r.warnings.emplace_back(b);
  };
  settle(r.params.acc, max_a, "accelerometer");
  settle(r.params.gyr, max_g, "gyroscope");
}

QuantError firmware_core_error(const sc::Session &s, const sc_params_t &p, const sc_cal_t &cal) {
  sc_comp_t comp;
  sc::check(sc_comp_init(&comp, &cal, nullptr), "firmware core: sc_comp_init",
            sc::ErrorCode::Rejected);
  sc_params_t pq;
  sc_cal_to_params(&cal, &pq);
  QuantError q;
  double sa = 0, sg = 0;
  for (const auto &x : s.samples) {
    sc_raw_sample_t in;
    for (int i = 0; i < 3; ++i) {
      in.acc_lsb[i] = static_cast<int32_t>(std::lround(x.acc[i]));
      in.gyr_lsb[i] = static_cast<int32_t>(std::lround(x.gyr[i]));
    }
    const double T = s.has_temp ? x.temp_degc : p.t_ref_degc;
    in.temp_degc = static_cast<sc_q16_16_t>(std::lround(T * 65536.0));
    sc_comp_sample_t out;
    sc_comp_apply(&comp, &in, &out);
    const double Tq = in.temp_degc / 65536.0;
    double ra[3], rg[3], qa[3], qg[3];
    const double raw_a[3] = {double(in.acc_lsb[0]), double(in.acc_lsb[1]), double(in.acc_lsb[2])};
    const double raw_g[3] = {double(in.gyr_lsb[0]), double(in.gyr_lsb[1]), double(in.gyr_lsb[2])};
    sc_ref_compensate(&p, raw_a, raw_g, Tq, ra, rg);
    sc_ref_compensate(&pq, raw_a, raw_g, Tq, qa, qg);
    for (int i = 0; i < 3; ++i) {
      const double fa = std::ldexp(static_cast<double>(out.acc_mps2[i]), -SC_Q12_20_FRAC);
      const double fg = std::ldexp(static_cast<double>(out.gyr_rad_s[i]), -SC_Q10_22_FRAC);
      const double ea = fa - ra[i], eg = fg - rg[i];
      q.acc_max = std::max(q.acc_max, std::abs(ea));
      q.gyr_max = std::max(q.gyr_max, std::abs(eg));
      q.acc_max_a = std::max(q.acc_max_a, std::abs(fa - qa[i]));
      q.gyr_max_a = std::max(q.gyr_max_a, std::abs(fg - qg[i]));
      sa += ea * ea;
      sg += eg * eg;
    }
    ++q.n;
  }
  q.acc_rms = std::sqrt(sa / (3.0 * static_cast<double>(q.n)));
  q.gyr_rms = std::sqrt(sg / (3.0 * static_cast<double>(q.n)));
  return q;
}

json provenance_json(const sc::fit::FitResult &r, const FitProvenance &p) {
  json prov;
  json hashes = json::array();
  for (const auto &in : p.inputs) hashes.push_back({{"file", in}, {"sha256", input_sha256(in)}});
  prov["inputs"] = hashes;
  prov["tool"] = std::string("strapcal ") + sc::kToolVersion;
  prov["serial"] = p.serial;
  prov["fit_unix_time"] = r.params.cal_id;
  prov["session_temperature_degc"] = {{"min", r.session_t_min_degc}, {"max", r.session_t_max_degc}};
  prov["calibrated_range_degc"] = {{"t_min", r.params.t_min_degc},
                                   {"t_max", r.params.t_max_degc},
                                   {"t_ref", r.params.t_ref_degc}};
  prov["gravity_mps2"] = r.g_mps2;
  if (p.has_lat) {
    prov["latitude_deg"] = p.lat_deg;
    prov["altitude_m"] = p.alt_m;
  }
  if (p.acc_device_id) prov["device_id_acc"] = p.acc_device_id;
  if (p.gyr_device_id) prov["device_id_gyr"] = p.gyr_device_id;
  return prov;
}

void weights_from_comment(const std::string &path, double &wa, double &wg) {
  std::ifstream f(path);
  std::string line;
  const std::regex re(R"(acc weight ([0-9.eE+-]+) m/s\^2, gyr weight ([0-9.eE+-]+) rad/s)");
  for (int n = 0; n < 50 && std::getline(f, line); ++n) {
    if (line.empty() || line[0] != '#') break;
    std::smatch m;
    if (std::regex_search(line, m, re)) {
      wa = std::stod(m[1].str());
      wg = std::stod(m[2].str());
      return;
    }
  }
}

}  // namespace sc::cli
