/* strapcal — in-field gyro-bias routines: zero-rate (one stationary window) and reversal (two
 * stationary poses 180 deg apart about the vertical, or four poses 90 deg apart).
 *
 * Plain core functions fed with compensated samples (sc_comp_sample_t of sc/comp.h: acc Q12.20
 * m/s^2, gyro Q10.22 rad/s) at a configured sample rate. Integer arithmetic only (no FPU
 * assumed), no malloc, no OS. The caller (e.g. the UDS RoutineControl server) feeds every
 * sample, polls the state, and on SC_FIELD_DONE stores the result with sc_field_commit; a
 * rejected or aborted routine stores nothing. Derivations of every gate: docs/field.md.
 *
 * Model. At rest the compensated rate is w = b + W_e + n, with b the residual (field) bias,
 * W_e the Earth rate (15.041 deg/h: vertical part W_e*sin(lat) along "up", horizontal part
 * W_e*cos(lat) along north, unknown without a heading) and n the sensor noise (white density N,
 * bias instability B). "up" is the direction of the mean specific force. Zero-rate returns
 * mean(w) - W_e*sin(lat)*up, which still contains the horizontal Earth rate (up to 10.6 deg/h at
 * 45 deg latitude). The reversal averages poses whose horizontal Earth rate has opposite signs in
 * the body frame, so it cancels; it also reports the horizontal Earth rate it saw.
 *
 * Gates (all derived from the noise model and the window length; z = gate_sigmas):
 *   per sample   |x - ref| <= z * sqrt(2) * sigma_sample          (spikes, bumps)
 *   per block    s^2 <= sigma^2 * (1 + z*sqrt(2/(n-1)))             (chi-square, n = block)
 *   per window   the same chi-square gate with n = window length
 *   mean rate    |mean(w) - W_e,vertical| <= gyr_bias_plausible + W_e,horizontal + z*sigma_mean
 *                (a constant slow turn does not show in any variance)
 *   tilt         angle between the mean specific force of the first and last quarter
 *                <= z * (its noise) + 2*B_acc/g  (a slow turn about a horizontal axis)
 *   gravity      | |mean acc| - g | <= gravity_tol
 * with sigma_sample^2 = N^2 * fs + vibration^2 (per axis).
 *
 * Fixed-point units of the results: rates Q10.22 rad/s, specific force Q12.20 m/s^2, unit
 * vectors and angles Q3.29 (dimensionless / rad).
 */
#ifndef SC_FIELD_H
#define SC_FIELD_H

#include <stdint.h>

#include "sc/comp.h"
#include "sc/fixed.h"
#include "sc/geo.h"
#include "sc/params.h"
#include "sc/status.h"
#include "sc/store.h"
#include "sc/wire.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Earth rotation rate (WGS-84), rad/s: SC_EARTH_RATE_RAD_S of sc/geo.h (defined once). */

/* Configuration. sc_field_config_default fills a consistent set for a good MEMS IMU. */
typedef struct {
  uint32_t sample_rate_hz; /* 1..8000 */
  uint32_t window_samples; /* samples per stationary window (>= 4 blocks) */
  uint32_t block_samples;  /* gate block length (>= 16); window_samples must be a multiple */
  /* Noise model per axis (from the sensor's Allan deviation). */
  sc_q8_24_t gyr_density_rad_s;          /* white rate noise density, (rad/s)/sqrt(Hz) */
  sc_q8_24_t gyr_bias_instability_rad_s; /* bias instability B, rad/s */
  sc_q10_22_t acc_density_mps2;          /* white noise density, (m/s^2)/sqrt(Hz) */
  sc_q10_22_t acc_bias_instability_mps2; /* B, m/s^2 */
  /* Vibration allowed at rest (rms per axis, added to the white noise per sample). */
  sc_q8_24_t gyr_vibration_rad_s;
  sc_q10_22_t acc_vibration_mps2;
  /* Largest residual bias that is plausible after the factory calibration (mean-rate gate). */
  sc_q10_22_t gyr_bias_plausible_rad_s;
  sc_q12_20_t gravity_mps2;     /* local gravity magnitude */
  sc_q12_20_t gravity_tol_mps2; /* allowed | |acc| - g | */
  sc_q3_29_t latitude_rad;      /* geodetic latitude, -pi/2..pi/2 */
  uint32_t gate_sigmas;         /* z of the gates above (1..20), e.g. 6 */
  /* Reversal. */
  uint32_t rev_positions;              /* 2 (180 deg) or 4 (90 deg steps) */
  sc_q3_29_t rev_angle_tol_rad;        /* allowed |measured rotation - nominal| */
  sc_q3_29_t rev_tilt_tol_rad;         /* allowed change of the gravity direction between poses */
  uint32_t rev_rotate_timeout_samples; /* max samples from a pose to rest in the next one */
  uint32_t rev_settle_blocks;          /* stationary blocks required before the next window */
} sc_field_config_t;

