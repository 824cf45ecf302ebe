/* strapcal — float32 implementation of the compensation model (sc/params.h), the yardstick of
 * the fixed-point figure: what the same model costs on the M4F's single-precision FPU (built
 * with -mfloat-abi=hard -mfpu=fpv4-sp-d16 -ffp-contract=fast, so multiply-adds fuse to VFMA).
 * Same order of operations as the reference (Horner bias, K2, M, scale terms, g-sensitivity and
 * G2 from the compensated acceleration, field bias last), the same temperature clamp and flag
 * and the same saturated-input flag; the outputs stay float (no saturation is needed). Not
 * part of the firmware. */
#include "comp_float.h"

static float sc_flt_poly3(const float c[4], float dt) {
  return c[0] + dt * (c[1] + dt * (c[2] + dt * c[3]));
}

void sc_flt_comp(const sc_flt_params_t *p, const sc_raw16_sample_t *in, float acc[3], float gyr[3],
                 uint32_t *flags) {
  uint32_t fl = 0u;
  float t = (float)in->temp_degc * (1.0f / 65536.0f);
  if (t < p->t_min) {
    t = p->t_min;
    fl = SC_FLAG_TEMP_CLAMPED;
  } else if (t > p->t_max) {
    t = p->t_max;
    fl = SC_FLAG_TEMP_CLAMPED;
  }
  const float dt = t - p->t_ref;
  for (int i = 0; i < 3; ++i) {
    const int32_t ra = in->acc_lsb[i], rg = in->gyr_lsb[i];
    if ((p->sat[0] > 0 && (ra >= p->sat[0] || ra <= -p->sat[0])) ||
        (p->sat[1] > 0 && (rg >= p->sat[1] || rg <= -p->sat[1])))
      fl |= SC_FLAG_INPUT_SATURATED;
  }
  float u[3], v[3];
  const sc_flt_triad_t *a = &p->acc;
  for (int i = 0; i < 3; ++i) {
    const float ui = a->w * (float)in->acc_lsb[i] - sc_flt_poly3(a->c[i], dt);
    u[i] = ui - p->k2[i] * ui * ui;
  }
  for (int i = 0; i < 3; ++i) v[i] = a->m[i][0] * u[0] + a->m[i][1] * u[1] + a->m[i][2] * u[2];
  for (int i = 0; i < 3; ++i) acc[i] = (1.0f + dt * (a->s[i][0] + dt * a->s[i][1])) * v[i];
  const sc_flt_triad_t *g = &p->gyr;
  const float q[6] = {acc[0] * acc[0], acc[1] * acc[1], acc[2] * acc[2],
                      acc[0] * acc[1], acc[0] * acc[2], acc[1] * acc[2]};
  for (int i = 0; i < 3; ++i) {
    float quad = 0.0f;
    for (int k = 0; k < 6; ++k) quad += p->g2[i][k] * q[k];
    u[i] = g->w * (float)in->gyr_lsb[i] - sc_flt_poly3(g->c[i], dt) -
           (p->g[i][0] * acc[0] + p->g[i][1] * acc[1] + p->g[i][2] * acc[2]) - quad;
  }
  for (int i = 0; i < 3; ++i) v[i] = g->m[i][0] * u[0] + g->m[i][1] * u[1] + g->m[i][2] * u[2];
  for (int i = 0; i < 3; ++i)
    gyr[i] = (1.0f + dt * (g->s[i][0] + dt * g->s[i][1])) * v[i] - p->fb[i];
  *flags = fl;
}

static float sc_flt_scale(int32_t raw, int frac) {
  float v = (float)raw;
  for (int i = 0; i < frac; ++i) v *= 0.5f;
  return v;
}

static void sc_flt_triad(const sc_cal_triad_t *t, int f, sc_flt_triad_t *o) {
  o->w = sc_flt_scale(t->lsb_weight, f + 15);
  for (int i = 0; i < 3; ++i) {
    float span = 1.0f;
    for (int k = 0; k < 4; ++k) {
      o->c[i][k] = sc_flt_scale(t->bias[i][k], f) / span;
      span *= 128.0f;
    }
    for (int j = 0; j < 3; ++j) o->m[i][j] = sc_flt_scale(t->m[i][j], 29);
    o->s[i][0] = sc_flt_scale(t->scale_tc[i][0], 31) / 128.0f;
    o->s[i][1] = sc_flt_scale(t->scale_tc[i][1], 31) / (128.0f * 128.0f);
  }
}

void sc_flt_from_cal(const sc_cal_t *c, const sc_q10_22_t fb[3], sc_flt_params_t *p) {
  p->t_ref = sc_flt_scale(c->t_ref_degc, 16);
  p->t_min = sc_flt_scale(c->t_min_degc, 16);
  p->t_max = sc_flt_scale(c->t_max_degc, 16);
  sc_flt_triad(&c->acc, 22, &p->acc);
  sc_flt_triad(&c->gyr, 24, &p->gyr);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) p->g[i][j] = sc_flt_scale(c->g_sens_rad_s_per_mps2[i][j], 37);
    p->k2[i] = sc_flt_scale(c->acc_k2_s2_per_m[i], 41);
    for (int k = 0; k < 6; ++k) p->g2[i][k] = sc_flt_scale(c->g_sens2_rad_s_per_mps2sq[i][k], 47);
    p->fb[i] = sc_flt_scale(fb[i], 22);
  }
  p->sat[0] = c->acc.sat_counts;
  p->sat[1] = c->gyr.sat_counts;
}
