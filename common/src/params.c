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
  p->acc.sat_counts = SC_SAT_COUNTS_DEFAULT;
  p->gyr.sat_counts = SC_SAT_COUNTS_DEFAULT;
  p->overload_hold_s = SC_OVERLOAD_HOLD_DEFAULT_S;
  for (int i = 0; i < SC_AXES; ++i) {
    p->acc.m[i][i] = 1.0;
    p->gyr.m[i][i] = 1.0;
  }
}

static double sc_poly3(const double c[SC_BIAS_TERMS], double dt) {
  return c[0] + dt * (c[1] + dt * (c[2] + dt * c[3]));
}

static unsigned sc_input_saturated(const double raw[SC_AXES], int32_t sat_counts) {
  if (sat_counts <= 0) return 0u;
  const double lim = (double)sat_counts;
  for (int i = 0; i < SC_AXES; ++i)
    if (raw[i] >= lim || raw[i] <= -lim) return SC_FLAG_INPUT_SATURATED;
  return 0u;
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
  flags |= sc_input_saturated(raw_acc, p->acc.sat_counts);
  flags |= sc_input_saturated(raw_gyr, p->gyr.sat_counts);

  double u[SC_AXES], v[SC_AXES];
  /* Accelerometer: u = w*r - b(dT); n = u - K2 .* u.^2; v = M n; a = (1 + s1 dT + s2 dT^2) .* v */
  for (int i = 0; i < SC_AXES; ++i) {
    const double ui = p->acc.lsb_weight * raw_acc[i] - sc_poly3(p->acc.bias[i], dt);
    u[i] = ui - p->acc_k2_s2_per_m[i] * ui * ui;
  }
  for (int i = 0; i < SC_AXES; ++i)
    v[i] = p->acc.m[i][0] * u[0] + p->acc.m[i][1] * u[1] + p->acc.m[i][2] * u[2];
  for (int i = 0; i < SC_AXES; ++i) acc_mps2[i] = sc_scale_factor(p->acc.scale_tc[i], dt) * v[i];

  /* Gyro: u = w*r - b(dT) - G a - G2 q(a); v = M u; w = (1 + s1 dT + s2 dT^2) .* v - b_field */
  const double *a = acc_mps2;
  const double q[SC_GSENS2_TERMS] = {a[0] * a[0], a[1] * a[1], a[2] * a[2],
                                     a[0] * a[1], a[0] * a[2], a[1] * a[2]};
  for (int i = 0; i < SC_AXES; ++i) {
    const double *g = p->g_sens_rad_s_per_mps2[i];
    const double *g2 = p->g_sens2_rad_s_per_mps2sq[i];
    double quad = 0.0;
    for (int k = 0; k < SC_GSENS2_TERMS; ++k) quad += g2[k] * q[k];
    u[i] = p->gyr.lsb_weight * raw_gyr[i] - sc_poly3(p->gyr.bias[i], dt) -
           (g[0] * a[0] + g[1] * a[1] + g[2] * a[2]) - quad;
  }
  for (int i = 0; i < SC_AXES; ++i)
    v[i] = p->gyr.m[i][0] * u[0] + p->gyr.m[i][1] * u[1] + p->gyr.m[i][2] * u[2];
  for (int i = 0; i < SC_AXES; ++i)
    gyr_rad_s[i] = sc_scale_factor(p->gyr.scale_tc[i], dt) * v[i] - p->field_bias_rad_s[i];
  return flags;
}