/* Defaults for a good MEMS IMU (0.003 deg/s/sqrt(Hz), 1 deg/h; 20 ug/sqrt(Hz), 10 ug),
 * window 30 s, 1 s blocks, z = 6, latitude 0 (set it!), tolerances 10 deg / 1 deg, 2 positions.
 * Values as documented in docs/field.md. rate_hz 1..8000. */
void sc_field_config_default(sc_field_config_t *cfg, uint32_t rate_hz);

/* SC_OK or SC_ERR_ARG (which field is wrong is not reported: see docs/field.md for ranges). */
sc_status_t sc_field_config_check(const sc_field_config_t *cfg);

/* Result. Valid when the state is SC_FIELD_DONE (and, for information, REJECTED). */
typedef struct {
  sc_q10_22_t bias_rad_s[SC_AXES];             /* the field bias (b_field), body axes */
  sc_q10_22_t sigma_rad_s[SC_AXES];            /* 1-sigma of the bias estimate */
  sc_q10_22_t residual_sigma_rad_s[SC_AXES];   /* sample std of the rate about its mean (pose 1) */
  sc_q12_20_t residual_sigma_mps2[SC_AXES];    /* sample std of the acc about its mean (pose 1) */
  sc_q10_22_t earth_vertical_rad_s[SC_AXES];   /* vertical Earth rate subtracted (pose 1 frame) */
  sc_q10_22_t earth_horizontal_rad_s[SC_AXES]; /* reversal: horizontal Earth rate seen in pose 1;
                                                  zero-rate: 0 (it stays in the bias) */
  sc_q10_22_t earth_horizontal_sigma_rad_s;    /* 1-sigma per axis of the above */
  sc_q3_29_t up[SC_AXES];                      /* unit vector of the mean specific force */
  sc_q3_29_t rotation_rad[3]; /* reversal: measured rotation about up for each step */
  uint32_t sample_count;      /* samples averaged (all poses) */
  uint32_t positions;         /* 1 (zero-rate), 2 or 4 */
  uint8_t source;             /* sc_field_src_t */
  uint8_t reason;             /* sc_field_reason_t */
} sc_field_result_t;

