/* strapcal — quantisation of the double parameter set to the firmware formats and back.
 * Polynomial terms are normalised to tau = dT/128 before quantisation (sc/image.h). */
#include "sc/fixed.h"
#include "sc/image.h"

static double sc_span_pow(int k) {
  double v = 1.0;
  for (int i = 0; i < k; ++i) v *= SC_TAU_SPAN_DEGC;
  return v;
}

static int sc_bias_frac(sc_triad_t triad) {
  return triad == SC_TRIAD_GYR ? SC_GYR_INT_FRAC : SC_ACC_INT_FRAC;
}

double sc_cal_lsb_bias(sc_triad_t triad, int k) {
  return sc_fix_lsb(sc_bias_frac(triad)) / sc_span_pow(k);
}
double sc_cal_lsb_scale_tc(int k) { return sc_fix_lsb(SC_Q1_31_FRAC) / sc_span_pow(k); }
double sc_cal_lsb_weight(sc_triad_t triad) {
  return sc_fix_lsb(sc_bias_frac(triad)) * sc_fix_lsb(SC_Q17_15_FRAC);
}
double sc_cal_lsb_m(void) { return sc_fix_lsb(SC_Q3_29_FRAC); }
double sc_cal_lsb_g_sens(void) { return sc_fix_lsb(SC_QM5_37_FRAC); }
double sc_cal_lsb_k2(void) { return sc_fix_lsb(SC_QM9_41_FRAC); }
double sc_cal_lsb_g_sens2(void) { return sc_fix_lsb(SC_QM16_47_FRAC); }
double sc_cal_lsb_temp(void) { return sc_fix_lsb(SC_Q16_16_FRAC); }

/* Accumulates the first error: later conversions are still attempted but cannot mask it. */
static void sc_q(sc_status_t *st, double v, int frac, int32_t *out) {
  const sc_status_t s = sc_fix_from_double(v, frac, out);
  if (*st == SC_OK) *st = s;
}

static void sc_triad_from(sc_status_t *st, const sc_triad_params_t *p, sc_triad_t triad,
                          sc_cal_triad_t *t) {
  const int f = sc_bias_frac(triad);
  sc_q(st, p->lsb_weight, f + SC_Q17_15_FRAC, &t->lsb_weight);
  for (int i = 0; i < SC_AXES; ++i) {
    for (int k = 0; k < SC_BIAS_TERMS; ++k)
      sc_q(st, p->bias[i][k] * sc_span_pow(k), f, &t->bias[i][k]);
    for (int j = 0; j < SC_AXES; ++j) sc_q(st, p->m[i][j], SC_Q3_29_FRAC, &t->m[i][j]);
    for (int k = 0; k < SC_SCALE_TERMS; ++k)
      sc_q(st, p->scale_tc[i][k] * sc_span_pow(k + 1), SC_Q1_31_FRAC, &t->scale_tc[i][k]);
  }
  if (p->sat_counts < 0 && *st == SC_OK) *st = SC_ERR_RANGE;
  t->sat_counts = p->sat_counts;
}

/* The overload hold in whole milliseconds, 0..SC_OVERLOAD_HOLD_MAX_MS. */
static void sc_hold_from(sc_status_t *st, double hold_s, uint32_t *out) {
  int32_t ms = 0;
  sc_status_t s = sc_fix_from_double(hold_s * 1000.0, 0, &ms);
  if (s == SC_OK && (ms < 0 || (uint32_t)ms > SC_OVERLOAD_HOLD_MAX_MS)) s = SC_ERR_RANGE;
  if (*st == SC_OK) *st = s;
  *out = s == SC_OK ? (uint32_t)ms : 0u;
}

static void sc_triad_to(const sc_cal_triad_t *t, sc_triad_t triad, sc_triad_params_t *p) {
  const int f = sc_bias_frac(triad);
  p->lsb_weight = sc_fix_to_double(t->lsb_weight, f + SC_Q17_15_FRAC);
  for (int i = 0; i < SC_AXES; ++i) {
    for (int k = 0; k < SC_BIAS_TERMS; ++k)
      p->bias[i][k] = sc_fix_to_double(t->bias[i][k], f) / sc_span_pow(k);
    for (int j = 0; j < SC_AXES; ++j) p->m[i][j] = sc_fix_to_double(t->m[i][j], SC_Q3_29_FRAC);
    for (int k = 0; k < SC_SCALE_TERMS; ++k)
      p->scale_tc[i][k] = sc_fix_to_double(t->scale_tc[i][k], SC_Q1_31_FRAC) / sc_span_pow(k + 1);
  }
  p->sat_counts = t->sat_counts;
}

