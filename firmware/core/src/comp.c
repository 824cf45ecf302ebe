/* strapcal — per-sample fixed-point compensation (sc/comp.h): the model of sc/params.h in its
 * order of operations, every intermediate in a stated format. Measured figures and the error
 * budget: docs/compensation.md.
 *
 * Notation. f is the chain's internal fraction (22 for m/s^2, 24 for rad/s, sc/fixed.h): an
 * "internal LSB" is 2^-f of the unit; the outputs have f - 2 fractional bits (the chain's two
 * guard bits). rshr(x, n) = floor((x + 2^(n-1)) / 2^n), round to nearest with ties toward
 * +inf; sat32() clamps to int32 and flags SC_FLAG_SATURATED. Every sum below is an exact int64
 * sum (SMULL/SMLAL on the M4); the only roundings are the rshr() named in each paragraph.
 *
 * Admissible parameter sets. sc_comp_init refuses (SC_ERR_RANGE) a set for which one of the
 * 64-bit sums could overflow; inside these limits no sum can wrap (each paragraph gives its
 * bound), so the saturation points named below are the only ones:
 *   (C1) per axis  sum_k |c_k'| < 2^30 internal LSB       |bias sum| < 2^61
 *   (C2) per row   sum_j |M_ij| < 4  (raw < 2^31)          |M u| * 2^29 < 2^62
 *   (C3) per axis  |s1'| + |s2'| < 1/2 (raw < 2^30)        |sf - 1| < 1/2
 *   (C4) per row   sum_j |G_ij| + 2 sum_k |G2_ik| < 2^32 raw  |G a|/4 + |G2 q| < 2^61 (Q.55)
 *   (C5) per axis  K2 raw != INT32_MIN                    -K2 fits int32
 * K2 needs no further limit: its format (Qm9.41, |K2| < 2^-10 s^2/m) keeps |K2 u| < 1/2 for
 * every u of the internal range.
 *
 * Two implementations of the same arithmetic: portable C, and on cores with the DSP extension
 * (__ARM_FEATURE_DSP: Cortex-M4/M7/M33) ACLE intrinsics (QADD, QSUB) and one-instruction inline
 * asm (SMLAL, SMMLA, SSAT), with the sticky Q flag as the saturation detector: cleared at entry
 * (__set_saturation_occurred), read once at the end. GCC models APSR.Q for the ACLE saturating
 * intrinsics and the SSAT asm is volatile, so none of them moves across the clear or the read
 * (checked in the disassembly). The two agree bit for bit by construction (each DSP sequence
 * computes exactly the portable expression next to it); tests/portable/test_comp_golden.c
 * proves it on x86-64 and on the emulated Cortex-M4.
 */
#include "sc/comp.h"

/* GCC's first scheduling pass (before register allocation) lengthens the live ranges of this
 * straight-line chain past the M4's 13 usable registers: on GCC 12 -O2 it costs ~20 spill
 * instructions per sample (469 vs 449 measured) and ~300 bytes. Results do not depend on it. */
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("no-schedule-insns")
#endif

#if defined(__ARM_FEATURE_DSP) && defined(__ARM_FEATURE_QBIT) && defined(__ARM_FEATURE_SAT)
#define SC_COMP_DSP 1
#include <arm_acle.h>
#else
#define SC_COMP_DSP 0
#endif

#define SC_K30 ((int32_t)1 << 30)
#if defined(__GNUC__)
#define SC_INLINE __attribute__((always_inline))
/* Set-up and rare paths: optimised for size (GCC optimises cold functions with -Os). */
#define SC_COLD __attribute__((cold))
#else
#define SC_INLINE
#define SC_COLD
#endif
#if defined(__GNUC__) && !defined(__clang__)
#define SC_UNROLL _Pragma("GCC unroll 3")
#define SC_UNROLL6 _Pragma("GCC unroll 6")
#else
#define SC_UNROLL
#define SC_UNROLL6
#endif
#define SC_K29 ((int32_t)1 << 29)
#if defined(__GNUC__)
#define SC_NOINLINE __attribute__((noinline))
#else
#define SC_NOINLINE
#endif

/* ---- primitives ----
 * Each has a portable C definition and, on DSP cores, one or two instructions computing exactly
 * the same value. Arithmetic right shifts of negative values: GCC and Clang define them as
 * floor shifts. */

