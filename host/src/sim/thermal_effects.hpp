// strapcal host — the simulator's thermal effects beyond the model (docs/formats.md,
// "Simulator"): what real parts do on a temperature ramp and the firmware's cubic cannot
// represent, for the tests of the thermal fit (fit/thermal.hpp).
//   higher orders   the true bias has dT^4 and dT^5 terms besides the model's cubic;
//   hysteresis      the bias sits h/2 above its curve while the temperature rises and h/2 below
//                   while it falls (the last direction is kept through a plateau);
//   lag             the sensing structure follows the temperature through a first-order lag
//                   tau: its biases and scale factors see the lagged temperature, the
//                   recorded temperature does not lag (the bias lags the reading);
//   slow reading    the recorded temperature is updated every temp_update_s only (held between
//                   updates; its quantisation is SensorSpec::temp_lsb_degc).
#pragma once

#include <cmath>

namespace sc::sim {

struct ThermalEffects {
  double acc_bias_t4[3] = {0, 0, 0}, acc_bias_t5[3] = {0, 0, 0};  // m/s^2 / degC^k
  double gyr_bias_t4[3] = {0, 0, 0}, gyr_bias_t5[3] = {0, 0, 0};  // rad/s / degC^k
  double acc_hysteresis_mps2[3] = {0, 0, 0};
  double gyr_hysteresis_rad_s[3] = {0, 0, 0};
  double bias_lag_s = 0;
  double temp_update_s = 0;
};

// The state of the effects along a simulation (one call of step per sample, times increasing).
class ThermalState {
 public:
  explicit ThermalState(const ThermalEffects &fx) : fx_(fx) {}

  // Advances to time t with the true temperature T; returns the temperature the bias follows.
  double step(double t, double T) {
    if (!started_) {
      started_ = true;
      lagged_ = T;
    } else {
      const double h = t - t_prev_;
      if (fx_.bias_lag_s > 0 && h > 0) {
        // dT_b/dt = (T - T_b) / tau with T linear over the step (the fit's filter, exactly).
        const double a = std::exp(-h / fx_.bias_lag_s), slope = (T - T_prev_) / h;
        lagged_ = T - fx_.bias_lag_s * slope + a * (lagged_ - T_prev_ + fx_.bias_lag_s * slope);
      } else {
        lagged_ = T;
      }
      if (T > T_prev_) rising_ = true;
      if (T < T_prev_) rising_ = false;
    }
    t_prev_ = t;
    T_prev_ = T;
    return lagged_;
  }
  // Extra bias of accelerometer / gyro axis i at dT (of the bias temperature).
  double acc_extra(int i, double dT) const {
    return extra(fx_.acc_bias_t4[i], fx_.acc_bias_t5[i], fx_.acc_hysteresis_mps2[i], dT);
  }
  double gyr_extra(int i, double dT) const {
    return extra(fx_.gyr_bias_t4[i], fx_.gyr_bias_t5[i], fx_.gyr_hysteresis_rad_s[i], dT);
  }
  // The recorded temperature at time t, given the one read now: held between updates.
  double record(double t, double T_read) {
    if (!(fx_.temp_update_s > 0)) return T_read;
    if (!have_rec_ || t >= next_update_) {
      held_ = T_read;
      have_rec_ = true;
      next_update_ = (have_next_ ? next_update_ : t) + fx_.temp_update_s;
      have_next_ = true;
      while (next_update_ <= t) next_update_ += fx_.temp_update_s;
    }
    return held_;
  }

 private:
  double extra(double c4, double c5, double h, double dT) const {
    const double d4 = dT * dT * dT * dT;
    return c4 * d4 + c5 * d4 * dT + (rising_ ? 0.5 : -0.5) * h;
  }
  const ThermalEffects &fx_;
  bool started_ = false, rising_ = true;
  double t_prev_ = 0, T_prev_ = 0, lagged_ = 0;
  bool have_rec_ = false, have_next_ = false;
  double held_ = 0, next_update_ = 0;
};

}  // namespace sc::sim
