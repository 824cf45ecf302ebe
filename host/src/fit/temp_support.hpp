// strapcal host — what temperature terms a session can support (docs/fit.md, "Temperature
// terms"). A bias polynomial of order k needs the bias to be seen at k + 1 temperatures well
// apart, each with poses diverse enough to tell the bias from the scale and misalignment there;
// otherwise the temperature terms are confounded with the orientation (each pose of a warm-up
// has its own temperature) and fit the poses, not the sensor. The rule: chunks are binned by
// temperature (bins of kTempBinDegc); a bin supports the model when its gravity directions
// are diverse (>= kBinMinDirections distinct directions, smallest second moment >= 0.02);
// supported bins closer than kTempBinDegc count once. The order is at most (count - 1), and 3.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>

namespace sc::fit {

constexpr double kTempBinDegc = 5.0;
constexpr int kBinMinDirections = 6;

struct TempSupport {
  int supported_bins = 0;             // diverse temperature bins, >= kTempBinDegc apart
  int max_order = 0;                  // highest bias order the session supports (0..3)
  std::vector<double> bin_temp_degc;  // mean temperature of each counted bin
  std::string summary;                // e.g. "2 temperature bins with diverse poses (15.0, 35.0)"
};

// temps: the temperature of each static chunk; dirs: its gravity direction (unit vector).
TempSupport temp_support(const std::vector<double> &temps,
                         const std::vector<Eigen::Vector3d> &dirs);

// Distinct directions (more than 10 deg apart) among dirs, and the smallest eigenvalue of
// their mean outer product (0 when all lie in one plane).
int distinct_directions(const std::vector<Eigen::Vector3d> &dirs, double *min_moment);

}  // namespace sc::fit
