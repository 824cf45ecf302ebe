/* strapcal — fixed-point formats of the model, shared by firmware and host.
 *
 * Notation: Qm.n is a two's-complement integer of width m + n whose value is raw * 2^-n;
 * m counts the sign bit. "Qm5.37" means m = -5 (the value is smaller than 2^-6 in magnitude).
 * Every type below is an int32_t; the type name carries the format, the field name the unit.
 *
 * Internal and output LSBs (derivations in docs/model.md):
 *   acceleration, inside the chain  Q10.22 m/s^2  LSB 2.38e-7 m/s^2 (0.024 ug), +-512 m/s^2
 *   acceleration, output            Q12.20 m/s^2  LSB 9.54e-7 m/s^2 (0.097 ug), +-2048 m/s^2
 *   angular rate, inside the chain  Q8.24 rad/s   LSB 5.96e-8 rad/s (0.012 deg/h), +-128 rad/s
 *   angular rate, output            Q10.22 rad/s  LSB 2.38e-7 rad/s (0.049 deg/h), +-512 rad/s
 * The chain keeps two guard bits over the output so that the roundings inside it stay below
 * one output LSB in total. A good MEMS accelerometer has ~20 ug/sqrt(Hz) of white noise and
 * ~10 ug of bias instability, a good MEMS gyro ~0.003 deg/s/sqrt(Hz) and ~1 deg/h: every LSB
 * above is at least 20x below them. The output ranges cover +-208 g and +-29000 deg/s, far
 * beyond the +-32 g / +-4000 deg/s of the fastest parts.
 */
#ifndef SC_FIXED_H
#define SC_FIXED_H

#include <stdint.h>

#include "sc/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Q16.16 degC: temperatures (sample input, T_ref, T_min, T_max). Range +-32768 degC,
 * resolution 1.5e-5 degC: a sensor's own temperature LSB is ~0.004-0.06 degC. */
typedef int32_t sc_q16_16_t;

/* Q10.22 m/s^2: acceleration inside the chain, accelerometer bias coefficients.
 * Also Q10.22 rad/s: the gyro output and the field bias. */
typedef int32_t sc_q10_22_t;

/* Q12.20 m/s^2: accelerometer output. */
typedef int32_t sc_q12_20_t;

/* Q8.24 rad/s: angular rate inside the chain, gyro bias coefficients. */
typedef int32_t sc_q8_24_t;

/* Q3.29, dimensionless: the 3x3 matrices M_a and M_g. Range +-4 covers scale factors 0.5..2
 * with margin and misalignments of +-0.1 rad many times over; resolution 1.9e-9 (0.002 ppm)
 * is far below the ~10 ppm a calibration can resolve. */
typedef int32_t sc_q3_29_t;

/* Q1.31, dimensionless: scale-factor temperature terms, stored normalised to tau = dT/128
 * (s1' = s1*128, s2' = s2*128^2). Range +-1 allows s1 up to +-7800 ppm/degC (MEMS parts are
 * within +-300 ppm/degC); resolution 4.7e-10 is ~1e-6 ppm over the full dT range. */
typedef int32_t sc_q1_31_t;

/* Q17.15 internal-LSB per count: the nominal weight of one raw count (datasheet sensitivity),
 * expressed in internal chain LSBs (2^-22 m/s^2 or 2^-24 rad/s). Range 0..65536 covers a 24-bit
 * +-1 g part (4.9 LSB/count) up to a 16-bit +-32 g or +-4000 deg/s part (40181 / 35723
 * LSB/count); the 3e-5 LSB resolution is absorbed by M, which is fitted against the quantised
 * weight. */
typedef int32_t sc_q17_15_t;

/* Qm5.37 (rad/s)/(m/s^2): gyro g-sensitivity. Range +-0.0156 (rad/s)/(m/s^2) = +-8.8 (deg/s)/g,
 * far beyond the +-0.2 (deg/s)/g of MEMS gyros; resolution 7.3e-12: at 32 g that is 2.3e-9
 * rad/s, 25x below an output LSB. */
typedef int32_t sc_qm5_37_t;

/* Qm9.41 s^2/m (1/(m/s^2)): accelerometer second-order nonlinearity K2 (image version 2).
 * Range +-2^-10 = +-9.8e-4 s^2/m = +-9.6 mg/g^2, ten times the 0.1..1 mg/g^2 of MEMS parts and
 * room for the larger values near full scale; LSB 2^-41 = 4.5e-13 s^2/m: at 32 g (314 m/s^2)
 * one LSB moves K2 u^2 by 4.5e-8 m/s^2, 0.05 output LSB. The format's range keeps the chain's
 * product K2 * u inside (-1/2, 1/2] for every u of the internal range (+-512 m/s^2), so the
 * firmware needs no extra limit for it (comp.c, "K2"). */
typedef int32_t sc_qm9_41_t;

/* Qm16.47 (rad/s)/(m/s^2)^2: quadratic (anisoelastic) gyro g-sensitivity G2 (image version 2).
 * Range +-2^-16 = +-1.5e-5 (rad/s)/(m/s^2)^2 = +-0.084 (deg/s)/g^2, beyond the 1e-4..1e-2
 * (deg/s)/g^2 of MEMS gyros; LSB 2^-47 = 7.1e-15: at 32 g (q = 9.9e4 (m/s^2)^2) one LSB is
 * 7e-10 rad/s, 0.012 internal LSB. A row of G and G2 together is limited by the chain's
 * accumulator (sc/image.h, sc_cal_validate). */
typedef int32_t sc_qm16_47_t;

/* Fractional bit counts, one per format. */
#define SC_Q16_16_FRAC 16
#define SC_Q10_22_FRAC 22
#define SC_Q12_20_FRAC 20
#define SC_Q8_24_FRAC 24
#define SC_Q3_29_FRAC 29
#define SC_Q1_31_FRAC 31
#define SC_Q17_15_FRAC 15
#define SC_QM5_37_FRAC 37
#define SC_QM9_41_FRAC 41
#define SC_QM16_47_FRAC 47

/* Temperature polynomials are evaluated in tau = dT / SC_TAU_SPAN_DEGC, |tau| < 1. */
#define SC_TAU_SPAN_DEGC 128.0

/* Convert a double to a fixed-point value with `frac_bits` fractional bits, rounding to
 * nearest (ties away from zero). Returns SC_ERR_NOT_FINITE for NaN/Inf and SC_ERR_RANGE when
 * the rounded value does not fit int32: never a wrap or a silent clamp. *out is written only
 * on SC_OK. */
sc_status_t sc_fix_from_double(double value, int frac_bits, int32_t *out);

/* The exact value of a fixed-point number as a double. */
double sc_fix_to_double(int32_t raw, int frac_bits);

/* The LSB of a format, 2^-frac_bits. */
double sc_fix_lsb(int frac_bits);

#ifdef __cplusplus
}
#endif

#endif /* SC_FIXED_H */
