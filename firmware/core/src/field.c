/* strapcal — in-field zero-rate and reversal gyro-bias routines (API: sc/field.h, derivations:
 * docs/field.md). Integer arithmetic only.
 *
 * Scaling. Samples: gyro Q10.22 rad/s, acc Q12.20 m/s^2, called "LSB" below per triad.
 * Accumulators hold deviations d = x - ref from the first sample of the window (int64): the
 * per-sample gate bounds |d| <= 2^20 LSB (checked in sc_field_config_check), so with at most
 * 2^21 samples per window sum(d^2) < 2^61 and sum(d) < 2^41. Means are formed in LSB * 2^8
 * ("Q30" for the gyro: rad/s * 2^30), variances in LSB^2. Earth rate is carried in rad/s * 2^40
 * (7.29e-5 rad/s = 8.0e7 counts: relative resolution 1e-8). Unit vectors and angles are Q3.29.
 * Every division rounds to nearest (ties away from zero); nothing wraps: inputs that could
 * overflow are either clamped (rotation integration) or abort the routine (the per-sample gate).
 */
#include "sc/field.h"

#include <stddef.h>

#define GYR 0
#define ACC 1

/* WGS-84 Earth rate 7.2921150e-5 rad/s in rad/s * 2^40. */
#define EARTH_RATE_Q40 80178387LL
#define Q29_ONE 536870912LL     /* 1.0 in Q3.29 */
#define Q29_PI 1686629713LL     /* pi in Q3.29 */
#define Q29_HALF_PI 843314857LL /* pi/2 in Q3.29 */
#define DEV_LIMIT (1LL << 20)   /* largest per-sample gate, LSB (see the scaling paragraph) */
#define ROT_CLAMP (1LL << 28)   /* rate clamp in the rotation integration, LSB (64 rad/s) */
#define MAX_WINDOW (1u << 21)
#define MAX_TIMEOUT (1u << 20)

/* ---------------------------------------------------------------- integer helpers */

static int64_t sc_div_round(int64_t a, int64_t b) {
  /* b > 0 */
  return a >= 0 ? (a + b / 2) / b : -((-a + b / 2) / b);
}

static int64_t sc_iabs64(int64_t a) { return a < 0 ? -a : a; }

/* floor(sqrt(v)) for v >= 0 (bitwise, 32 iterations). */
static int64_t sc_isqrt64(int64_t v) {
  uint64_t x = (uint64_t)(v < 0 ? 0 : v);
  uint64_t r = 0, bit = 1ull << 62;
  while (bit > x) bit >>= 2;
  while (bit != 0) {
    if (x >= r + bit) {
      x -= r + bit;
      r = (r >> 1) + bit;
    } else {
      r >>= 1;
    }
    bit >>= 2;
  }
  return (int64_t)r;
}

/* v * k / 2^16 for v >= 0, k >= 0, without the intermediate overflow of v * k. */
static int64_t sc_mul_q16(int64_t v, int64_t k) {
  return (v >> 16) * k + (((v & 0xFFFF) * k + 0x8000) >> 16);
}

static int32_t sc_sat32(int64_t v) {
  if (v > INT32_MAX) return INT32_MAX;
  if (v < INT32_MIN) return INT32_MIN;
  return (int32_t)v;
}

/* Multiply two Q3.29 numbers (|a|,|b| < 4). */
static int64_t sc_mul_q29(int64_t a, int64_t b) { return sc_div_round(a * b, Q29_ONE); }

/* sin and cos of x in Q3.29, |x| <= pi/2, Taylor series to x^11 / x^12 in Horner form: the
 * truncation error at pi/2 is below 6e-8 (about 30 Q29 LSB), far below what matters here. */
static int64_t sc_sin_q29(int64_t x) {
  int64_t s = sc_mul_q29(x, x);
  int64_t t = Q29_ONE - sc_div_round(s, 110);
  t = Q29_ONE - sc_div_round(sc_mul_q29(s, t), 72);
  t = Q29_ONE - sc_div_round(sc_mul_q29(s, t), 42);
  t = Q29_ONE - sc_div_round(sc_mul_q29(s, t), 20);
  t = Q29_ONE - sc_div_round(sc_mul_q29(s, t), 6);
  return sc_mul_q29(x, t);
}

static int64_t sc_cos_q29(int64_t x) {
  int64_t s = sc_mul_q29(x, x);
  int64_t t = Q29_ONE - sc_div_round(s, 132);
  t = Q29_ONE - sc_div_round(sc_mul_q29(s, t), 90);
  t = Q29_ONE - sc_div_round(sc_mul_q29(s, t), 56);
  t = Q29_ONE - sc_div_round(sc_mul_q29(s, t), 30);
  t = Q29_ONE - sc_div_round(sc_mul_q29(s, t), 12);
  t = Q29_ONE - sc_div_round(sc_mul_q29(s, t), 2);
  return t;
}

