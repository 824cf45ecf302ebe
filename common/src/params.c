/* strapcal — identity parameter set and the double-precision reference of the compensation.
 * The order of operations is the model's (sc/params.h); do not "simplify" it: the fixed-point
 * firmware is tested against exactly this sequence. */
#include "sc/params.h"

void sc_params_identity(sc_params_t *p, double acc_lsb_mps2, double gyr_lsb_rad_s) {
  if (p == 0) return;
  *p = (sc_params_t){0};
  p->t_ref_degc = 25.0;
  p->t_min_degc = -40.0;
  p->t_max_degc = 85.0;
  p->acc.lsb_weight = acc_lsb_mps2;
  p->gyr.lsb_weight = gyr_lsb_rad_s;
  for (int i = 0; i < SC_AXES; ++i) {
    p->acc.m[i][i] = 1.0;
    p->gyr.m[i][i] = 1.0;
  }
}

static double sc_poly3(const double c[SC_BIAS_TERMS], double dt) {
  return c[0] + dt * (c[1] + dt * (c[2] + dt * c[3]));
}

static double sc_scale_factor(const double s[SC_SCALE_TERMS], double dt) {
  return 1.0 + s[0] * dt + s[1] * dt * dt;
}

unsigned sc_ref_compensate(const sc_params_t *p, const double raw_acc[SC_AXES],
                           const double raw_gyr[SC_AXES], double temp_degc,
                           double acc_mps2[SC_AXES], double gyr_rad_s[SC_AXES]) {
  unsigned flags = 0;
  double t = temp_degc;
  if (!(t >= p->t_min_degc)) { /* also catches NaN: a NaN temperature is clamped to T_min */
    t = p->t_min_degc;
    flags |= SC_FLAG_TEMP_CLAMPED;
  } else if (t > p->t_max_degc) {
    t = p->t_max_degc;
    flags |= SC_FLAG_TEMP_CLAMPED;
  }
  const double dt = t - p->t_ref_degc;

  double u[SC_AXES], v[SC_AXES];
  /* Accelerometer: u = w*r - b(dT); v = M u; a = (1 + s1 dT + s2 dT^2) .* v */
  for (int i = 0; i < SC_AXES; ++i)
    u[i] = p->acc.lsb_weight * raw_acc[i] - sc_poly3(p->acc.bias[i], dt);
  for (int i = 0; i < SC_AXES; ++i)
    v[i] = p->acc.m[i][0] * u[0] + p->acc.m[i][1] * u[1] + p->acc.m[i][2] * u[2];
  for (int i = 0; i < SC_AXES; ++i) acc_mps2[i] = sc_scale_factor(p->acc.scale_tc[i], dt) * v[i];

  /* Gyro: u = w*r - b(dT) - G a; v = M u; w = (1 + s1 dT + s2 dT^2) .* v - b_field */
  for (int i = 0; i < SC_AXES; ++i) {
    const double *g = p->g_sens_rad_s_per_mps2[i];
    u[i] = p->gyr.lsb_weight * raw_gyr[i] - sc_poly3(p->gyr.bias[i], dt) -
           (g[0] * acc_mps2[0] + g[1] * acc_mps2[1] + g[2] * acc_mps2[2]);
  }
  for (int i = 0; i < SC_AXES; ++i)
    v[i] = p->gyr.m[i][0] * u[0] + p->gyr.m[i][1] * u[1] + p->gyr.m[i][2] * u[2];
  for (int i = 0; i < SC_AXES; ++i)
    gyr_rad_s[i] = sc_scale_factor(p->gyr.scale_tc[i], dt) * v[i] - p->field_bias_rad_s[i];
  return flags;
}
