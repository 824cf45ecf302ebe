/* strapcal — the fixed-point parameter set and its binary image.
 *
 * sc_cal_t is the parameter set in the firmware's formats (sc/fixed.h); the image is its
 * little-endian serialisation with magic, version, length and CRC-32C. Layout byte by byte in
 * docs/image.md and in image.c. The field bias is not part of the image: it is updated in the
 * field and stored apart, so that updating it never rewrites the factory image.
 */
#ifndef SC_IMAGE_H
#define SC_IMAGE_H

#include <stddef.h>
#include <stdint.h>

#include "sc/fixed.h"
#include "sc/params.h"
#include "sc/status.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SC_IMAGE_MAGIC 0x4C414353u         /* "SCAL" as little-endian bytes 53 43 41 4C */
#define SC_IMAGE_VERSION 2u                /* the version sc_image_encode writes */
#define SC_IMAGE_V1_SIZE 304u              /* bytes, version 1, CRC included */
#define SC_IMAGE_V2_SIZE 400u              /* bytes, version 2, CRC included */
#define SC_IMAGE_SIZE SC_IMAGE_V2_SIZE     /* the size sc_image_encode writes */
#define SC_IMAGE_MAX_SIZE SC_IMAGE_V2_SIZE /* a buffer of this size holds any version */
#define SC_OVERLOAD_HOLD_MAX_MS 60000u     /* longest overload hold an image may carry */

/* Polynomial coefficients are stored normalised to tau = dT/128: c_k' = c_k * 128^k, so every
 * coefficient has the LSB and range of the chain's internal format. */
typedef struct {
  sc_q17_15_t lsb_weight;               /* internal LSB per count, > 0 */
  int32_t bias[SC_AXES][SC_BIAS_TERMS]; /* Q10.22 m/s^2 (acc) or Q8.24 rad/s (gyro) */
  sc_q3_29_t m[SC_AXES][SC_AXES];
  sc_q1_31_t scale_tc[SC_AXES][SC_SCALE_TERMS]; /* s1', s2' (normalised) */
  int32_t sat_counts; /* |count| >= this is a saturated input; 0 = no detection (v1: 0) */
} sc_cal_triad_t;

typedef struct {
  char serial[SC_SERIAL_LEN];
  uint32_t cal_id;
  sc_q16_16_t t_ref_degc;
  sc_q16_16_t t_min_degc;
  sc_q16_16_t t_max_degc;
  sc_cal_triad_t acc; /* bias in Q10.22 m/s^2 */
  sc_cal_triad_t gyr; /* bias in Q8.24 rad/s */
  sc_qm5_37_t g_sens_rad_s_per_mps2[SC_AXES][SC_AXES];
  /* Version 2 terms; a version 1 image decodes with all of them 0 (the old model exactly). */
  sc_qm9_41_t acc_k2_s2_per_m[SC_AXES];                            /* K2 per sensing axis */
  sc_qm16_47_t g_sens2_rad_s_per_mps2sq[SC_AXES][SC_GSENS2_TERMS]; /* G2, row = gyro axis */
  uint32_t overload_hold_ms; /* samples flagged this long after a saturated input */
} sc_cal_t;

/* The one admissibility rule of a parameter set, shared by encode, decode, quantise, the store,
 * the device's image write and sc_comp_init: T_min < T_max, T_ref in [T_min, T_max],
 * |T - T_ref| < 128 degC over the range, weights > 0, diagonal of M in [0.25, 4), serial
 * printable ASCII followed by NULs only, and the accumulator limits of the compensation
 * (sc/comp.h, "Admissible parameter sets": per row sum |M_ij| < 4, per axis sum |c_k'| < 2^30
 * internal LSB and |s1'| + |s2'| < 1/2, per gyro row sum_j |G_ij| / 2^-5 (rad/s)/(m/s^2) plus
 * sum_k |G2_ik| / 2^-16 (rad/s)/(m/s^2)^2 below 1, i.e. in raw units sum|G| + 2 sum|G2| < 2^32,
 * K2 raw != INT32_MIN), sat_counts >= 0 and overload_hold_ms <= SC_OVERLOAD_HOLD_MAX_MS.
 * Returns SC_OK or SC_ERR_FIELD. */
sc_status_t sc_cal_validate(const sc_cal_t *cal);

/* Serialise as version 2 (SC_IMAGE_SIZE bytes; docs/image.md). buf must hold SC_IMAGE_SIZE
 * bytes (else SC_ERR_BUF); *len receives the size. Refuses (SC_ERR_FIELD) a set that would not
 * pass sc_cal_validate. */
sc_status_t sc_image_encode(const sc_cal_t *cal, uint8_t *buf, size_t cap, size_t *len);

/* Parse and validate an image of exactly `len` bytes, version 1 (304 bytes: the new terms
 * decode as 0, saturation detection off, no overload hold) or 2 (400 bytes). Checks, in this
 * order: length of the header (SC_ERR_LENGTH), magic (SC_ERR_MAGIC), version (SC_ERR_VERSION),
 * encoded length equal to len and to the version's size (SC_ERR_LENGTH), CRC (SC_ERR_CRC),
 * fields (SC_ERR_FIELD). Never reads outside buf[0..len). *cal is written only on SC_OK. */
sc_status_t sc_image_decode(const uint8_t *buf, size_t len, sc_cal_t *cal);

/* The format version of a buffer that starts like an image (magic checked), else 0. For
 * reports (`strapcal image decode`); sc_image_decode is the check. */
unsigned sc_image_version(const uint8_t *buf, size_t len);

/* Quantise a double parameter set to the firmware formats (round to nearest; the overload
 * hold to whole milliseconds). Any field out of its format's range, or not finite, is an error
 * (SC_ERR_RANGE / SC_ERR_NOT_FINITE; a negative sat_counts or a hold outside
 * 0..SC_OVERLOAD_HOLD_MAX_MS is SC_ERR_RANGE) and *cal is left untouched; a set that fails
 * sc_cal_validate gives SC_ERR_FIELD. The field bias is not part of sc_cal_t (see
 * sc_field_bias_quantise). */
sc_status_t sc_cal_from_params(const sc_params_t *p, sc_cal_t *cal);

/* The exact double value of a fixed-point set. field_bias_rad_s is set to zero. */
void sc_cal_to_params(const sc_cal_t *cal, sc_params_t *p);

/* The field bias in its output format, Q10.22 rad/s. */
sc_status_t sc_field_bias_quantise(const double bias_rad_s[SC_AXES], sc_q10_22_t out[SC_AXES]);

/* Which triad of a parameter set a per-triad helper means. */
typedef enum { SC_TRIAD_ACC = 0, SC_TRIAD_GYR = 1 } sc_triad_t;

/* The quantisation step of each double field, for tests and reports: the LSB of the stored
 * format in the field's own unit (c_k: LSB / 128^k; s_k likewise; weight in unit per count). */
double sc_cal_lsb_bias(sc_triad_t triad, int k);
double sc_cal_lsb_scale_tc(int k);
double sc_cal_lsb_weight(sc_triad_t triad);
double sc_cal_lsb_m(void);
double sc_cal_lsb_g_sens(void);
double sc_cal_lsb_k2(void);
double sc_cal_lsb_g_sens2(void);
double sc_cal_lsb_temp(void);

/* Internal-chain LSB of each triad in its unit: 2^-22 m/s^2, 2^-24 rad/s. */
#define SC_ACC_INT_FRAC SC_Q10_22_FRAC
#define SC_GYR_INT_FRAC SC_Q8_24_FRAC

#ifdef __cplusplus
}
#endif

#endif /* SC_IMAGE_H */
