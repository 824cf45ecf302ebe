/* strapcal — per-sample fixed-point compensation (sc/comp.h), the model of sc/params.h in its
 * order of operations, with every intermediate in a stated format.
 *
 * Notation: f is the chain's internal fraction (22 for m/s^2, 24 for rad/s, sc/fixed.h), so an
 * "internal LSB" is 2^-f of the unit; the outputs have f - 2 fractional bits (the two guard
 * bits of the chain). rshr(x, n) = floor((x + 2^(n-1)) / 2^n): round to nearest, ties toward
 * +inf; this is what SMMULR/SMMLAR and an ADDS/ADC rounding pair compute, so the portable C and
 * the DSP code give the same bits by construction.
 *
 * Admissible parameter sets. sc_comp_init refuses (SC_ERR_RANGE) a set for which one of the
 * 64-bit sums below could overflow; inside these limits no sum can wrap, so the only
 * saturation points are the ones named in the routines, and each of them sets
 * SC_FLAG_SATURATED:
 *   (C1) per axis  sum_k |c_k'| <= 2^30 internal LSB   ->  |b(tau)| * 2^31 <= 2^61
 *   (C2) per row   sum_j |M_ij| < 8 (raw < 2^32)         ->  |M u| * 2^29  < 2^63
 *   (C3) per axis  |s1'| + |s2'| < 1 (raw < 2^31)        ->  the scale factor is in (0, 2)
 */
#include "sc/comp.h"

/* ---- fixed-point helpers (portable C; arithmetic right shifts of negative values are
 * arithmetic on every compiler this project uses: GCC and Clang document it) ---- */

static int64_t sc_rshr64(int64_t x, unsigned n) { return (x + ((int64_t)1 << (n - 1u))) >> n; }

/* Saturate to int32; records a clip in *sat. */
static int32_t sc_sat32(int64_t x, uint32_t *sat) {
  if (x > INT32_MAX) {
    *sat = 1u;
    return INT32_MAX;
  }
  if (x < INT32_MIN) {
    *sat = 1u;
    return INT32_MIN;
  }
  return (int32_t)x;
}

static int64_t sc_abs64(int32_t x) { return x < 0 ? -(int64_t)x : (int64_t)x; }

/* ---- temperature ----
 * Clamp T (Q16.16) to [T_min, T_max]; dT = T - T_ref, |dT| < 128 degC = 2^23 raw
 * (sc_cal_validate). tau = dT/128 in Q1.31 is dT * 2^8: exact, no rounding.
 * tau^2 and tau^3 in Q1.31: one 32x32->64 product each, rounded (rshr 31): |error| <= 2^-32
 * for tau^2, <= 2^-32 * (1 + |tau|) for tau^3; both stay inside (-1, 1). */
typedef struct {
  int32_t tau[3]; /* tau, tau^2, tau^3, Q1.31 */
} sc_comp_tau_t;

static uint32_t sc_comp_temperature(const sc_cal_t *cal, sc_q16_16_t t, sc_comp_tau_t *tp) {
  uint32_t flags = 0u;
  if (t < cal->t_min_degc) {
    t = cal->t_min_degc;
    flags = SC_FLAG_TEMP_CLAMPED;
  } else if (t > cal->t_max_degc) {
    t = cal->t_max_degc;
    flags = SC_FLAG_TEMP_CLAMPED;
  }
  const int32_t dt = t - cal->t_ref_degc; /* |dt| < 2^23: no overflow */
  const int32_t tau1 = dt * 256;
  const int32_t tau2 = (int32_t)sc_rshr64((int64_t)tau1 * tau1, 31u);
  const int32_t tau3 = (int32_t)sc_rshr64((int64_t)tau2 * tau1, 31u);
  tp->tau[0] = tau1;
  tp->tau[1] = tau2;
  tp->tau[2] = tau3;
  return flags;
}

/* ---- u = w*r - b(tau) [- G a] ----
 * Accumulator: int64 in Q.(f+31) (internal LSB * 2^-31), exact: the scaled reading
 * wr = w*r*2^16 (Q17.15 weight times counts is Q.(f+15); |wr| <= 2^62 because the int16 path
 * has |r| <= 2^15 and the int32 path clamps w*r to +-2^46 first), minus c0*2^31 and the three
 * products c_k * tau^k (|c_k * tau^k| < |c_k| * 2^31; their sum <= 2^61 by (C1)), minus the
 * gyro's g-sensitivity term (below). No guard bits are needed: nothing is rounded before the
 * single rounding to Q.f (rshr 31, |error| <= 1/2 internal LSB), where the value saturates to
 * int32 (the chain's range, +-512 m/s^2 / +-128 rad/s): the only saturation point of u.
 * The bias polynomial is evaluated in power form on the shared tau^k (same polynomial as the
 * reference's Horner form; the power form needs no intermediate rounding, Horner in 32 bits
 * would round three times). Its only error is c_k times the rounding of tau^k: <= 2^-32 *
 * (|c2'| + 2|c3'|), below 1/4 internal LSB for |c2'|, |c3'| < 2^29 (128 m/s^2, 32 rad/s). */