static inline SC_INLINE int64_t sc_rshr64(int64_t x, unsigned n) {
  return (x + ((int64_t)1 << (n - 1u))) >> n;
}

static inline SC_INLINE int32_t sc_sat32(int64_t x, uint32_t *sat) {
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

/* acc + a*b, exact (SMLAL). */
static inline SC_INLINE int64_t sc_mla64(int64_t acc, int32_t a, int32_t b) {
#if SC_COMP_DSP
  __asm__("smlal %Q0, %R0, %1, %2" : "+r"(acc) : "r"(a), "r"(b));
  return acc;
#else
  return acc + (int64_t)a * b;
#endif
}

/* floor((a*b + 2^31) / 2^32): the rounded high word (SMMULR). */
static inline SC_INLINE int32_t sc_mmulr(int32_t a, int32_t b) {
#if SC_COMP_DSP
  int32_t r;
  __asm__("smmulr %0, %1, %2" : "=r"(r) : "r"(a), "r"(b));
  return r;
#else
  return (int32_t)(((int64_t)a * b + 0x80000000LL) >> 32);
#endif
}

/* k + floor(a*b / 2^32) (SMMLA). */
static inline SC_INLINE int32_t sc_mmla(int32_t a, int32_t b, int32_t k) {
#if SC_COMP_DSP
  int32_t r;
  __asm__("smmla %0, %1, %2, %3" : "=r"(r) : "r"(a), "r"(b), "r"(k));
  return r;
#else
  return (int32_t)((uint32_t)k + (uint32_t)(int32_t)(((int64_t)a * b) >> 32));
#endif
}

/* sat32(floor(x / 2^31)): the chain's saturating narrowing (u and the outputs; the rounding
 * constant 2^30 is already inside x). DSP: with x = hi*2^32 + lo, the value is
 * 2*hi + bit31(lo); QADD(hi, QADD(hi, bit)) is exactly its saturation (the inner QADD can only
 * saturate when hi = INT32_MAX, where the outer one saturates anyway) and sets the Q flag. */
static inline SC_INLINE int32_t sc_narrow31(int64_t x, uint32_t *sat) {
#if SC_COMP_DSP
  (void)sat;
  const int32_t hi = (int32_t)(x >> 32);
  return __qadd(hi, __qadd(hi, (int32_t)((uint32_t)x >> 31)));
#else
  return sc_sat32(x >> 31, sat);
#endif
}

static inline SC_INLINE int32_t sc_sat_sub(int32_t a, int32_t b, uint32_t *sat) {
#if SC_COMP_DSP
  (void)sat;
  return __qsub(a, b);
#else
  return sc_sat32((int64_t)a - b, sat);
#endif
}

/* Saturating clamp of an int32 to `bits` bits (SSAT, sets Q; portable: flags *sat). `bits` is a
 * constant after inlining (SSAT takes an immediate). */
static inline SC_INLINE int32_t sc_comp_ssat(int32_t r, unsigned bits, uint32_t *sat) {
#if SC_COMP_DSP
  (void)sat;
  int32_t q;
  __asm__ volatile("ssat %0, %1, %2"
                   : "=r"(q)
                   : "n"(bits), "r"(r)
                   : "cc"); /* ACLE's __ssat trips -Wsign-conversion */
  return q;
#else
  const int32_t rmax = (int32_t)((1u << (bits - 1u)) - 1u);
  if (r > rmax) {
    *sat = 1u;
    return rmax;
  }
  if (r < -rmax - 1) {
    *sat = 1u;
    return -rmax - 1;
  }
  return r;
#endif
}

/* Counters stop at UINT32_MAX instead of wrapping. */
static inline SC_INLINE uint32_t sc_comp_inc(uint32_t n) {
  return n + ((n != UINT32_MAX) ? 1u : 0u);
}

/* ---- temperature: once per temperature code ----
 * Everything that depends on the temperature alone is computed by sc_comp_temperature when the
 * sample's Q16.16 code differs from the previous sample's (and by sc_comp_init, for T_ref), and
 * kept in sc_comp_t: the clamp flag, the bias constants tb (below) and the scale corrections d.
 * A sample with the same code as the one before reads them; the arithmetic is the same either
 * way (every sum is exact), so a cached and a recomputed sample give the same bits.
 * T (Q16.16) clamps to [T_min, T_max] (SC_FLAG_TEMP_CLAMPED); dT = T - T_ref, |dT| < 2^23 raw
 * (sc_cal_validate: |T - T_ref| < 128 degC). tau = dT/128 in Q1.31 is dT * 2^8: exact.
 * tau^2 = rshr(tau * tau, 31), tau^3 = rshr(tau^2 * tau, 31): Q1.31, |error| <= 2^-32 and
 * <= 2^-32 * (1 + |tau|); both stay inside (-1, 1), so -tau^k fits int32.
 * tb = -c0 * 2^31 + 2^30 + sum_k c_k * (-tau^k), k = 1..3, in Q.(f+31): the bias part of u's
 * accumulator with u's rounding constant 2^30, every product exact (SMLAL), |tb| < 2^61 by (C1).
 * The polynomial is evaluated in power form on the shared tau^k (the reference's Horner form is
 * the same polynomial; in 32 bits Horner would round three times, the power form rounds only
 * tau^k): its error is |c2'| 2^-32 + |c3'| 2^-31 at most, below 1/4 internal LSB for |c2'|,
 * |c3'| < 2^29 (128 m/s^2, 32 rad/s at 128 degC from T_ref).
 * d = sf - 1 = rshr(s1' tau + s2' tau^2, 30) in Q0.32 (the products are Q.62, their sum
 * |.| < 2^61 by (C3), so |d| < 2^31 raw): |error| <= 2^-33 relative to v. */
static inline SC_INLINE int64_t sc_comp_bias_at(int64_t c0t, const int32_t b[SC_BIAS_TERMS],
                                                const int32_t nt[SC_BIAS_TERMS - 1]) {
  int64_t s = c0t; /* -c0 * 2^31 + 2^30, prepared by sc_comp_init */
  SC_UNROLL
  for (int k = 1; k < SC_BIAS_TERMS; ++k) s = sc_mla64(s, b[k], nt[k - 1]);
  return s;
}

static inline SC_INLINE int32_t sc_comp_d(const int32_t s[SC_SCALE_TERMS], const int32_t tau[3]) {
  const int64_t dsum = sc_mla64((int64_t)s[0] * tau[0], s[1], tau[1]);
  return (int32_t)sc_rshr64(dsum, 30u);
}

static SC_NOINLINE void sc_comp_temperature(sc_comp_t *c, sc_q16_16_t t_in) {
  const sc_cal_t *cal = &c->cal;
  sc_q16_16_t t = t_in;
  uint32_t flags = 0u;
  if (t < cal->t_min_degc) {
    t = cal->t_min_degc;
    flags = SC_FLAG_TEMP_CLAMPED;
  } else if (t > cal->t_max_degc) {
    t = cal->t_max_degc;
    flags = SC_FLAG_TEMP_CLAMPED;
  }
  const int32_t tau1 = (t - cal->t_ref_degc) * 256; /* |dT| < 2^23: no overflow */
  const int32_t tau2 = (int32_t)sc_rshr64((int64_t)tau1 * tau1, 31u);
  const int32_t tau3 = (int32_t)sc_rshr64((int64_t)tau2 * tau1, 31u);
  const int32_t tau[3] = {tau1, tau2, tau3};
  const int32_t nt[3] = {-tau1, -tau2, -tau3};
  SC_UNROLL
  for (int i = 0; i < SC_AXES; ++i) {
    c->tb_acc[i] = sc_comp_bias_at(c->c0t_acc[i], cal->acc.bias[i], nt);
    c->tb_gyr[i] = sc_comp_bias_at(c->c0t_gyr[i], cal->gyr.bias[i], nt);
    c->td_acc[i] = sc_comp_d(cal->acc.scale_tc[i], tau);
    c->td_gyr[i] = sc_comp_d(cal->gyr.scale_tc[i], tau);
  }
  c->t_key = t_in;
  c->t_flags = flags;
}

/* ---- the scaled reading, and the saturated-input test on the raw count ----
 * Accumulator: int64, Q.(f+31): tb (above) plus the scaled reading wr = w*r*2^16 (Q17.15 weight
 * times counts is Q.(f+15); |wr| <= 2^62).
 * int16: |w*r| < 2^31 * 2^15, so w * (r*2^16) is one SMLAL onto tb and needs no check.
 * int32: counts clamp to [-2^23, 2^23 - 1] (the API's range; SSAT #24, flagged SATURATED).
 * p = w * (r*2^8) is one SMULL (|p| < 2^62); it saturates to [-2^54, 2^54 - 1] (SSAT #23 on
 * its high word, flagged, the low word then the limit's), which only |w*r| >= 2^46 reaches
 * (2^31 internal LSB, the chain's range: a weight of 256 LSB/count or more with counts near
 * 2^23; u saturates there too), and then wr = p*2^8 <= 2^62 in magnitude. Below that, wr is exact
 * for every weight: the 16-bit-class weights of 20/24-bit parts take the same few instructions as
 * the small ones. Saturated input (overload): |r| >= S  <=>  (uint32)(r + S - 1) >= 2S - 1, exact
 * for every int32 r and 1 <= S < 2^31 (r + S - 1 wraps only for r <= -S, landing at or above 2^31 +
 * S - 1 >= 2S - 1), with off = S - 1 and span = 2S - 1 prepared by sc_comp_init; detection off: off
 * = 2^31 and span = 2^32 - 1, which only a count of INT32_MAX reaches (far outside the int32 path's
 * range, |count| < 2^23). The test sees the count before any clamp. */
static inline SC_INLINE uint32_t sc_comp_hit(int32_t r, uint32_t off, uint32_t span) {
  return ((uint32_t)r + off >= span) ? 1u : 0u;
}

static inline SC_INLINE int64_t sc_comp_reading(const sc_comp_t *c, const sc_raw16_sample_t *s16,
                                                const sc_raw_sample_t *s32, int wide, int gyr,
                                                int i, int64_t tb, uint32_t *hit, uint32_t *sat) {
  const sc_cal_triad_t *t = gyr ? &c->cal.gyr : &c->cal.acc;
  if (!wide) {
    const int32_t r = gyr ? s16->gyr_lsb[i] : s16->acc_lsb[i];
    *hit |= sc_comp_hit(r, c->sat_off[gyr], c->sat_span[gyr]);
    return sc_mla64(tb, t->lsb_weight, r * 65536);
  }
  const int32_t r = gyr ? s32->gyr_lsb[i] : s32->acc_lsb[i];
  *hit |= sc_comp_hit(r, c->sat_off[gyr], c->sat_span[gyr]);
  const int64_t p = (int64_t)t->lsb_weight * (sc_comp_ssat(r, 24u, sat) * 256);
  const int32_t hi0 = (int32_t)(p >> 32);
  const int32_t hi = sc_comp_ssat(hi0, 23u, sat);
  /* Saturated: the low word of the limit (2^54 - 1 or -2^54), not the product's. */
  const uint32_t lo = (hi == hi0) ? (uint32_t)p : ((hi < 0) ? 0u : 0xFFFFFFFFu);
  const uint64_t wr = ((uint64_t)(int64_t)hi << 40) | ((uint64_t)lo << 8);
  return tb + (int64_t)wr;
}

/* ---- u = w*r - b(tau) [- G a] from its accumulator ----
 * acc holds tb + wr, for the gyro also -G a / 4 and -G2 q (< 2^61 together, below): total
 * < 2^63, exact: nothing is rounded before the single rounding to Q.f (floor of /2^31 after the
 * +2^30 in tb: rshr 31) and the saturation to int32 there, the chain's range (+-512 m/s^2,
 * +-128 rad/s). The 31 bits below u are kept as the residual eps = (u_exact - u) * 2^32, so
 * that M (below) sees u to 2^-32 internal LSB: without it M's gain (sum |M_ij| up to 4, times
 * sf up to 1.5) would amplify u's rounding to more than one output LSB. The residual of a
 * saturated u is meaningless but bounded (|eps| < 2^31, i.e. < 1/2 internal LSB); such a sample
 * is flagged anyway.
 *
 * K2 (accelerometer only; nk2 = NULL for the gyro): n = u - K2 u^2 on the same accumulator.
 * u0 = sat32(rshr(acc, 31)) is u rounded to Q.f (saturated: an input beyond the chain's range
 * is flagged, even when K2 would bring it back); p = rshr(-K2 * u0, 32) is K2 u in Q0.31
 * (Qm9.41 times Q.22 is Q.63; |p| <= 2^30 by K2's format), one rounding of at most 2^-32;
 * p * u0 is then Q.(f+31), added exactly (|.| <= 2^61; the sum stays below 2^63). The error
 * against K2 * u_exact^2: |u0| 2^-32 (p's rounding, <= 1/2 internal LSB at 512 m/s^2, 0.15 at
 * 16 g) plus 2 |K2 u| |u_exact - u0| <= |K2 u| internal LSB (0.016 at 1 mg/g^2 and 16 g). */
static inline SC_INLINE int32_t sc_comp_u(int64_t acc, const int32_t *nk2, int32_t *eps,
                                          uint32_t *sat) {
  if (nk2 != 0) {
    const int32_t u0 = sc_narrow31(acc, sat);
    acc = sc_mla64(acc, sc_mmulr(*nk2, u0), u0);
  }
  /* The residual of the rounding, eps = (u_exact - u) * 2^32 in [-2^31, 2^31): the 31 bits
   * below u, re-centred. (2*low - 2^31 computed as (low << 1) XOR 2^31.) */
  const uint32_t lo = (uint32_t)acc;
#if SC_COMP_DSP
  *eps = (int32_t)((lo << 1) ^ 0x80000000u);
#else
  *eps = (int32_t)(2 * (int64_t)(lo & 0x7FFFFFFFu) - 2147483648LL);
#endif
  return sc_narrow31(acc, sat);
}

/* ---- v = M u, y = (1 + s1 dT + s2 dT^2) .* v, to the output format ----
 * v: three 32x32->64 products, Q3.29 * Q.f = Q.(f+29), summed exactly: |v| < 2^62 by (C2),
 * plus M eps / 2^32 (three SMMUL/SMMLA, in the same Q.(f+29); three floors lose < 3 units).
 * Not rounded: the scale factor d (per temperature, above) is applied to the 64-bit v.
 * y = v + d*v/2^32, with v = vh*2^32 + vl (vh signed high word, vl unsigned low word):
 * d*vh exactly (SMLAL), plus 2*floor(d * floor(vl/2) / 2^32) (SMMLA), which loses < 4 units
 * of Q.(f+29) (< 2^-27 internal LSB). The output's rounding constant 2^30 rides in the SMMLA's
 * addend (2 * 2^29). |y| < 2^62 + 2^61 + 2^31 < 2^63.
 * Output: sat32(floor(y / 2^31)), Q.(f+29) -> Q.(f-2): one rounding (<= 1/2 output LSB) and
 * the output format's saturation (+-2048 m/s^2, +-512 rad/s), the only saturation point of y. */
static inline SC_INLINE int32_t sc_comp_out(int64_t v, int32_t d, uint32_t *sat) {
  const int32_t vh = (int32_t)(v >> 32);
  const int32_t vl2 = (int32_t)((uint32_t)v >> 1);
  const int32_t t = sc_mmla(d, vl2, SC_K29); /* floor(d*vl2 / 2^32) + 2^29 */
  const int64_t y = sc_mla64(v, d, vh) + 2 * (int64_t)t;
  return sc_narrow31(y, sat);
}

/* One triad from its u accumulators acc[i] (Q.(f+31), above). */
static inline SC_INLINE void sc_comp_triad(const sc_cal_triad_t *t, const int32_t *nk2,
                                           const int32_t d[SC_AXES], const int64_t acc[SC_AXES],
                                           int32_t out[SC_AXES], uint32_t *sat) {
  int32_t u[SC_AXES], e[SC_AXES];
  SC_UNROLL
  for (int i = 0; i < SC_AXES; ++i) u[i] = sc_comp_u(acc[i], nk2 != 0 ? nk2 + i : 0, &e[i], sat);
  SC_UNROLL
  for (int i = 0; i < SC_AXES; ++i) {
    const int32_t *m = t->m[i];
    /* M (u + eps/2^32): the residuals' products land in the same Q.(f+29) after the SMMUL's
     * /2^32, three floors losing < 3 units (2^-27 internal LSB). */
    const int32_t corr = sc_mmla(m[2], e[2], sc_mmla(m[1], e[1], sc_mmla(m[0], e[0], 0)));
    const int64_t v = sc_mla64(sc_mla64(sc_mla64(corr, m[0], u[0]), m[1], u[1]), m[2], u[2]);
    out[i] = sc_comp_out(v, d[i], sat);
  }
}

/* The rare part of a sample, out of line: the counters of a saturated or clamped sample and the
 * overload hold (a saturated input (re)starts it, every other sample while it runs counts it
 * down). Reached only when one of them has work. */
SC_COLD static SC_NOINLINE void sc_comp_rare(sc_comp_t *c, uint32_t hit, sc_comp_sample_t *out) {
  uint32_t f = out->flags;
  if ((f & SC_FLAG_SATURATED) != 0u) c->saturation_count = sc_comp_inc(c->saturation_count);
  if ((f & SC_FLAG_TEMP_CLAMPED) != 0u) c->temp_clamp_count = sc_comp_inc(c->temp_clamp_count);
  if ((hit | c->hold_left) != 0u) {
    f |= SC_FLAG_OVERLOAD;
    if (hit != 0u) {
      f |= SC_FLAG_INPUT_SATURATED;
      c->hold_left = c->hold_samples;
      c->input_sat_count = sc_comp_inc(c->input_sat_count);
    } else {
      --c->hold_left;
    }
    c->overload_count = sc_comp_inc(c->overload_count);
  }
  out->flags = f;
}

/* ---- the sample (both entry points: wide = 0 reads s16, wide = 1 reads s32; each entry point
 * passes a constant, so that the choice is made at compile time) ----
 * The gyro's g-sensitivity uses the compensated acceleration output a (Q12.20, as the model:
 * after its scale terms): with na = sat32(-a) (only -INT32_MIN needs the saturation, a value
 * already flagged), G * na is Q.(37+20) = Q.(f+33) rad/s, |.| < 2^63 by (C4); floor(/4) brings
 * it to Q.(f+31) (error < 2^-31 internal LSB).
 * G2: the six products -q_k = rshr(a_j * na_l, 32) in Q.8 (m/s^2)^2 (|.| <= 2^30; rounding
 * <= 2^-9 (m/s^2)^2 each), times G2 (Qm16.47) is Q.55 = Q.(f+31), summed exactly into the same
 * accumulator (|.| < 2^61 with G by (C4)). Error: sum_k |G2_ik| 2^-9 rad/s, below 1/16 internal
 * LSB for sum_k |G2_ik| < 2^-19 (0.01 (deg/s)/g^2).
 * Field bias last: a saturating int32 subtraction in the output format. */
static inline SC_INLINE void sc_comp_run(sc_comp_t *c, const sc_raw16_sample_t *s16,
                                         const sc_raw_sample_t *s32, int wide,
                                         sc_comp_sample_t *out) {
  const sc_q16_16_t temp = wide ? s32->temp_degc : s16->temp_degc;
  if (temp != c->t_key) sc_comp_temperature(c, temp);
#if SC_COMP_DSP
  __set_saturation_occurred(0);
#endif
  uint32_t sat = 0u, hit = 0u;
  int64_t acc[SC_AXES];
  SC_UNROLL
  for (int i = 0; i < SC_AXES; ++i)
    acc[i] = sc_comp_reading(c, s16, s32, wide, 0, i, c->tb_acc[i], &hit, &sat);
  sc_comp_triad(&c->cal.acc, c->nk2, c->td_acc, acc, out->acc_mps2, &sat);
  const int32_t *a = out->acc_mps2;
  int32_t na[SC_AXES];
  SC_UNROLL
  for (int j = 0; j < SC_AXES; ++j) na[j] = sc_sat_sub(0, a[j], &sat);
  SC_UNROLL
  for (int i = 0; i < SC_AXES; ++i) {
    const int32_t *g = c->cal.g_sens_rad_s_per_mps2[i];
    const int64_t ga = sc_mla64(sc_mla64((int64_t)g[0] * na[0], g[1], na[1]), g[2], na[2]);
    acc[i] = sc_comp_reading(c, s16, s32, wide, 1, i, c->tb_gyr[i], &hit, &sat) + (ga >> 2);
  }
  /* G2, one product at a time into the three rows (the sums are exact: any order). */
  static const uint8_t qj[SC_GSENS2_TERMS] = {0, 1, 2, 0, 0, 1};
  static const uint8_t ql[SC_GSENS2_TERMS] = {0, 1, 2, 1, 2, 2};
  SC_UNROLL6
  for (int k = 0; k < SC_GSENS2_TERMS; ++k) {
    const int32_t nq = sc_mmulr(a[qj[k]], na[ql[k]]);
    SC_UNROLL
    for (int i = 0; i < SC_AXES; ++i)
      acc[i] = sc_mla64(acc[i], c->cal.g_sens2_rad_s_per_mps2sq[i][k], nq);
  }
  int32_t w[SC_AXES];
  sc_comp_triad(&c->cal.gyr, 0, c->td_gyr, acc, w, &sat);
  SC_UNROLL
  for (int i = 0; i < SC_AXES; ++i)
    out->gyr_rad_s[i] = sc_sat_sub(w[i], c->field_bias_rad_s[i], &sat);
#if SC_COMP_DSP
  sat |= (uint32_t)__saturation_occurred();
#endif
  const uint32_t flags = c->t_flags | ((sat != 0u) ? SC_FLAG_SATURATED : 0u);
  out->flags = flags;
  c->sample_count = sc_comp_inc(c->sample_count);
  if ((flags | hit | c->hold_left) != 0u) sc_comp_rare(c, hit, out);
}

/* ---- entry points: the same chain, inlined into each ---- */
void sc_comp_apply16(sc_comp_t *c, const sc_raw16_sample_t *in, sc_comp_sample_t *out) {
  sc_comp_run(c, in, 0, 0, out);
}

void sc_comp_apply(sc_comp_t *c, const sc_raw_sample_t *in, sc_comp_sample_t *out) {
  sc_comp_run(c, 0, in, 1, out);
}

/* ---- set-up (not on the per-sample path) ---- */

SC_COLD sc_status_t sc_comp_supports(const sc_cal_t *cal) { return cal != 0 ? SC_OK : SC_ERR_ARG; }

SC_COLD void sc_comp_set_rate(sc_comp_t *c, uint32_t rate_hz) {
  if (c == 0 || rate_hz < 1u || rate_hz > 8000u) return;
  /* <= 60000 ms * 8000 Hz + 500 < 2^32 */
  c->hold_samples = (c->cal.overload_hold_ms * rate_hz + 500u) / 1000u;
  if (c->hold_left > c->hold_samples) c->hold_left = c->hold_samples;
}

SC_COLD sc_status_t sc_comp_init(sc_comp_t *c, const sc_cal_t *cal, const sc_q10_22_t *field_bias) {
  if (c == 0 || cal == 0) return SC_ERR_ARG;
  /* One rule for every reader and writer (sc/image.h): the accumulator limits are in it. */
  const sc_status_t st = sc_cal_validate(cal);
  if (st != SC_OK) return st;
  c->cal = *cal;
  /* The saturated-input test's constants of each triad (sc_comp_hit). */
  const int32_t sat_counts[2] = {cal->acc.sat_counts, cal->gyr.sat_counts};
  for (int t = 0; t < 2; ++t) {
    const uint32_t s = sat_counts[t] > 0 ? (uint32_t)sat_counts[t] : 0x80000000u;
    c->sat_off[t] = s - 1u + (sat_counts[t] > 0 ? 0u : 1u);
    c->sat_span[t] = 2u * s - 1u;
  }
  c->hold_left = 0u;
  sc_comp_set_rate(c, SC_COMP_DEFAULT_RATE_HZ);
  for (int i = 0; i < SC_AXES; ++i) {
    c->field_bias_rad_s[i] = field_bias ? field_bias[i] : 0;
    c->nk2[i] = -cal->acc_k2_s2_per_m[i]; /* fits: K2 != INT32_MIN by (C5) */
    /* -c0 * 2^31 plus the rounding constant 2^30 of u's narrowing (comp.c, temperature). */
    c->c0t_acc[i] = (int64_t)cal->acc.bias[i][0] * INT32_MIN + SC_K30;
    c->c0t_gyr[i] = (int64_t)cal->gyr.bias[i][0] * INT32_MIN + SC_K30;
  }
  sc_comp_temperature(c, cal->t_ref_degc); /* the per-temperature terms are always valid */
  c->saturation_count = 0u;
  c->temp_clamp_count = 0u;
  c->sample_count = 0u;
  c->input_sat_count = 0u;
  c->overload_count = 0u;
  return SC_OK;
}

SC_COLD void sc_comp_set_field_bias(sc_comp_t *c, const sc_q10_22_t field_bias[SC_AXES]) {
  if (c == 0 || field_bias == 0) return;
  for (int i = 0; i < SC_AXES; ++i) c->field_bias_rad_s[i] = field_bias[i];
}
