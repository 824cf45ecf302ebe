/* strapcal — per-sample fixed-point compensation (the model of sc/params.h, no FPU assumed).
 *
 * API contract (implementation and scaling paragraphs: comp.c). Outputs:
 *   acceleration  Q12.20 m/s^2   (sc_q12_20_t)
 *   angular rate  Q10.22 rad/s   (sc_q10_22_t)
 * Inputs: raw counts (int16 path, or int32 path for 20/24-bit parts; |count| < 2^23), the
 * sensor temperature in Q16.16 degC.
 * The per-sample path has no division, no data-dependent loop, no malloc, no OS call.
 */
#ifndef SC_COMP_H
#define SC_COMP_H

#include <stdint.h>

#include "sc/fixed.h"
#include "sc/image.h"
#include "sc/params.h" /* SC_FLAG_* */
#include "sc/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  int32_t acc_lsb[SC_AXES];
  int32_t gyr_lsb[SC_AXES];
  sc_q16_16_t temp_degc;
} sc_raw_sample_t;

typedef struct {
  int16_t acc_lsb[SC_AXES];
  int16_t gyr_lsb[SC_AXES];
  sc_q16_16_t temp_degc;
} sc_raw16_sample_t;

typedef struct {
  sc_q12_20_t acc_mps2[SC_AXES];
  sc_q10_22_t gyr_rad_s[SC_AXES];
  uint32_t flags; /* SC_FLAG_TEMP_CLAMPED | SC_FLAG_SATURATED | SC_FLAG_INPUT_SATURATED |
                     SC_FLAG_OVERLOAD */
} sc_comp_sample_t;

/* Every term of the model is applied, K2 and the quadratic g-sensitivity G2 (image version 2)
 * included, and the overload detection is part of every sample (no build options). */

/* Sample rate that sc_comp_init assumes for the overload hold until sc_comp_set_rate. */
#define SC_COMP_DEFAULT_RATE_HZ 1000u

/* Prepared compensation state. Counters only grow (until sc_comp_init) and stop at UINT32_MAX.
 * sc_comp_init refuses (SC_ERR_FIELD) what sc_cal_validate refuses; that rule includes the
 * sets whose terms could overflow the chain's 64-bit accumulators (comp.c, "Admissible
 * parameter sets"), so an image that decodes is one the compensation accepts. Every single
 * field may still span its whole format; only these sums are limited, all far beyond any
 * physical part:
 *   - per axis, |c0'| + |c1'| + |c2'| + |c3'| < 2^30 internal LSB (the bias polynomial stays
 *     within half the internal range, 256 m/s^2 or 64 rad/s, at every temperature);
 *   - per row of M_a and M_g, |M_i0| + |M_i1| + |M_i2| < 4;
 *   - per axis, |s1'| + |s2'| < 1/2 (the scale correction stays within +-50 %);
 *   - per row of G, |G_i0| + |G_i1| + |G_i2| < 2^-5 (rad/s)/(m/s^2) (17.9 (deg/s)/g).
 *   - per row of G and G2, sum_j |G_ij| / 2^-5 + sum_k |G2_ik| / 2^-16 < 1 (raw: sum |G| +
 *     2 sum |G2| < 2^32; with G2 = 0 the version 1 rule); K2 raw != INT32_MIN.
 * The int32 path clamps counts to [-2^23, 2^23 - 1] (flagged SATURATED).
 *
 * Overload (stateful, unlike the reference): a sample with a count |r| >= its triad's
 * sat_counts is flagged SC_FLAG_INPUT_SATURATED and
 * SC_FLAG_OVERLOAD; the hold_samples samples after the last such sample are flagged
 * SC_FLAG_OVERLOAD. hold_samples = round(overload_hold_ms * rate / 1000). */