static void sc_zero_bytes(void *p, size_t n) {
  uint8_t *b = (uint8_t *)p;
  size_t i;
  for (i = 0; i < n; ++i) b[i] = 0;
}

/* ---------------------------------------------------------------- configuration */

void sc_field_config_default(sc_field_config_t *cfg, uint32_t rate_hz) {
  uint32_t block;
  if (!cfg) return;
  sc_zero_bytes(cfg, sizeof(*cfg));
  if (rate_hz < 1u) rate_hz = 1u;
  if (rate_hz > 8000u) rate_hz = 8000u;
  block = rate_hz < 16u ? 16u : rate_hz; /* 1 s blocks (at least 16 samples) */
  cfg->sample_rate_hz = rate_hz;
  cfg->block_samples = block;
  cfg->window_samples = 30u * block;     /* 30 s */
  cfg->gyr_density_rad_s = 878;          /* 0.003 deg/s/sqrt(Hz), Q8.24 */
  cfg->gyr_bias_instability_rad_s = 81;  /* 1 deg/h, Q8.24 */
  cfg->acc_density_mps2 = 823;           /* 20 ug/sqrt(Hz), Q10.22 */
  cfg->acc_bias_instability_mps2 = 411;  /* 10 ug, Q10.22 */
  cfg->gyr_vibration_rad_s = 2928;       /* 0.01 deg/s rms, Q8.24 */
  cfg->acc_vibration_mps2 = 4113;        /* 0.1 mg rms, Q10.22 */
  cfg->gyr_bias_plausible_rad_s = 14640; /* 0.2 deg/s, Q10.22 */
  cfg->gravity_mps2 = 10283058;          /* 9.80665 m/s^2, Q12.20 */
  cfg->gravity_tol_mps2 = 104858;        /* 0.1 m/s^2, Q12.20 */
  cfg->latitude_rad = 0;
  cfg->gate_sigmas = 6u;
  cfg->rev_positions = 2u;
  cfg->rev_angle_tol_rad = 93701454;               /* 10 deg, Q3.29 */
  cfg->rev_tilt_tol_rad = 9370145;                 /* 1 deg, Q3.29 */
  cfg->rev_rotate_timeout_samples = 60u * rate_hz; /* 60 s */
  cfg->rev_settle_blocks = 2u;
}

/* Per-sample noise variance in output LSB^2: density^2 * fs + vibration^2. The densities are
 * in the chain formats (Q8.24 rad/s, Q10.22 m/s^2): 2 more fractional bits than the outputs,
 * hence the division by 16. Inputs bounded by the config check (density < 2^20, vib < 2^24,
 * fs <= 8000): < 2^54. */
static int64_t sc_sample_var(int32_t density, int32_t vib, uint32_t fs) {
  int64_t d = density, v = vib;
  return sc_div_round(d * d * (int64_t)fs + v * v, 16);
}

/* 1 + z*sqrt(2/(n-1)) in Q16: the chi-square upper gate for a variance from n samples (normal
 * approximation of chi^2 with n-1 degrees of freedom, mean n-1, variance 2(n-1)). */
static int64_t sc_chi_gate_q16(uint32_t n, uint32_t z) {
  int64_t r = sc_isqrt64(sc_div_round(2LL << 32, (int64_t)n - 1)); /* sqrt(2/(n-1)) in Q16 */
  return 65536 + (int64_t)z * r;
}

static void sc_derive_gates(sc_field_t *f) {
  const sc_field_config_t *c = &f->cfg;
  int t;
  for (t = 0; t < 2; ++t) {
    int32_t dens = t == GYR ? c->gyr_density_rad_s : c->acc_density_mps2;
    int32_t vib = t == GYR ? c->gyr_vibration_rad_s : c->acc_vibration_mps2;
    int32_t bi = t == GYR ? c->gyr_bias_instability_rad_s : c->acc_bias_instability_mps2;
    int64_t bi_lsb = sc_div_round(bi, 4); /* chain format -> output format */
    int64_t var = sc_sample_var(dens, vib, c->sample_rate_hz);
    f->g_var_sample[t] = var;
    /* per sample: |x - ref| <= z*sqrt(2*var) (ref = a previous sample or block mean), plus the
     * drift the bias instability allows between the two */
    f->g_spike[t] = (int64_t)c->gate_sigmas * sc_isqrt64(2 * var) + 2 * bi_lsb + 1;
    f->g_var_block[t] = sc_mul_q16(var, sc_chi_gate_q16(c->block_samples, c->gate_sigmas)) + 1;
    f->g_var_window[t] =
        sc_mul_q16(var, sc_chi_gate_q16(c->window_samples, c->gate_sigmas)) + bi_lsb * bi_lsb + 1;
  }
  /* rest after a turn: |block mean of (rate - previous pose mean)| within z block-mean sigmas
   * plus 2x the Earth rate (its horizontal part changes with heading) plus 2 B */
  f->g_rest_mean = (int64_t)c->gate_sigmas *
                       sc_isqrt64(sc_div_round(f->g_var_sample[GYR], (int64_t)c->block_samples)) +
                   sc_div_round(2 * EARTH_RATE_Q40, 1LL << 18) +
                   2 * sc_div_round(c->gyr_bias_instability_rad_s, 4) + 1;
  f->earth_v_q40 = sc_div_round(EARTH_RATE_Q40 * sc_sin_q29(c->latitude_rad), Q29_ONE);
  f->earth_h_q40 = sc_div_round(EARTH_RATE_Q40 * sc_cos_q29(c->latitude_rad), Q29_ONE);
}

