// strapcal host — the parameter set as JSON, in physical SI units, with provenance.
//
// Schema "strapcal-params/2":
//   { "schema": "strapcal-params/2", "serial": "...", "calibration_id": N,
//     "image_format_version": 2, "tool_version": "...",
//     "temperature": {"t_ref_degc", "t_min_degc", "t_max_degc"},
//     "accelerometer": {"lsb_weight_mps2", "bias_mps2": [[c0,c1,c2,c3] x3], "m": 3x3,
//                       "scale_tc": [[s1_per_degc, s2_per_degc2] x3], "sat_counts": N,
//                       "k2_s2_per_m": [x,y,z]},
//     "gyroscope": {"lsb_weight_rad_s", "bias_rad_s": [[c0..c3] x3], "m": 3x3, "scale_tc": ...,
//                   "sat_counts": N, "g_sens_rad_s_per_mps2": 3x3,
//                   "g_sens2_rad_s_per_mps2sq": 3x6 (columns xx, yy, zz, xy, xz, yz),
//                   "field_bias_rad_s": [x,y,z]},
//     "overload": {"hold_s": s},
//     "provenance": {...}, "uncertainty": {...}, "fit": {...} }   (optional, free-form)
// "strapcal-params/1" (no sat_counts, k2, g_sens2, overload) is still read, as that model: the
// new terms zero and no saturation detection (sat_counts 0, hold 0).
// bias c_k is in unit/degC^k about t_ref. Unknown keys at the top of the parameter blocks are
// errors (a typo must not silently leave a term at zero).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "sc/params.h"

namespace sc {

nlohmann::json params_to_json(const sc_params_t &p);
// Throws sc::Error naming the first missing / malformed / non-finite field.
sc_params_t params_from_json(const nlohmann::json &j);

// A JSON file: parameters plus whatever else (provenance, uncertainty, fit) it carries.
struct ParamsFile {
  sc_params_t params{};
  nlohmann::json extra = nlohmann::json::object();  // provenance, uncertainty, fit ...
};
// Throws sc::Error for a JSON file nested deeper than kMaxJsonDepth (a parameter file is about
// 4 levels deep, a plan or limits file no deeper): 100,000 nested brackets would otherwise
// overflow the stack of a recursive reader. Scans the text before it is parsed.
constexpr std::size_t kMaxJsonDepth = 64;
void check_json_depth(const std::string &text, const std::string &path,
                      std::size_t max_depth = kMaxJsonDepth);
ParamsFile load_params_file(const std::string &path);
// The same from the file's text (path names it in errors).
ParamsFile parse_params_text(const std::string &text, const std::string &path);
void save_params_file(const std::string &path, const ParamsFile &f);

// A field quoted for an error message: at most max_chars characters (then "... (N bytes)"),
// quotes and backslashes escaped, bytes outside printable ASCII as \xHH (a 50 MB field must not
// become a 50 MB message).
std::string quote_for_message(const std::string &field, std::size_t max_chars = 80);

std::string serial_string(const sc_params_t &p);        // serial without NUL padding
void set_serial(sc_params_t &p, const std::string &s);  // throws if longer than 16 or not ASCII

}  // namespace sc
