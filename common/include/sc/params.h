/* strapcal — the parameter set of the error model, in double precision and physical units.
 *
 * The model (docs/model.md), with r the raw triad in counts, w the nominal
 * weight of one count, T the temperature and dT = clamp(T, T_min, T_max) - T_ref:
 *
 *   accelerometer   u_a = w_a*r_a - b_a(dT)         b(dT) = c0 + c1*dT + c2*dT^2 + c3*dT^3
 *                   n_a = u_a - K2 .* u_a.^2         per sensing axis, before M
 *                   v_a = M_a * n_a
 *                   a   = (1 + s1*dT + s2*dT^2) .* v_a
 *   gyroscope       u_g = w_g*r_g - b_g(dT) - G * a - G2 * q(a)
 *                   q(a) = (ax^2, ay^2, az^2, ax*ay, ax*az, ay*az)
 *                   v_g = M_g * u_g
 *                   w   = (1 + s1*dT + s2*dT^2) .* v_g - b_field
 *
 * Multiplying the counts by the nominal weight first keeps every parameter in physical units
 * and M dimensionless (scale near 1): biases in m/s^2 or rad/s, G in (rad/s)/(m/s^2).
 * M_a is lower-triangular by the body-frame convention (x_b along the accelerometer x axis,
 * y_b in its x-y plane); M_g is full. The image stores both as full 3x3 matrices.
 *
 * K2 is the accelerometer's second-order nonlinearity (IEEE Std 1293's K2, the E2 V^2 term of the
 * scalar model) of each sensing axis, in 1/(m/s^2) (1 g/g^2 = 1/9.80665 per m/s^2; a MEMS part's
 * 0.1..1 mg/g^2 is 1e-5..1e-4 s^2/m), applied to that axis's own reading before the
 * misalignment. G2 is the gyro's quadratic (anisoelastic) g-sensitivity, (rad/s)/(m/s^2)^2, on
 * the six products of the compensated specific force.
 *
 * Overload: an input count with |r| >= sat_counts (per triad; 0: no detection) is a saturated
 * input; the firmware flags that sample and the samples of the following overload_hold_s
 * seconds (SC_FLAG_OVERLOAD) and counts them. The reference compensation is stateless and
 * flags only the saturated sample itself (SC_FLAG_INPUT_SATURATED).
 */
#ifndef SC_PARAMS_H
#define SC_PARAMS_H

#include <stdint.h>

#include "sc/status.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SC_AXES 3
#define SC_BIAS_TERMS 4   /* c0..c3 */
#define SC_SCALE_TERMS 2  /* s1, s2 */
#define SC_GSENS2_TERMS 6 /* products ax^2, ay^2, az^2, ax*ay, ax*az, ay*az, in this order */
#define SC_SERIAL_LEN 16  /* ASCII, NUL-padded, not necessarily NUL-terminated */

/* One sensor triad. `unit` is m/s^2 for the accelerometer and rad/s for the gyro. */
typedef struct {
  double lsb_weight;                        /* unit per count (nominal sensitivity) */
  double bias[SC_AXES][SC_BIAS_TERMS];      /* [axis][k]: c_k in unit / degC^k */
  double m[SC_AXES][SC_AXES];               /* dimensionless, row = output axis */
  double scale_tc[SC_AXES][SC_SCALE_TERMS]; /* [axis][0]: s1 in 1/degC, [axis][1]: s2 in 1/degC^2 */
  int32_t sat_counts; /* |raw count| >= this is a saturated input; 0 = no detection */
} sc_triad_params_t;

typedef struct {
  char serial[SC_SERIAL_LEN]; /* sensor serial number, printable ASCII, NUL-padded */
  uint32_t cal_id;            /* calibration id (the fit's UNIX time by convention) */
  double t_ref_degc;          /* reference temperature of the polynomials */
  double t_min_degc;          /* calibrated temperature range */
  double t_max_degc;
  sc_triad_params_t acc;                                     /* unit = m/s^2 */
  sc_triad_params_t gyr;                                     /* unit = rad/s */
  double g_sens_rad_s_per_mps2[SC_AXES][SC_AXES];            /* G, row = gyro axis */
  double acc_k2_s2_per_m[SC_AXES];                           /* K2 per accelerometer sensing axis */
  double g_sens2_rad_s_per_mps2sq[SC_AXES][SC_GSENS2_TERMS]; /* G2, row = gyro axis */
  double overload_hold_s;           /* samples flagged this long after a saturated input */
  double field_bias_rad_s[SC_AXES]; /* in-field bias, output units; not in the image */
} sc_params_t;

/* The identity calibration: unit matrices, zero biases and terms, T range -40..85 degC about
 * 25 degC, the given nominal weights; saturation at the int16 full scale (sat_counts 32767)
 * with an overload hold of SC_OVERLOAD_HOLD_DEFAULT_S. */
#define SC_SAT_COUNTS_DEFAULT 32767
#define SC_OVERLOAD_HOLD_DEFAULT_S 0.1
void sc_params_identity(sc_params_t *p, double acc_lsb_mps2, double gyr_lsb_rad_s);

/* Compensation flags of one sample. */
#define SC_FLAG_TEMP_CLAMPED 0x01u    /* temperature was outside [T_min, T_max] and was clamped */
#define SC_FLAG_SATURATED 0x02u       /* at least one output saturated */
#define SC_FLAG_INPUT_SATURATED 0x04u /* at least one input count at or beyond its sat_counts */
#define SC_FLAG_OVERLOAD 0x08u        /* within overload_hold_s after a saturated input */

/* Double-precision reference of the compensation: the model above, in exactly its order of
 * operations. raw_* are counts, temp_degc the sensor temperature. Outputs in m/s^2 and rad/s;
 * they are NOT saturated (the firmware saturates to its output formats; tests compare).
 * Returns SC_FLAG_TEMP_CLAMPED when the temperature was clamped and SC_FLAG_INPUT_SATURATED when
 * a raw count reached its triad's sat_counts. */
unsigned sc_ref_compensate(const sc_params_t *p, const double raw_acc[SC_AXES],
                           const double raw_gyr[SC_AXES], double temp_degc,
                           double acc_mps2[SC_AXES], double gyr_rad_s[SC_AXES]);

#ifdef __cplusplus
}
#endif

#endif /* SC_PARAMS_H */