sc_status_t sc_field_config_check(const sc_field_config_t *c) {
  sc_field_t tmp;
  if (!c) return SC_ERR_ARG;
  if (c->sample_rate_hz < 1u || c->sample_rate_hz > 8000u) return SC_ERR_ARG;
  if (c->block_samples < 16u || c->block_samples > 65536u) return SC_ERR_ARG;
  if (c->window_samples < 4u * c->block_samples || c->window_samples > MAX_WINDOW ||
      c->window_samples % c->block_samples != 0u)
    return SC_ERR_ARG;
  if (c->gyr_density_rad_s <= 0 || c->gyr_density_rad_s >= (1 << 20)) return SC_ERR_ARG;
  if (c->acc_density_mps2 <= 0 || c->acc_density_mps2 >= (1 << 20)) return SC_ERR_ARG;
  if (c->gyr_bias_instability_rad_s < 0 || c->gyr_bias_instability_rad_s >= (1 << 24))
    return SC_ERR_ARG;
  if (c->acc_bias_instability_mps2 < 0 || c->acc_bias_instability_mps2 >= (1 << 24))
    return SC_ERR_ARG;
  if (c->gyr_vibration_rad_s < 0 || c->gyr_vibration_rad_s >= (1 << 24)) return SC_ERR_ARG;
  if (c->acc_vibration_mps2 < 0 || c->acc_vibration_mps2 >= (1 << 24)) return SC_ERR_ARG;
  if (c->gyr_bias_plausible_rad_s <= 0) return SC_ERR_ARG;
  if (c->gravity_mps2 <= 0 || c->gravity_tol_mps2 < 0) return SC_ERR_ARG;
  if (c->latitude_rad > Q29_HALF_PI || c->latitude_rad < -Q29_HALF_PI) return SC_ERR_ARG;
  if (c->gate_sigmas < 1u || c->gate_sigmas > 20u) return SC_ERR_ARG;
  if (c->rev_positions != 2u && c->rev_positions != 4u) return SC_ERR_ARG;
  if (c->rev_angle_tol_rad <= 0 || c->rev_angle_tol_rad >= Q29_HALF_PI / 2) return SC_ERR_ARG;
  if (c->rev_tilt_tol_rad <= 0 || c->rev_tilt_tol_rad >= Q29_HALF_PI) return SC_ERR_ARG;
  if (c->rev_rotate_timeout_samples < 1u || c->rev_rotate_timeout_samples > MAX_TIMEOUT)
    return SC_ERR_ARG;
  if (c->rev_settle_blocks < 1u || c->rev_settle_blocks > 64u) return SC_ERR_ARG;
  tmp.cfg = *c;
  sc_derive_gates(&tmp);
  if (tmp.g_spike[GYR] > DEV_LIMIT || tmp.g_spike[ACC] > DEV_LIMIT) return SC_ERR_ARG;
  return SC_OK;
}

/* ---------------------------------------------------------------- window accumulation */

static void sc_window_reset(sc_field_t *f) {
  sc_zero_bytes(f->sum, sizeof(f->sum));
  sc_zero_bytes(f->sum2, sizeof(f->sum2));
  sc_zero_bytes(f->bsum, sizeof(f->bsum));
  sc_zero_bytes(f->bsum2, sizeof(f->bsum2));
  sc_zero_bytes(f->q_first, sizeof(f->q_first));
  sc_zero_bytes(f->q_last, sizeof(f->q_last));
  f->bref_valid = 0;
  f->n = 0;
  f->nb = 0;
}

static sc_status_t sc_start(sc_field_t *f, const sc_field_config_t *cfg, uint32_t positions,
                            uint8_t source) {
  sc_status_t st;
  if (!f) return SC_ERR_ARG;
  st = sc_field_config_check(cfg);
  if (st != SC_OK) return st;
  sc_zero_bytes(f, sizeof(*f));
  f->cfg = *cfg;
  f->positions = positions;
  f->source = source;
  sc_derive_gates(f);
  sc_window_reset(f);
  f->state = SC_FIELD_MEASURE;
  return SC_OK;
}