sc_status_t sc_cal_from_params(const sc_params_t *p, sc_cal_t *cal) {
  if (p == 0 || cal == 0) return SC_ERR_ARG;
  sc_cal_t tmp;
  sc_status_t st = SC_OK;
  for (int i = 0; i < SC_SERIAL_LEN; ++i) tmp.serial[i] = p->serial[i];
  tmp.cal_id = p->cal_id;
  sc_q(&st, p->t_ref_degc, SC_Q16_16_FRAC, &tmp.t_ref_degc);
  sc_q(&st, p->t_min_degc, SC_Q16_16_FRAC, &tmp.t_min_degc);
  sc_q(&st, p->t_max_degc, SC_Q16_16_FRAC, &tmp.t_max_degc);
  sc_triad_from(&st, &p->acc, SC_TRIAD_ACC, &tmp.acc);
  sc_triad_from(&st, &p->gyr, SC_TRIAD_GYR, &tmp.gyr);
  for (int i = 0; i < SC_AXES; ++i)
    for (int j = 0; j < SC_AXES; ++j)
      sc_q(&st, p->g_sens_rad_s_per_mps2[i][j], SC_QM5_37_FRAC, &tmp.g_sens_rad_s_per_mps2[i][j]);
  for (int i = 0; i < SC_AXES; ++i) {
    sc_q(&st, p->acc_k2_s2_per_m[i], SC_QM9_41_FRAC, &tmp.acc_k2_s2_per_m[i]);
    for (int k = 0; k < SC_GSENS2_TERMS; ++k)
      sc_q(&st, p->g_sens2_rad_s_per_mps2sq[i][k], SC_QM16_47_FRAC,
           &tmp.g_sens2_rad_s_per_mps2sq[i][k]);
  }
  sc_hold_from(&st, p->overload_hold_s, &tmp.overload_hold_ms);
  if (st != SC_OK) return st;
  st = sc_cal_validate(&tmp);
  if (st != SC_OK) return st;
  *cal = tmp;
  return SC_OK;
}

void sc_cal_to_params(const sc_cal_t *cal, sc_params_t *p) {
  if (cal == 0 || p == 0) return;
  *p = (sc_params_t){0}; /* terms the set does not carry are zero, saturation detection off */
  for (int i = 0; i < SC_SERIAL_LEN; ++i) p->serial[i] = cal->serial[i];
  p->cal_id = cal->cal_id;
  p->t_ref_degc = sc_fix_to_double(cal->t_ref_degc, SC_Q16_16_FRAC);
  p->t_min_degc = sc_fix_to_double(cal->t_min_degc, SC_Q16_16_FRAC);
  p->t_max_degc = sc_fix_to_double(cal->t_max_degc, SC_Q16_16_FRAC);
  sc_triad_to(&cal->acc, SC_TRIAD_ACC, &p->acc);
  sc_triad_to(&cal->gyr, SC_TRIAD_GYR, &p->gyr);
  for (int i = 0; i < SC_AXES; ++i) {
    for (int j = 0; j < SC_AXES; ++j)
      p->g_sens_rad_s_per_mps2[i][j] =
          sc_fix_to_double(cal->g_sens_rad_s_per_mps2[i][j], SC_QM5_37_FRAC);
    p->acc_k2_s2_per_m[i] = sc_fix_to_double(cal->acc_k2_s2_per_m[i], SC_QM9_41_FRAC);
    for (int k = 0; k < SC_GSENS2_TERMS; ++k)
      p->g_sens2_rad_s_per_mps2sq[i][k] =
          sc_fix_to_double(cal->g_sens2_rad_s_per_mps2sq[i][k], SC_QM16_47_FRAC);
    p->field_bias_rad_s[i] = 0.0;
  }
  p->overload_hold_s = (double)cal->overload_hold_ms / 1000.0;
}

sc_status_t sc_field_bias_quantise(const double bias_rad_s[SC_AXES], sc_q10_22_t out[SC_AXES]) {
  if (bias_rad_s == 0 || out == 0) return SC_ERR_ARG;
  sc_q10_22_t tmp[SC_AXES];
  sc_status_t st = SC_OK;
  for (int i = 0; i < SC_AXES; ++i) sc_q(&st, bias_rad_s[i], SC_Q10_22_FRAC, &tmp[i]);
  if (st != SC_OK) return st;
  for (int i = 0; i < SC_AXES; ++i) out[i] = tmp[i];
  return SC_OK;
}
