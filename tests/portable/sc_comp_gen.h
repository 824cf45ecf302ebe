/* strapcal — seeded generator of compensation parameter sets and raw samples, in plain C with
 * its own PRNG, so that the same seed gives the same bits on x86-64 and on the Cortex-M4.
 * Used by tests/portable/test_comp_golden.c (golden vectors, both machines) and by the
 * Cortex-M4 benchmark's on-target accuracy run (tests/m4/bench/bench_comp.c).
 *
 * Everything is integer: the sets are drawn raw in the firmware formats (no floating point,
 * so no libm or rounding-mode dependence). Every term of the model is non-zero. */
#ifndef SC_COMP_GEN_H
#define SC_COMP_GEN_H

#include <stdint.h>
#include <string.h>

#include "sc/comp.h"

/* splitmix64 (Steele, Lea, Flood 2014): a 64-bit state, full period, good enough mixing for
 * test data, and trivially portable. */
typedef struct {
  uint64_t s;
} sc_gen_t;

static inline uint64_t sc_gen_u64(sc_gen_t *g) {
  uint64_t z = (g->s += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/* Uniform signed value in [-(2^bits), 2^bits - 1], bits <= 31. */
static inline int32_t sc_gen_bits(sc_gen_t *g, unsigned bits) {
  const uint64_t r = sc_gen_u64(g) >> (64u - (bits + 1u));
  return (int32_t)((int64_t)r - ((int64_t)1 << bits));
}

/* Uniform in [lo, hi] (hi - lo < 2^32). */
static inline int32_t sc_gen_range(sc_gen_t *g, int32_t lo, int32_t hi) {
  const uint64_t span = (uint64_t)((int64_t)hi - (int64_t)lo) + 1u;
  return (int32_t)((int64_t)lo + (int64_t)((sc_gen_u64(g) >> 32) % span));
}

/* A signed value with a magnitude of about 2^(lo..hi) bits: spans several decades. */
static inline int32_t sc_gen_mag(sc_gen_t *g, unsigned lo_bits, unsigned hi_bits) {
  const unsigned b = (unsigned)sc_gen_range(g, (int32_t)lo_bits, (int32_t)hi_bits);
  return sc_gen_bits(g, b);
}

/* One triad: weight for `count_bits`-bit counts (|w r| < 2^31 internal LSB), biases with
 * sum_k |c_k'| < 2^30, M with diagonal 0.5..2 and off-diagonal terms up to +-0.25, scale terms
 * up to +-0.125. */
static inline void sc_gen_triad(sc_gen_t *g, unsigned count_bits, sc_cal_triad_t *t) {
  /* w: Q17.15, from 2^15 (1 LSB/count) to just below 2^(31 + 16 - count_bits). */
  const unsigned wb = 46u - count_bits; /* largest b: w < 2^(b+1) <= 2^(47 - bits) */
  const unsigned b = (unsigned)sc_gen_range(g, 15, (int32_t)(wb > 30u ? 30u : wb));
  t->lsb_weight =
      (int32_t)(((uint32_t)1 << b) + ((uint32_t)sc_gen_u64(g) & (((uint32_t)1 << b) - 1u)));
  for (int i = 0; i < SC_AXES; ++i) {
    t->bias[i][0] = sc_gen_mag(g, 8u, 28u);
    for (int k = 1; k < SC_BIAS_TERMS; ++k) t->bias[i][k] = sc_gen_mag(g, 8u, 27u);
    for (int j = 0; j < SC_AXES; ++j)
      t->m[i][j] = (i == j) ? sc_gen_range(g, 1 << 28, 1 << 30) : sc_gen_mag(g, 16u, 27u);
    for (int k = 0; k < SC_SCALE_TERMS; ++k) t->scale_tc[i][k] = sc_gen_mag(g, 16u, 28u);
  }
}

/* A complete admissible set: T range -40..85 degC about a T_ref of 0..50 degC, G across its
 * format range (each entry to half its limit), G2 up to 2^-21 (rad/s)/(m/s^2)^2 per term, so
 * that a row stays within (C4), K2
 * up to 2^-12 s^2/m (2.4 mg/g^2), saturation detection at 3/4..1 of the counts' full scale
 * and an overload hold of 0..20 ms. */
static inline void sc_gen_cal(sc_gen_t *g, unsigned count_bits, sc_cal_t *c) {
  memset(c, 0, sizeof *c);
  memcpy(c->serial, "GOLDEN", 6);
  c->cal_id = (uint32_t)sc_gen_u64(g);
  c->t_ref_degc = sc_gen_range(g, 0, 50 * 65536);
  c->t_min_degc = -40 * 65536;
  c->t_max_degc = 85 * 65536;
  sc_gen_triad(g, count_bits, &c->acc);
  sc_gen_triad(g, count_bits, &c->gyr);
  for (int i = 0; i < SC_AXES; ++i)
    for (int j = 0; j < SC_AXES; ++j) c->g_sens_rad_s_per_mps2[i][j] = sc_gen_bits(g, 30u);
  for (int i = 0; i < SC_AXES; ++i) {
    c->acc_k2_s2_per_m[i] = sc_gen_mag(g, 16u, 29u);
    for (int k = 0; k < SC_GSENS2_TERMS; ++k)
      c->g_sens2_rad_s_per_mps2sq[i][k] = sc_gen_mag(g, 12u, 26u);
  }
  const int32_t full = (int32_t)1 << (count_bits - 1u);
  c->acc.sat_counts = full - sc_gen_range(g, 0, full / 4);
  c->gyr.sat_counts = full - sc_gen_range(g, 0, full / 4);
  c->overload_hold_ms = (uint32_t)sc_gen_range(g, 0, 20);
}

/* A raw sample: counts across the whole `count_bits` range, temperature -50..95 degC. */
static inline void sc_gen_sample(sc_gen_t *g, unsigned count_bits, sc_raw_sample_t *s) {
  for (int i = 0; i < SC_AXES; ++i) {
    s->acc_lsb[i] = sc_gen_bits(g, count_bits - 1u);
    s->gyr_lsb[i] = sc_gen_bits(g, count_bits - 1u);
  }
  s->temp_degc = sc_gen_range(g, -50 * 65536, 95 * 65536);
}

#endif /* SC_COMP_GEN_H */