sc_status_t sc_field_start_zero_rate(sc_field_t *f, const sc_field_config_t *cfg) {
  return sc_start(f, cfg, 1u, SC_FIELD_SRC_ZERO_RATE);
}

sc_status_t sc_field_start_reversal(sc_field_t *f, const sc_field_config_t *cfg) {
  if (!cfg) return SC_ERR_ARG;
  return sc_start(f, cfg, cfg->rev_positions,
                  cfg->rev_positions == 4u ? SC_FIELD_SRC_REVERSAL4 : SC_FIELD_SRC_REVERSAL2);
}

static sc_field_state_t sc_finish(sc_field_t *f, uint8_t state, uint8_t reason) {
  f->state = state;
  f->reason = reason;
  f->res.reason = reason;
  return (sc_field_state_t)state;
}

/* Variance (LSB^2) from sums of deviations over n samples; >= 0. */
static int64_t sc_variance(int64_t s, int64_t s2, uint32_t n) {
  int64_t v = s2 - sc_div_round(s * s, (int64_t)n);
  if (v < 0) v = 0;
  return sc_div_round(v, (int64_t)n - 1);
}

/* Unit vector (Q3.29) of the mean specific force given in LSB * 2^8 (Q12.28 m/s^2); also returns
 * |a| in the same units. */
static int64_t sc_unit_vector(const int64_t a_q28[SC_AXES], int32_t up[SC_AXES]) {
  int64_t a16[SC_AXES], n2 = 0, norm;
  int i;
  for (i = 0; i < SC_AXES; ++i) {
    a16[i] = sc_div_round(a_q28[i], 16); /* Q24: |a| < 2^31 keeps the squares < 2^62 / 3 */
    n2 += a16[i] * a16[i];
  }
  norm = sc_isqrt64(n2);
  for (i = 0; i < SC_AXES; ++i)
    up[i] = norm > 0 ? sc_sat32(sc_div_round(a16[i] * Q29_ONE, norm)) : 0;
  return norm * 16;
}

/* Called at the end of a stationary window: gates, then the per-pose result. Returns 0 when the
 * window passes, else finishes the routine. */
static int sc_window_end(sc_field_t *f) {
  const sc_field_config_t *c = &f->cfg;
  uint32_t p = f->pose, i;
  uint32_t nq = c->window_samples / 4u;
  int64_t mean_q30[SC_AXES], acc_q28[SC_AXES], dq[SC_AXES];
  int64_t var[2][SC_AXES];
  int64_t anorm_q28, sig_mean_lsb_q8[SC_AXES];
  int32_t up[SC_AXES];
  int t;
  uint32_t N = f->n;
  for (t = 0; t < 2; ++t)
    for (i = 0; i < SC_AXES; ++i) var[t][i] = sc_variance(f->sum[t][i], f->sum2[t][i], N);
  for (i = 0; i < SC_AXES; ++i) {
    mean_q30[i] = (int64_t)f->ref[GYR][i] * 256 + sc_div_round(f->sum[GYR][i] * 256, N);
    acc_q28[i] = (int64_t)f->ref[ACC][i] * 256 + sc_div_round(f->sum[ACC][i] * 256, N);
    /* 1-sigma of the mean: the larger of the model and the measured variance over N (docs). */
    {
      int64_t v = var[GYR][i] > f->g_var_sample[GYR] ? var[GYR][i] : f->g_var_sample[GYR];
      sig_mean_lsb_q8[i] = sc_isqrt64(sc_div_round(v * 65536, N));
    }
  }
  anorm_q28 = sc_unit_vector(acc_q28, up);
  /* gravity magnitude */
  if (sc_iabs64(anorm_q28 - (int64_t)c->gravity_mps2 * 256) > (int64_t)c->gravity_tol_mps2 * 256) {
    sc_finish(f, SC_FIELD_REJECTED, SC_FIELD_R_GRAVITY);
    return 1;
  }
  /* tilt: change of the mean specific force from the first to the last quarter, its component
   * across gravity (a change along gravity is no tilt). Noise of the difference: 2*var/nq per
   * axis; allowance 2*B_acc for the accelerometer's own drift. The gate is on the norm. */
  {
    int64_t bi = sc_div_round(c->acc_bias_instability_mps2, 4);
    int64_t sd_q8 = sc_isqrt64(sc_div_round(2 * f->g_var_sample[ACC] * 65536, nq));
    int64_t gate_q8 = (int64_t)c->gate_sigmas * sd_q8 + 2 * bi * 256;
    int64_t along = 0, h2 = 0;
    for (i = 0; i < SC_AXES; ++i) {
      dq[i] = sc_div_round((f->q_last[i] - f->q_first[i]) * 256, nq); /* LSB * 2^8 */
      /* clamp (a change this large is a tilt anyway) so that the squares below fit */
      if (dq[i] > (1LL << 29)) dq[i] = 1LL << 29;
      if (dq[i] < -(1LL << 29)) dq[i] = -(1LL << 29);
      along += dq[i] * up[i];
    }
    along = sc_div_round(along, Q29_ONE);
    for (i = 0; i < SC_AXES; ++i) {
      int64_t h = dq[i] - sc_div_round(along * up[i], Q29_ONE);
      h2 += h * h;
    }
    if (h2 > gate_q8 * gate_q8) {
      sc_finish(f, SC_FIELD_REJECTED, SC_FIELD_R_TILT);
      return 1;
    }
  }
  /* window variance (chi-square gate over the whole window) */
  for (t = 0; t < 2; ++t)
    for (i = 0; i < SC_AXES; ++i)
      if (var[t][i] > f->g_var_window[t]) {
        sc_finish(f, SC_FIELD_REJECTED, t == GYR ? SC_FIELD_R_GYR_NOISE : SC_FIELD_R_ACC_NOISE);
        return 1;
      }
  /* mean rate against vertical Earth rate + plausible bias + horizontal Earth rate + noise */
  for (i = 0; i < SC_AXES; ++i) {
    int64_t ev_q30 = sc_div_round(sc_div_round(f->earth_v_q40 * up[i], Q29_ONE), 1024);
    int64_t gate_q30 = (int64_t)c->gyr_bias_plausible_rad_s * 256 +
                       sc_div_round(f->earth_h_q40, 1024) +
                       (int64_t)c->gate_sigmas * sig_mean_lsb_q8[i];
    if (sc_iabs64(mean_q30[i] - ev_q30) > gate_q30) {
      sc_finish(f, SC_FIELD_REJECTED, SC_FIELD_R_MEAN_RATE);
      return 1;
    }
  }
  /* pose result */
  for (i = 0; i < SC_AXES; ++i) {
    f->pose_mean_q30[p][i] = mean_q30[i];
    f->pose_mean_rad_s[p][i] = sc_sat32(sc_div_round(mean_q30[i], 256));
    f->pose_acc_mps2[p][i] = sc_sat32(sc_div_round(acc_q28[i], 256));
    f->pose_sigma_q8[p][i] = sig_mean_lsb_q8[i];
    f->pose_up[p][i] = up[i];
  }
  if (p == 0u) {
    for (i = 0; i < SC_AXES; ++i) {
      f->res.residual_sigma_rad_s[i] = sc_sat32(sc_isqrt64(var[GYR][i]));
      f->res.residual_sigma_mps2[i] = sc_sat32(sc_isqrt64(var[ACC][i]));
      f->res.up[i] = up[i];
    }
  }
  f->res.sample_count += N;
  return 0;
}

