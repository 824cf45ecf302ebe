// strapcal record --guide: the guided capture of a calibration session (docs/guide.md).
#pragma once

#include <string>
#include <vector>

#include "guide/guide.hpp"

namespace sc::cli {

struct GuidedRecordArgs {
  std::string port, out;
  double duration_s = 600;  // stream time
  guide::GuideOptions guide;
  std::vector<std::string> target_sigma;  // KEY=VALUE (docs/guide.md)
};

// Parses KEY=VALUE targets into o (acc_bias_mps2, acc_matrix_ppm, gyr_matrix_ppm,
// gsens_dps_per_g); sc::Error naming the bad entry.
void parse_target_sigma(const std::vector<std::string> &kv, fit::VerdictTargets &o);

// Records with the live view until the target is met or duration_s of stream, writes the raw
// session atomically and prints the fit command. Throws sc::Error(NotObservable) after writing
// the session when the duration ended with the target not met (the message lists what is
// missing).
void run_guided_record(const GuidedRecordArgs &a);

}  // namespace sc::cli