/* Routine state. Treat as opaque (visible so it can live in static memory, ~1 KB). */
typedef struct {
  sc_field_config_t cfg;
  uint8_t state;  /* sc_field_state_t */
  uint8_t reason; /* sc_field_reason_t */
  uint8_t source; /* sc_field_src_t */
  uint32_t pose;  /* 0-based pose being measured / rotated to */
  uint32_t positions;
  /* derived gates (computed at start, integer) */
  int64_t g_var_sample[2]; /* per-sample variance, [0] gyro Q10.22^2, [1] acc Q12.20^2 */
  int64_t g_spike[2];      /* per-sample deviation gate, LSB */
  int64_t g_var_block[2];  /* block variance gate, LSB^2 */
  int64_t g_var_window[2]; /* window variance gate, LSB^2 */
  int64_t earth_v_q40;     /* W_e*sin(lat), rad/s in Q?.40 */
  int64_t earth_h_q40;     /* W_e*cos(lat), rad/s in Q?.40 */
  /* window accumulators (deviations from ref) */
  int32_t ref[2][SC_AXES];
  int64_t sum[2][SC_AXES];
  int64_t sum2[2][SC_AXES];
  int64_t bsum[2][SC_AXES];
  int64_t bsum2[2][SC_AXES];
  int32_t bref[2][SC_AXES]; /* reference of the spike gate: previous block mean */
  uint8_t bref_valid;
  int64_t q_first[SC_AXES]; /* acc sum over the first quarter */
  int64_t q_last[SC_AXES];  /* acc sum over the last quarter */
  uint32_t n;               /* samples in the current window */
  uint32_t nb;              /* samples in the current block */
  /* rotation */
  uint32_t rot_samples;
  uint32_t settle;
  int64_t angle_sum_q30; /* sum over samples of the rate about up, rad/s * 2^30 (/fs = angle) */
  int32_t rot_sign;
  int64_t rot_bsum[SC_AXES]; /* block sum of the rate minus the previous pose's mean, LSB */
  int64_t g_rest_mean;       /* rest gate on that block mean, LSB */
  /* per pose results */
  int64_t pose_mean_q30[4][SC_AXES];   /* mean rate, rad/s * 2^30 */
  int32_t pose_mean_rad_s[4][SC_AXES]; /* the same, Q10.22 */
  int32_t pose_acc_mps2[4][SC_AXES];   /* Q12.20 mean specific force */
  int64_t pose_sigma_q8[4][SC_AXES];   /* 1-sigma of the pose mean, output LSB * 2^8 */
  int32_t pose_up[4][SC_AXES];         /* Q3.29 unit vector of the mean specific force */
  int64_t res_mean_q30[SC_AXES];
  sc_field_result_t res;
} sc_field_t;

/* Start a zero-rate (one window) or a reversal (cfg->rev_positions windows). SC_ERR_ARG for a
 * bad configuration (f unchanged). Any routine running in f is replaced. */
sc_status_t sc_field_start_zero_rate(sc_field_t *f, const sc_field_config_t *cfg);
sc_status_t sc_field_start_reversal(sc_field_t *f, const sc_field_config_t *cfg);

/* Feed one compensated sample; returns the state after it. Samples fed in DONE, REJECTED,
 * ABORTED or IDLE are ignored. Cost: a few dozen 64-bit multiply-adds; at each block end one
 * division per axis; at a window end one integer square root per axis. */
sc_field_state_t sc_field_feed(sc_field_t *f, const sc_comp_sample_t *s);

/* Stop the routine (SC_FIELD_ABORTED, reason SC_FIELD_R_CALLER) unless it already finished. */
void sc_field_abort(sc_field_t *f);

sc_field_state_t sc_field_state(const sc_field_t *f);
sc_field_reason_t sc_field_reason(const sc_field_t *f);

/* Progress 0..100 % of the samples the routine needs at least (rotation time not counted). */
uint32_t sc_field_progress_pct(const sc_field_t *f);

/* The result: SC_OK when DONE; SC_ERR_MOTION (aborted for motion/saturation/tilt/gravity),
 * SC_ERR_REJECTED (rotation checks failed), SC_ERR_TIMEOUT, SC_ERR_STATE (still running, idle,
 * or aborted by the caller). *out is filled whenever a window was completed, else zeroed. */
sc_status_t sc_field_result(const sc_field_t *f, sc_field_result_t *out);

/* Store an accepted result in the store's field-bias log (blocking sc_store_field_write; the
 * stored sigma also contains the bias instability: docs/field.md). SC_ERR_STATE unless DONE;
 * nothing is written then. */
sc_status_t sc_field_commit(const sc_field_t *f, sc_store_t *store);

/* The stored-form field bias of a DONE result (what sc_field_commit writes). */
sc_status_t sc_field_to_bias(const sc_field_t *f, sc_field_bias_t *out);

#ifdef __cplusplus
}
#endif

#endif /* SC_FIELD_H */