/* Accept a stationary sample into the window; returns nonzero if the routine finished. */
static int sc_measure_sample(sc_field_t *f, const sc_comp_sample_t *s) {
  const sc_field_config_t *c = &f->cfg;
  uint32_t N = c->window_samples, nq = N / 4u;
  uint32_t i;
  int t;
  if (f->n == 0u) {
    for (i = 0; i < SC_AXES; ++i) {
      f->ref[GYR][i] = s->gyr_rad_s[i];
      f->ref[ACC][i] = s->acc_mps2[i];
    }
  }
  for (t = 0; t < 2; ++t) {
    for (i = 0; i < SC_AXES; ++i) {
      int64_t x = t == GYR ? s->gyr_rad_s[i] : s->acc_mps2[i];
      int64_t d = x - f->ref[t][i];
      /* Spike gate against the previous block mean (the first sample in the first block). */
      int64_t r = f->bref_valid ? f->bref[t][i] : f->ref[t][i];
      if (sc_iabs64(x - r) > f->g_spike[t]) {
        sc_finish(f, SC_FIELD_ABORTED, t == GYR ? SC_FIELD_R_GYR_SPIKE : SC_FIELD_R_ACC_SPIKE);
        return 1;
      }
      f->sum[t][i] += d;
      f->sum2[t][i] += d * d;
      f->bsum[t][i] += d;
      f->bsum2[t][i] += d * d;
      if (t == ACC) {
        if (f->n < nq) f->q_first[i] += d;
        if (f->n >= N - nq) f->q_last[i] += d;
      }
    }
  }
  ++f->n;
  if (++f->nb == c->block_samples) {
    for (t = 0; t < 2; ++t) {
      for (i = 0; i < SC_AXES; ++i) {
        int64_t v = sc_variance(f->bsum[t][i], f->bsum2[t][i], f->nb);
        if (v > f->g_var_block[t]) {
          sc_finish(f, SC_FIELD_ABORTED, t == GYR ? SC_FIELD_R_GYR_NOISE : SC_FIELD_R_ACC_NOISE);
          return 1;
        }
        f->bref[t][i] = sc_sat32(f->ref[t][i] + sc_div_round(f->bsum[t][i], f->nb));
        f->bsum[t][i] = 0;
        f->bsum2[t][i] = 0;
      }
    }
    f->bref_valid = 1;
    f->nb = 0;
  }
  return 0;
}

