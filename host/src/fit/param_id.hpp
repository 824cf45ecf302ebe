// strapcal host — a typed identifier of one scalar parameter of the model (sc/params.h), so
// that callers find a term by what it is, not by re-parsing its display name.
#pragma once

#include <string>

#include "sc/params.h"

namespace sc::fit {

struct ParamId {
  enum class Triad { Acc, Gyr };
  enum class Kind { Bias, Matrix, ScaleTc, GSens, AccK2, GSens2 };
  Triad triad = Triad::Acc;
  Kind kind = Kind::Bias;
  int i = 0;  // axis (bias, scale_tc, K2) or row (matrix, g-sensitivity, G2)
  int j = 0;  // polynomial order (bias c0..c3), scale order (s1, s2 -> 1, 2) or column (G2:
              // the product 0..5 of sc/params.h: ax^2, ay^2, az^2, ax ay, ax az, ay az)

  // "acc.bias.x.c0", "acc.m.1.0", "gyr.scale_tc.z.s2", "gyr.g_sens.2.1", "acc.k2.y",
  // "gyr.g_sens2.0.3"
  std::string name() const {
    static const char *ax[3] = {"x", "y", "z"};
    const std::string t = triad == Triad::Acc ? "acc" : "gyr";
    switch (kind) {
      case Kind::Bias: return t + ".bias." + ax[i] + ".c" + std::to_string(j);
      case Kind::Matrix: return t + ".m." + std::to_string(i) + "." + std::to_string(j);
      case Kind::ScaleTc: return t + ".scale_tc." + ax[i] + ".s" + std::to_string(j);
      case Kind::GSens: return "gyr.g_sens." + std::to_string(i) + "." + std::to_string(j);
      case Kind::AccK2: return std::string("acc.k2.") + ax[i];
      case Kind::GSens2: return "gyr.g_sens2." + std::to_string(i) + "." + std::to_string(j);
    }
    return {};
  }

  // The parameter's slot in a parameter set.
  double &in(sc_params_t &p) const {
    sc_triad_params_t &t = triad == Triad::Acc ? p.acc : p.gyr;
    switch (kind) {
      case Kind::Bias: return t.bias[i][j];
      case Kind::Matrix: return t.m[i][j];
      case Kind::ScaleTc: return t.scale_tc[i][j - 1];
      case Kind::AccK2: return p.acc_k2_s2_per_m[i];
      case Kind::GSens2: return p.g_sens2_rad_s_per_mps2sq[i][j];
      case Kind::GSens: break;
    }
    return p.g_sens_rad_s_per_mps2[i][j];
  }
  double in(const sc_params_t &p) const { return in(const_cast<sc_params_t &>(p)); }

  // Group for statistics: "acc.bias.c0", "acc.m", "gyr.scale_tc.s1", "gyr.g_sens".
  std::string group() const {
    const std::string t = triad == Triad::Acc ? "acc" : "gyr";
    switch (kind) {
      case Kind::Bias: return t + ".bias.c" + std::to_string(j);
      case Kind::Matrix: return t + ".m";
      case Kind::ScaleTc: return t + ".scale_tc.s" + std::to_string(j);
      case Kind::GSens: return "gyr.g_sens";
      case Kind::AccK2: return "acc.k2";
      case Kind::GSens2: return "gyr.g_sens2";
    }
    return {};
  }
};

}  // namespace sc::fit
