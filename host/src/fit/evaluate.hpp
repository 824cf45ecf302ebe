// strapcal host — evaluation of a calibration on a session (strapcal check, and the "before /
// after" figures): static poses by the detector of fit/detect.hpp, then per pose the gravity
// magnitude error |mean a| - g and the mean rate at rest, per motion the angle between the
// next pose's gravity direction and the one carried through the motion by the integrated
// compensated rate (RK4, fit/motion.hpp). The compensation is the double reference
// sc_ref_compensate, sample by sample, in the model's own order of operations.
#pragma once

#include <vector>

#include "fit/detect.hpp"
#include "fit/fit.hpp"
#include "io/session.hpp"
#include "sc/params.h"

namespace sc::fit {

struct Evaluation {
  std::vector<Pose> poses;              // g_err_after_mps2 holds |a| - g of this parameter set
  std::vector<double> rest_rate_rad_s;  // |mean w| per pose (includes the Earth rate)
  std::vector<MotionResidual> motions;  // dir_err_after_deg holds this set's error
  double g_rms_mps2 = 0, g_max_mps2 = 0;
  double dir_rms_deg = 0, dir_max_deg = 0;
  double rest_rate_rms_rad_s = 0, rest_rate_max_rad_s = 0;
  std::size_t temp_clamped = 0;  // samples whose temperature was outside [T_min, T_max]
};

// The parameter set as it applies to this session's columns: for physical columns (m/s^2, g,
// rad/s, deg/s) the weights become the unit's factor (the model works on w*r in SI units);
// for lsb columns the set's own weights are kept.
sc_params_t params_for_session(const sc_params_t &p, const Session &s);

Evaluation evaluate(const Session &s, const Detection &det, const sc_params_t &p, double g_mps2);

}  // namespace sc::fit