/* Angle between two unit vectors (Q3.29) small enough? |a x b| <= sin(tol) and a.b > 0. */
static int sc_same_direction(const int32_t a[SC_AXES], const int32_t b[SC_AXES], int32_t tol) {
  int64_t cx = sc_div_round((int64_t)a[1] * b[2] - (int64_t)a[2] * b[1], Q29_ONE);
  int64_t cy = sc_div_round((int64_t)a[2] * b[0] - (int64_t)a[0] * b[2], Q29_ONE);
  int64_t cz = sc_div_round((int64_t)a[0] * b[1] - (int64_t)a[1] * b[0], Q29_ONE);
  int64_t dot = (int64_t)a[0] * b[0] + (int64_t)a[1] * b[1] + (int64_t)a[2] * b[2];
  int64_t st = sc_sin_q29(tol);
  return dot > 0 && cx * cx + cy * cy + cz * cz <= st * st;
}

/* Final result of a completed routine (all poses accepted). */
static void sc_compute_result(sc_field_t *f) {
  uint32_t n = f->positions, k, i;
  int64_t acc_up[SC_AXES];
  int32_t up[SC_AXES];
  if (n == 0u) return; /* unreachable: positions is 2 or 4 (checked at start) */
  for (i = 0; i < SC_AXES; ++i) {
    int64_t s = 0, v = 0;
    for (k = 0; k < n; ++k) {
      s += f->pose_mean_q30[k][i];
      v += f->pose_sigma_q8[k][i] * f->pose_sigma_q8[k][i];
    }
    f->res_mean_q30[i] = sc_div_round(s, (int64_t)n);
    /* sigma of the mean of n independent pose means; plus the final rounding (1/12 LSB^2) */
    f->res.sigma_rad_s[i] =
        sc_sat32(sc_div_round(sc_isqrt64(sc_div_round(v, (int64_t)n * n) + 5461), 256));
    acc_up[i] = 0;
    for (k = 0; k < n; ++k) acc_up[i] += (int64_t)f->pose_acc_mps2[k][i] * 256;
  }
  /* vertical direction: mean over the poses (they agree within rev_tilt_tol) */
  sc_unit_vector(acc_up, up);
  for (i = 0; i < SC_AXES; ++i) {
    int64_t ev_q30 = sc_div_round(sc_div_round(f->earth_v_q40 * up[i], Q29_ONE), 1024);
    f->res.up[i] = up[i];
    f->res.earth_vertical_rad_s[i] = sc_sat32(sc_div_round(ev_q30, 256));
    f->res.bias_rad_s[i] = sc_sat32(sc_div_round(f->res_mean_q30[i] - ev_q30, 256));
    if (n >= 2u) {
      /* Horizontal Earth rate seen in pose 1: the difference of poses 180 deg apart halves it. */
      uint32_t opp = n / 2u;
      f->res.earth_horizontal_rad_s[i] =
          sc_sat32(sc_div_round(f->pose_mean_q30[0][i] - f->pose_mean_q30[opp][i], 512));
    }
  }
  if (n >= 2u) {
    uint32_t opp = n / 2u;
    int64_t v = 0;
    for (i = 0; i < SC_AXES; ++i)
      v += f->pose_sigma_q8[0][i] * f->pose_sigma_q8[0][i] +
           f->pose_sigma_q8[opp][i] * f->pose_sigma_q8[opp][i];
    /* per axis (mean over the axes of the variances), halved difference: /4 */
    f->res.earth_horizontal_sigma_rad_s =
        sc_sat32(sc_div_round(sc_isqrt64(sc_div_round(v, 12)), 256));
  }
  f->res.positions = n;
  f->res.source = f->source;
}

/* One axis of the rotation integration: w = rate minus the last pose's mean (its bias and Earth
 * rate), clamped to 64 rad/s; adds w * up[i] to *dot (< 2^28 * 2^30 * 3 in total). */
static int64_t sc_rate_about_up_term(const sc_field_t *f, const sc_comp_sample_t *s, uint32_t i,
                                     int64_t *dot) {
  int64_t w = (int64_t)s->gyr_rad_s[i] - f->pose_mean_rad_s[f->pose - 1u][i];
  if (w > ROT_CLAMP) w = ROT_CLAMP;
  if (w < -ROT_CLAMP) w = -ROT_CLAMP;
  *dot += w * f->pose_up[0][i];
  return w;
}