static int64_t sc_comp_bias_acc(const int32_t c[SC_BIAS_TERMS], const sc_comp_tau_t *tp) {
  return (int64_t)c[0] * ((int64_t)1 << 31) + (int64_t)c[1] * tp->tau[0] +
         (int64_t)c[2] * tp->tau[1] + (int64_t)c[3] * tp->tau[2];
}

/* ---- v = M u ----
 * Three 32x32->64 products (Q3.29 * Q.f = Q.(f+29)) summed exactly in int64: |sum| < 2^63 by
 * (C2). One rounding to Q.f (rshr 29, <= 1/2 internal LSB) and saturation to int32 (the
 * chain's range): the only saturation point of v. */
static int32_t sc_comp_matrix_row(const int32_t m[SC_AXES], const int32_t u[SC_AXES],
                                  uint32_t *sat) {
  const int64_t acc = (int64_t)m[0] * u[0] + (int64_t)m[1] * u[1] + (int64_t)m[2] * u[2];
  return sc_sat32(sc_rshr64(acc, 29u), sat);
}

/* ---- y = (1 + s1 dT + s2 dT^2) * v, to the output format ----
 * d = s1'*tau + s2'*tau^2 summed exactly in int64 (Q.62, |d| < 2^62 by (C3)), rounded once to
 * Q1.31 (rshr 31, |error| <= 2^-32). y*2^31 = v*2^31 + d*v exactly in int64 (Q.(f+31),
 * |.| < 2^63 since |1 + d| < 2); the output is that rounded once to Q.(f-2) (rshr 33,
 * <= 1/2 output LSB). |y| < 2^32 internal LSB = 2^30 output LSB: the output format cannot
 * saturate here (v's saturation bounds it). */
static int32_t sc_comp_scale_factor(const int32_t s[SC_SCALE_TERMS], const sc_comp_tau_t *tp) {
  const int64_t d = (int64_t)s[0] * tp->tau[0] + (int64_t)s[1] * tp->tau[1];
  return (int32_t)sc_rshr64(d, 31u);
}

static int32_t sc_comp_scale(int32_t v, int32_t sfm1) {
  const int64_t acc = (int64_t)v * ((int64_t)1 << 31) + (int64_t)sfm1 * v;
  return (int32_t)sc_rshr64(acc, 33u);
}

/* One triad from its scaled readings wr[i] = w*r*2^16 (Q.(f+31)) and, for the gyro, the
 * g-sensitivity term ga[i] = sum_j G_ij a_j, Q.(37+20) = Q.(f+33) rad/s; it is brought to the
 * accumulator's Q.(f+31) by an exact-enough floor shift of 2 (error < 2^-31 internal LSB).
 * |ga| < 3 * 2^31 * 2^30 (|a| < 2^30 output LSB, above), so |ga / 4| < 2^61 and with (C1)
 * the gyro accumulator stays below 2^62 + 2^61 + 2^61 = 2^63. */
static void sc_comp_triad(const sc_cal_triad_t *t, const sc_comp_tau_t *tp,
                          const int64_t wr[SC_AXES], const int64_t *ga, int32_t out[SC_AXES],
                          uint32_t *sat) {
  int32_t u[SC_AXES], v[SC_AXES];
  for (int i = 0; i < SC_AXES; ++i) {
    int64_t acc = wr[i] - sc_comp_bias_acc(t->bias[i], tp);
    if (ga != 0) acc -= ga[i] >> 2;
    u[i] = sc_sat32(sc_rshr64(acc, 31u), sat);
  }
  for (int i = 0; i < SC_AXES; ++i) v[i] = sc_comp_matrix_row(t->m[i], u, sat);
  for (int i = 0; i < SC_AXES; ++i)
    out[i] = sc_comp_scale(v[i], sc_comp_scale_factor(t->scale_tc[i], tp));
}

/* The whole sample from scaled readings (Q.(f+31), |.| <= 2^62). Field bias last: a saturating
 * int32 subtraction in the output format (the only saturation point of the gyro output). */