typedef struct {
  sc_cal_t cal; /* the active parameter set */
  sc_q10_22_t field_bias_rad_s[SC_AXES];
  /* The per-temperature terms (comp.c, "temperature"), computed once per temperature code: */
  int64_t tb_acc[SC_AXES]; /* -b(tau) * 2^31 + 2^30, Q.(f+31) */
  int64_t tb_gyr[SC_AXES];
  int32_t td_acc[SC_AXES]; /* d = sf(tau) - 1, Q0.32 */
  int32_t td_gyr[SC_AXES];
  int64_t c0t_acc[SC_AXES]; /* prepared by sc_comp_init: -c0' * 2^31 + 2^30 */
  int64_t c0t_gyr[SC_AXES];
  sc_q16_16_t t_key;         /* the temperature input they were computed for */
  uint32_t t_flags;          /* its SC_FLAG_TEMP_CLAMPED */
  int32_t nk2[SC_AXES];      /* prepared: -K2 (comp.c, K2) */
  uint32_t sat_off[2];       /* prepared per triad: sat_counts - 1, or 2^31 (detection off) */
  uint32_t sat_span[2];      /* prepared per triad: 2 sat_counts - 1, or 2^32 - 1 */
  uint32_t hold_samples;     /* the overload hold in samples (sc_comp_set_rate) */
  uint32_t hold_left;        /* samples still to flag after the last saturated input */
  uint32_t saturation_count; /* samples with at least one saturated output */
  uint32_t temp_clamp_count; /* samples whose temperature was clamped */
  uint32_t sample_count;
  uint32_t input_sat_count; /* samples with a saturated input */
  uint32_t overload_count;  /* samples flagged SC_FLAG_OVERLOAD */
} sc_comp_t;

/* SC_OK for any set (cal != NULL): every term of a valid set is applied. Kept for the callers
 * that ask (until issue 30 a build without G2 refused a set with it). Does not validate
 * (sc_cal_validate). */
sc_status_t sc_comp_supports(const sc_cal_t *cal);

/* Validate (sc_cal_validate) and install a parameter set and field bias;
 * resets the counters and the overload hold, which it computes for SC_COMP_DEFAULT_RATE_HZ.
 * On error the state is unchanged. field_bias may be NULL (zero). */
sc_status_t sc_comp_init(sc_comp_t *c, const sc_cal_t *cal, const sc_q10_22_t *field_bias);

/* The sensor's sample rate (1..8000 Hz; others are ignored): sets hold_samples from the
 * installed set's overload_hold_ms. Call after every sc_comp_init. */
void sc_comp_set_rate(sc_comp_t *c, uint32_t rate_hz);

/* Replace only the field bias (the factory set stays). */
void sc_comp_set_field_bias(sc_comp_t *c, const sc_q10_22_t field_bias[SC_AXES]);

/* Compensate one 6-axis sample with temperature, the overload detection included: a count at
 * or beyond its triad's sat_counts flags the sample SC_FLAG_INPUT_SATURATED | SC_FLAG_OVERLOAD
 * (with detection off, a count of INT32_MAX still reads as one) and (re)starts the hold; the
 * hold_samples samples after the last such one are flagged SC_FLAG_OVERLOAD; counted in
 * input_sat_count and overload_count. Stateful, unlike the reference.
 *
 * Cost on a Cortex-M4 (GCC 12.2 -O2, soft-float ABI, every term of the model active incl. K2
 * and G2, saturated-input detection on, the call included; instructions counted exactly by the
 * `fw_comp` benchmark under QEMU; docs/compensation.md, "Cortex-M4 figures"): see the README's
 * table (fw_sample_path_insns, fw_sample_path_insns_int32 and their _temp_change figures: a
 * sample whose temperature code differs from the previous sample's also recomputes the
 * per-temperature terms, one out-of-line call). The same work for every sample but for that
 * call and the rare out-of-line part (a saturated or clamped sample, a running hold): no
 * data-dependent loop. */
void sc_comp_apply(sc_comp_t *c, const sc_raw_sample_t *in, sc_comp_sample_t *out);
void sc_comp_apply16(sc_comp_t *c, const sc_raw16_sample_t *in, sc_comp_sample_t *out);

#ifdef __cplusplus
}
#endif

#endif /* SC_COMP_H */