/* Rotation phase (reversal): integrate the rate about pose 1's up, wait for rest. */
static sc_field_state_t sc_rotate_sample(sc_field_t *f, const sc_comp_sample_t *s) {
  const sc_field_config_t *c = &f->cfg;
  int64_t dot = 0;
  uint32_t i;
  int t;
  for (i = 0; i < SC_AXES; ++i) {
    int64_t w = sc_rate_about_up_term(f, s, i, &dot);
    f->rot_bsum[i] += w;
  }
  f->angle_sum_q30 += sc_div_round(dot, 1 << 21); /* LSB Q22 * Q29 / 2^21 = rad/s Q30 */
  if (++f->rot_samples > c->rev_rotate_timeout_samples) {
    sc_finish(f, SC_FIELD_ABORTED, SC_FIELD_R_TIMEOUT);
    return SC_FIELD_ABORTED;
  }
  /* rest detector: block variance within the block gates (deviations from the block's first
   * sample, clamped so a fast turn cannot overflow the sums) */
  if (f->nb == 0u)
    for (i = 0; i < SC_AXES; ++i) {
      f->ref[GYR][i] = s->gyr_rad_s[i];
      f->ref[ACC][i] = s->acc_mps2[i];
    }
  for (t = 0; t < 2; ++t)
    for (i = 0; i < SC_AXES; ++i) {
      int64_t d = (int64_t)(t == GYR ? s->gyr_rad_s[i] : s->acc_mps2[i]) - f->ref[t][i];
      if (d > DEV_LIMIT) d = DEV_LIMIT;
      if (d < -DEV_LIMIT) d = -DEV_LIMIT;
      f->bsum[t][i] += d;
      f->bsum2[t][i] += d * d;
    }
  if (++f->nb == c->block_samples) {
    int rest = 1;
    int64_t angle_q30 = sc_div_round(f->angle_sum_q30, (int64_t)c->sample_rate_hz);
    int64_t step_q30 = (f->positions == 4u ? Q29_HALF_PI : Q29_PI) * 2;
    /* A steady turn has no variance: at rest the rate must also be back at the previous
     * pose's mean (bias + Earth rate), within the noise of a block mean and the change of the
     * horizontal Earth rate with heading. */
    for (i = 0; i < SC_AXES; ++i) {
      if (sc_iabs64(sc_div_round(f->rot_bsum[i], f->nb)) > f->g_rest_mean) rest = 0;
      f->rot_bsum[i] = 0;
    }
    for (t = 0; t < 2; ++t)
      for (i = 0; i < SC_AXES; ++i) {
        if (sc_variance(f->bsum[t][i], f->bsum2[t][i], f->nb) > f->g_var_block[t]) rest = 0;
        f->bsum[t][i] = 0;
        f->bsum2[t][i] = 0;
      }
    f->nb = 0;
    /* at rest and turned at least half way: settle, then measure the next pose */
    if (rest && sc_iabs64(angle_q30) * 2 >= step_q30) {
      if (++f->settle >= c->rev_settle_blocks) {
        f->settle = 0;
        sc_window_reset(f);
        f->state = SC_FIELD_MEASURE;
      }
    } else {
      f->settle = 0;
    }
  }
  return (sc_field_state_t)f->state;
}

/* After pose p (>= 1) was measured: check the rotation and the gravity direction. */
static int sc_check_pose(sc_field_t *f) {
  const sc_field_config_t *c = &f->cfg;
  uint32_t p = f->pose;
  int64_t angle_q29 = sc_div_round(f->angle_sum_q30, (int64_t)c->sample_rate_hz * 2);
  int64_t step_q29 = f->positions == 4u ? Q29_HALF_PI : Q29_PI;
  if (p - 1u < 3u) f->res.rotation_rad[p - 1u] = sc_sat32(angle_q29);
  if (sc_iabs64(sc_iabs64(angle_q29) - step_q29) > c->rev_angle_tol_rad) {
    sc_finish(f, SC_FIELD_REJECTED, SC_FIELD_R_ROT_ANGLE);
    return 1;
  }
  /* all steps in the same direction (4 positions: 0, 90, 180, 270 deg) */
  if (p == 1u) f->rot_sign = angle_q29 < 0 ? -1 : 1;
  if ((angle_q29 < 0 ? -1 : 1) != f->rot_sign) {
    sc_finish(f, SC_FIELD_REJECTED, SC_FIELD_R_ROT_ANGLE);
    return 1;
  }
  /* a rotation about the vertical leaves the gravity direction in the body frame unchanged */
  if (!sc_same_direction(f->pose_up[0], f->pose_up[p], c->rev_tilt_tol_rad)) {
    sc_finish(f, SC_FIELD_REJECTED, SC_FIELD_R_ROT_TILT);
    return 1;
  }
  return 0;
}

