// strapcal host — the parts of `strapcal fit`'s outputs that need more than the fit's result:
// the firmware core run over the session (the --image check), the provenance of the parameter
// file (input hashes, tool version), and the count weights a session's comment line states.
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "fit/fit.hpp"
#include "io/session.hpp"
#include "sc/image.h"

namespace sc::cli {

// The firmware's fixed-point core against the double model over every sample of a session.
struct QuantError {
  double acc_max = 0, acc_rms = 0, gyr_max = 0, gyr_rms = 0;  // vs the double model
  double acc_max_a = 0, gyr_max_a = 0;                        // arithmetic only
  std::size_t n = 0;
};
// Runs sc_comp_apply over every sample and compares with the double reference of the fitted
// (unquantised) set p, and of the quantised set cal (the arithmetic alone).
QuantError firmware_core_error(const sc::Session &s, const sc_params_t &p, const sc_cal_t &cal);

// Saturation detection fitted to the part: sat_counts defaults to the int16 full scale; a session
// whose counts go beyond it comes from a wider part, for which that threshold would flag every
// large sample, so detection is turned off for that triad (sat_counts 0) with a warning naming
// the JSON key to set to the part's full-scale count. Only for sessions in counts.
void settle_saturation(sc::fit::FitResult &r, const sc::Session &s);

struct FitProvenance {
  std::vector<std::string> inputs;  // files read (hashed)
  std::string serial;
  bool has_lat = false;
  double lat_deg = 0, alt_m = 0;
  // The session's device ids (sc::Session; 0: unknown): "device_id_acc" / "device_id_gyr" in
  // the provenance, where `strapcal export` finds them.
  std::uint32_t acc_device_id = 0, gyr_device_id = 0;
};
nlohmann::json provenance_json(const sc::fit::FitResult &r, const FitProvenance &p);

// The simulator (and other tools) write the nominal count weights into a comment line:
//   "# ... raw counts: acc weight <x> m/s^2, gyr weight <y> rad/s per count (nominal)"
// Reads them from the leading comment lines if present (a hint only; options win); leaves
// wa / wg unchanged otherwise.
void weights_from_comment(const std::string &path, double &wa, double &wg);

}  // namespace sc::cli