static void sc_comp_core(sc_comp_t *c, const int64_t wr_acc[SC_AXES], const int64_t wr_gyr[SC_AXES],
                         sc_q16_16_t temp, uint32_t flags, sc_comp_sample_t *out) {
  sc_comp_tau_t tp;
  uint32_t sat = 0u;
  flags |= sc_comp_temperature(&c->cal, temp, &tp);
  sc_comp_triad(&c->cal.acc, &tp, wr_acc, 0, out->acc_mps2, &sat);
  int64_t ga[SC_AXES];
  for (int i = 0; i < SC_AXES; ++i) {
    const int32_t *g = c->cal.g_sens_rad_s_per_mps2[i];
    ga[i] = (int64_t)g[0] * out->acc_mps2[0] + (int64_t)g[1] * out->acc_mps2[1] +
            (int64_t)g[2] * out->acc_mps2[2];
  }
  int32_t w[SC_AXES];
  sc_comp_triad(&c->cal.gyr, &tp, wr_gyr, ga, w, &sat);
  for (int i = 0; i < SC_AXES; ++i)
    out->gyr_rad_s[i] = sc_sat32((int64_t)w[i] - c->field_bias_rad_s[i], &sat);
  if (sat != 0u) flags |= SC_FLAG_SATURATED;
  out->flags = flags;
  if (c->sample_count != UINT32_MAX) ++c->sample_count;
  if ((flags & SC_FLAG_SATURATED) != 0u && c->saturation_count != UINT32_MAX) ++c->saturation_count;
  if ((flags & SC_FLAG_TEMP_CLAMPED) != 0u && c->temp_clamp_count != UINT32_MAX)
    ++c->temp_clamp_count;
}

/* ---- set-up (not on the per-sample path) ---- */

static int sc_comp_triad_admissible(const sc_cal_triad_t *t) {
  for (int i = 0; i < SC_AXES; ++i) {
    int64_t cs = 0, ms = 0;
    for (int k = 0; k < SC_BIAS_TERMS; ++k) cs += sc_abs64(t->bias[i][k]);
    for (int j = 0; j < SC_AXES; ++j) ms += sc_abs64(t->m[i][j]);
    const int64_t ss = sc_abs64(t->scale_tc[i][0]) + sc_abs64(t->scale_tc[i][1]);
    if (cs > ((int64_t)1 << 30) || ms >= ((int64_t)1 << 32) || ss >= ((int64_t)1 << 31)) return 0;
  }
  return 1;
}

sc_status_t sc_comp_init(sc_comp_t *c, const sc_cal_t *cal, const sc_q10_22_t *field_bias) {
  if (c == 0 || cal == 0) return SC_ERR_ARG;
  const sc_status_t st = sc_cal_validate(cal);
  if (st != SC_OK) return st;
  if (!sc_comp_triad_admissible(&cal->acc) || !sc_comp_triad_admissible(&cal->gyr))
    return SC_ERR_RANGE;
  c->cal = *cal;
  for (int i = 0; i < SC_AXES; ++i) c->field_bias_rad_s[i] = field_bias ? field_bias[i] : 0;
  c->saturation_count = 0u;
  c->temp_clamp_count = 0u;
  c->sample_count = 0u;
  return SC_OK;
}

void sc_comp_set_field_bias(sc_comp_t *c, const sc_q10_22_t field_bias[SC_AXES]) {
  if (c == 0 || field_bias == 0) return;
  for (int i = 0; i < SC_AXES; ++i) c->field_bias_rad_s[i] = field_bias[i];
}

/* ---- entry points ----
 * int16 path: |w*r| < 2^31 * 2^15 = 2^46, so wr = w*r*2^16 < 2^62 needs no check.
 * int32 path: w*r is clamped to +-2^46 (an input of more than the chain's range,
 * |w*r| >= 2^31 internal LSB, already saturates u; the clamp only keeps the sum inside int64)
 * and flagged. */
void sc_comp_apply16(sc_comp_t *c, const sc_raw16_sample_t *in, sc_comp_sample_t *out) {
  int64_t wa[SC_AXES], wg[SC_AXES];
  for (int i = 0; i < SC_AXES; ++i) {
    wa[i] = (int64_t)c->cal.acc.lsb_weight * in->acc_lsb[i] * 65536;
    wg[i] = (int64_t)c->cal.gyr.lsb_weight * in->gyr_lsb[i] * 65536;
  }
  sc_comp_core(c, wa, wg, in->temp_degc, 0u, out);
}

static int64_t sc_comp_scaled32(int32_t w, int32_t r, uint32_t *sat) {
  const int64_t lim = (int64_t)1 << 46;
  int64_t p = (int64_t)w * r;
  if (p > lim) {
    p = lim;
    *sat = 1u;
  } else if (p < -lim) {
    p = -lim;
    *sat = 1u;
  }
  return p * 65536;
}

void sc_comp_apply(sc_comp_t *c, const sc_raw_sample_t *in, sc_comp_sample_t *out) {
  int64_t wa[SC_AXES], wg[SC_AXES];
  uint32_t sat = 0u;
  for (int i = 0; i < SC_AXES; ++i) {
    wa[i] = sc_comp_scaled32(c->cal.acc.lsb_weight, in->acc_lsb[i], &sat);
    wg[i] = sc_comp_scaled32(c->cal.gyr.lsb_weight, in->gyr_lsb[i], &sat);
  }
  sc_comp_core(c, wa, wg, in->temp_degc, sat ? SC_FLAG_SATURATED : 0u, out);
}