sc_field_state_t sc_field_feed(sc_field_t *f, const sc_comp_sample_t *s) {
  if (!f) return SC_FIELD_IDLE;
  if (!s) return (sc_field_state_t)f->state;
  if (f->state == SC_FIELD_MEASURE) {
    if (s->flags & SC_FLAG_SATURATED) return sc_finish(f, SC_FIELD_ABORTED, SC_FIELD_R_SATURATED);
    if (sc_measure_sample(f, s)) return (sc_field_state_t)f->state;
    /* during the next pose's window the turn is integrated too (it should add ~nothing) */
    if (f->pose > 0u) {
      int64_t dot = 0;
      uint32_t i;
      for (i = 0; i < SC_AXES; ++i) (void)sc_rate_about_up_term(f, s, i, &dot);
      f->angle_sum_q30 += sc_div_round(dot, 1 << 21);
    }
    if (f->n < f->cfg.window_samples) return SC_FIELD_MEASURE;
    if (sc_window_end(f)) return (sc_field_state_t)f->state;
    if (f->pose > 0u && sc_check_pose(f)) return (sc_field_state_t)f->state;
    if (f->pose + 1u >= f->positions) {
      sc_compute_result(f);
      return sc_finish(f, SC_FIELD_DONE, SC_FIELD_OK);
    }
    ++f->pose;
    f->angle_sum_q30 = 0;
    sc_zero_bytes(f->rot_bsum, sizeof(f->rot_bsum));
    f->rot_samples = 0;
    f->settle = 0;
    sc_window_reset(f);
    f->state = SC_FIELD_ROTATE;
    return SC_FIELD_ROTATE;
  }
  if (f->state == SC_FIELD_ROTATE) {
    if (s->flags & SC_FLAG_SATURATED) return sc_finish(f, SC_FIELD_ABORTED, SC_FIELD_R_SATURATED);
    return sc_rotate_sample(f, s);
  }
  return (sc_field_state_t)f->state;
}

void sc_field_abort(sc_field_t *f) {
  if (!f) return;
  if (f->state == SC_FIELD_MEASURE || f->state == SC_FIELD_ROTATE)
    sc_finish(f, SC_FIELD_ABORTED, SC_FIELD_R_CALLER);
}

sc_field_state_t sc_field_state(const sc_field_t *f) {
  return f ? (sc_field_state_t)f->state : SC_FIELD_IDLE;
}

sc_field_reason_t sc_field_reason(const sc_field_t *f) {
  return f ? (sc_field_reason_t)f->reason : SC_FIELD_OK;
}

uint32_t sc_field_progress_pct(const sc_field_t *f) {
  uint64_t need, done;
  if (!f || f->state == SC_FIELD_IDLE) return 0u;
  if (f->state == SC_FIELD_DONE) return 100u;
  need = (uint64_t)f->cfg.window_samples * f->positions;
  done = (uint64_t)f->cfg.window_samples * f->pose + (f->state == SC_FIELD_MEASURE ? f->n : 0u);
  if (done >= need) return 99u;
  return (uint32_t)(done * 100u / need);
}

sc_status_t sc_field_result(const sc_field_t *f, sc_field_result_t *out) {
  if (!f || !out) return SC_ERR_ARG;
  *out = f->res;
  switch ((sc_field_state_t)f->state) {
    case SC_FIELD_DONE: return SC_OK;
    case SC_FIELD_ABORTED:
    case SC_FIELD_REJECTED:
      if (f->reason == SC_FIELD_R_TIMEOUT) return SC_ERR_TIMEOUT;
      if (f->reason == SC_FIELD_R_CALLER) return SC_ERR_STATE;
      if (f->reason == SC_FIELD_R_ROT_ANGLE || f->reason == SC_FIELD_R_ROT_TILT)
        return SC_ERR_REJECTED;
      return SC_ERR_MOTION;
    default: return SC_ERR_STATE;
  }
}

sc_status_t sc_field_to_bias(const sc_field_t *f, sc_field_bias_t *out) {
  int64_t bi;
  uint32_t i;
  if (!f || !out) return SC_ERR_ARG;
  if (f->state != SC_FIELD_DONE) return SC_ERR_STATE;
  /* The stored uncertainty adds the bias instability (chain format -> output: /4): what the
   * bias may wander by after the measurement (docs/field.md). */
  bi = sc_div_round(f->cfg.gyr_bias_instability_rad_s, 4);
  for (i = 0; i < SC_AXES; ++i) {
    int64_t sg = f->res.sigma_rad_s[i];
    out->bias_rad_s[i] = f->res.bias_rad_s[i];
    out->sigma_rad_s[i] = sc_sat32(sc_isqrt64(sg * sg + bi * bi));
  }
  out->source = f->source;
  return SC_OK;
}

sc_status_t sc_field_commit(const sc_field_t *f, sc_store_t *store) {
  sc_field_bias_t b;
  sc_status_t st;
  if (!f || !store) return SC_ERR_ARG;
  st = sc_field_to_bias(f, &b);
  if (st != SC_OK) return st;
  return sc_store_field_write(store, &b);
}
