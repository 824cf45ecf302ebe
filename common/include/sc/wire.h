/* strapcal — every record the device puts on the wire, defined once: the status DID FD01, the
 * field-bias DID FD02, the stream configuration DID FD03, the routine start options and status
 * record, the sample stream frames, and the names of the NRCs. Each record has one encoder (used by
 * the device) and one decoder (used by the host, and by the tests for the device's bytes); both
 * sides compile this file. Layouts, byte by byte: docs/protocol.md. All multi-byte fields are
 * little-endian.
 *
 * Decoders never read outside buf[0..len) and write *out only on SC_OK; a record of the wrong
 * length or version is SC_ERR_LENGTH / SC_ERR_VERSION. Encoders need cap >= the record's length
 * (else SC_ERR_BUF) and set *len.
 */
#ifndef SC_WIRE_H
#define SC_WIRE_H

#include <stddef.h>
#include <stdint.h>

#include "sc/fixed.h"
#include "sc/params.h"
#include "sc/protocol.h"
#include "sc/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- NRC names ------------------------------------------------------------------------ */

/* The ISO 14229-1 annex A name of an NRC ("securityAccessDenied"), "positiveResponse" for 0,
 * "unknownNRC" for other values. Never NULL. */
const char *sc_nrc_name(uint8_t nrc);

/* ---- field routines: states, reasons, sources ---------------------------------------- */

/* The in-field gyro-bias routines' state (status record routine_state, routine status
 * record), why one was aborted or rejected (routine_reason), and where a field bias came from
 * (field_source, the stored field record). docs/field.md. */
typedef enum {
  SC_FIELD_IDLE = 0,
  SC_FIELD_MEASURE = 1,  /* stationary window running (pose f->pose) */
  SC_FIELD_ROTATE = 2,   /* reversal: waiting for the rotation to the next pose and rest */
  SC_FIELD_DONE = 3,     /* accepted: result available, may be committed */
  SC_FIELD_REJECTED = 4, /* finished but failed an acceptance check (reason) */
  SC_FIELD_ABORTED = 5   /* stopped early: motion, saturation, timeout or caller (reason) */
} sc_field_state_t;

/* Why a routine was aborted or rejected. */
typedef enum {
  SC_FIELD_OK = 0,
  SC_FIELD_R_GYR_SPIKE = 1, /* a rate sample beyond the per-sample gate (motion, shock) */
  SC_FIELD_R_ACC_SPIKE = 2, /* an acc sample beyond the per-sample gate (bump) */
  SC_FIELD_R_GYR_NOISE = 3, /* block or window rate variance beyond its gate */
  SC_FIELD_R_ACC_NOISE = 4, /* block or window acc variance beyond its gate (vibration) */
  SC_FIELD_R_MEAN_RATE = 5, /* mean rate beyond the plausible bias (slow steady turn) */
  SC_FIELD_R_TILT = 6,      /* gravity direction changed during the window */
  SC_FIELD_R_GRAVITY = 7,   /* |acc| not local gravity (accelerating or bad calibration) */
  SC_FIELD_R_SATURATED = 8, /* a sample was flagged saturated */
  SC_FIELD_R_ROT_ANGLE = 9, /* reversal: rotation not the nominal 180 (90) deg */
  SC_FIELD_R_ROT_TILT = 10, /* reversal: next pose not a rotation about the vertical */
  SC_FIELD_R_TIMEOUT = 11,  /* reversal: no rest in the next pose in time */
  SC_FIELD_R_CALLER = 12    /* sc_field_abort */
} sc_field_reason_t;

/* Where a field bias came from (stored with it). */
typedef enum {
  SC_FIELD_SRC_NONE = 0,
  SC_FIELD_SRC_ZERO_RATE = 1, /* single-position zero-rate (contains horizontal Earth rate) */
  SC_FIELD_SRC_REVERSAL2 = 2, /* two-position reversal */
  SC_FIELD_SRC_REVERSAL4 = 3, /* four-position reversal */
  SC_FIELD_SRC_EXTERNAL = 4   /* written by a tester (e.g. a DID write), not measured */
} sc_field_src_t;

/* A sentence for a reason ("ok" for SC_FIELD_OK, "unknown reason" otherwise). Never NULL. */
const char *sc_field_reason_str(sc_field_reason_t r);

/* ---- status DID FD01 ------------------------------------------------------------------ */

#define SC_DEVICE_STATUS_VERSION 3u
#define SC_DEVICE_STATUS_LEN 72u
#define SC_DEVICE_STATUS_V1_LEN 56u /* version 1 (older firmware): decoded too */
#define SC_DEVICE_STATUS_V2_LEN 64u /* version 2 (older firmware): decoded too */
/* flags (byte 1) */
#define SC_DEVICE_ST_IMAGE_VALID 0x01u /* a calibration is active in the compensation */
#define SC_DEVICE_ST_FIELD_STORED 0x02u
#define SC_DEVICE_ST_WORN 0x04u
#define SC_DEVICE_ST_WRITING 0x08u
#define SC_DEVICE_ST_ROUTINE 0x10u
#define SC_DEVICE_ST_MOVING 0x20u
#define SC_DEVICE_ST_UNLOCKED 0x40u
#define SC_DEVICE_ST_LOCKOUT 0x80u
/* flags2 (byte 56, version 2) */
#define SC_DEVICE_ST2_STORED_IN_USE 0x01u /* the store's active image is the one compensating */
#define SC_DEVICE_ST2_SA_DELAY 0x02u      /* SecurityAccess delay running (lock-out/power-up) */

typedef struct {
  uint8_t version;
  uint8_t flags;       /* SC_DEVICE_ST_* */
  uint8_t active_slot; /* 0, 1; 0xFF = no valid image */
  uint8_t session;
  uint32_t image_seq, cal_id, field_seq, samples, saturations, temp_clamps, corrupt_slots,
      corrupt_field, flash_errors, image_writes, resets, max_erase;
  uint8_t field_source, routine_state, routine_reason, stream_mode;
  /* version 2 (zero when decoding version 1) */
  uint8_t flags2;           /* SC_DEVICE_ST2_* */
  uint8_t sa_failed;        /* failed SecurityAccess keys in a row (persistent) */
  uint16_t stream_epoch;    /* incremented at every (re)start of the sample stream */
  uint32_t install_refused; /* stored images the compensation refused since power-on */
  /* version 3 (zero when decoding versions 1 and 2) */
  uint32_t input_saturations; /* samples with a saturated input (count >= sat_counts) */
  uint32_t overloads;         /* samples flagged overload (saturated, or within the hold) */
} sc_status_record_t;

sc_status_t sc_status_record_encode(const sc_status_record_t *r, uint8_t *buf, size_t cap,
                                    size_t *len);
sc_status_t sc_status_record_decode(const uint8_t *buf, size_t len, sc_status_record_t *out);

/* ---- field-bias DID FD02: 3 x int32 Q10.22 rad/s ----------------------------------------- */

#define SC_FIELD_BIAS_RECORD_LEN 12u
sc_status_t sc_field_bias_record_encode(const sc_q10_22_t bias_rad_s[SC_AXES], uint8_t *buf,
                                        size_t cap, size_t *len);
sc_status_t sc_field_bias_record_decode(const uint8_t *buf, size_t len,
                                        sc_q10_22_t bias_rad_s[SC_AXES]);

/* ---- stream configuration DID FD03 ---------------------------------------------------------
 * read: [mode u8][rate_hz u16][base id u16]; write: [mode u8] (unlocked session). rate_hz is
 * the rate at which sets are produced by the device's sample clock. */
#define SC_STREAM_CONFIG_LEN 5u
#define SC_STREAM_OFF 0u
#define SC_STREAM_RAW 1u  /* raw counts */
#define SC_STREAM_COMP 2u /* compensated: acc Q12.20 m/s^2, gyro Q10.22 rad/s */
#define SC_STREAM_BOTH 3u /* per sample the raw set, then the compensated set (same sequence) */
typedef struct {
  uint8_t mode; /* SC_STREAM_* */
  uint16_t rate_hz;
  uint16_t base_id;
} sc_stream_config_t;
sc_status_t sc_stream_config_encode(const sc_stream_config_t *c, uint8_t *buf, size_t cap,
                                    size_t *len);
sc_status_t sc_stream_config_decode(const uint8_t *buf, size_t len, sc_stream_config_t *out);

/* ---- routine records -------------------------------------------------------------------- */

/* Status record (start/stop/results of 0x0201 and 0x0202), 30 bytes so that it also fits the
 * I2C RESULT register:
 *   0 state (sc_field_state_t)  1 reason (sc_field_reason_t)  2 pose (0-based)
 *   3 progress %  4 committed (1 = stored and active)  5 positions
 *   6 bias[3] int32 Q10.22 rad/s   18 sigma[3] int32 Q10.22 rad/s */
#define SC_ROUTINE_RECORD_LEN 30u
typedef struct {
  uint8_t state, reason, pose, progress_pct, committed, positions;
  sc_q10_22_t bias_rad_s[SC_AXES];
  sc_q10_22_t sigma_rad_s[SC_AXES];
} sc_routine_record_t;
sc_status_t sc_routine_record_encode(const sc_routine_record_t *r, uint8_t *buf, size_t cap,
                                     size_t *len);
sc_status_t sc_routine_record_decode(const uint8_t *buf, size_t len, sc_routine_record_t *out);

/* Start option records: zero-rate [lat int32, micro-degrees][duration u16, s]; reversal the
 * same plus [positions u8: 2 or 4]. The decoder checks only the layout (length); the device
 * judges the values (0x31). */
#define SC_ROUTINE_ZERO_OPT_LEN 6u
#define SC_ROUTINE_REV_OPT_LEN 7u
typedef struct {
  int32_t lat_udeg;
  uint16_t duration_s;
  uint8_t positions; /* reversal only; 1 for the zero-rate routine */
} sc_routine_opt_t;
sc_status_t sc_routine_opt_encode(const sc_routine_opt_t *o, int reversal, uint8_t *buf, size_t cap,
                                  size_t *len);
sc_status_t sc_routine_opt_decode(const uint8_t *buf, size_t len, int reversal,
                                  sc_routine_opt_t *out);

/* ---- sample stream ---------------------------------------------------------------------------
 * One set = SC_STREAM_FRAMES classic CAN frames of 8 bytes at base+0..base+3: frames 0..2 carry
 * v[2k], v[2k+1] (int32 each); frame 3 [temp int32 Q16.16 degC][seq u16][flags u8][kind u8]. */
#define SC_STREAM_FRAMES 4u
#define SC_STREAM_KIND_RAW 0x01u
#define SC_STREAM_KIND_COMP 0x02u
/* Stream flags (frame 3, byte 6): SC_FLAG_TEMP_CLAMPED, SC_FLAG_SATURATED of the sample plus */
#define SC_STREAM_FLAG_UNCALIBRATED 0x80u /* no valid image: compensated values are zero */
#define SC_STREAM_FLAG_ROUTINE 0x40u      /* an in-field routine is running */
/* Set on the first SC_STREAM_RESTART_SETS sample sets after the stream (re)started (power-on,
 * ECUReset, a new image installed): the sequence restarted at 0, so a gap in seq is not a
 * wrap. With the epoch below a receiver tells a restart from lost frames. */
#define SC_STREAM_FLAG_RESTART 0x20u
/* The sample is a saturated input or lies within the overload hold after one (SC_FLAG_OVERLOAD;
 * SC_FLAG_INPUT_SATURATED and SC_FLAG_OVERLOAD themselves are 0x04/0x08, the epoch's bits here,
 * so the stream carries the overload as this bit: a saturated sample is always flagged with it). */
#define SC_STREAM_FLAG_OVERLOAD 0x10u
#define SC_STREAM_RESTART_SETS 16u
/* Bits 2..3: the stream epoch modulo 4 (sc_status_record_t.stream_epoch & 3). */
#define SC_STREAM_EPOCH_SHIFT 2u
#define SC_STREAM_EPOCH_MASK 0x0Cu

typedef struct {
  int32_t v[6];          /* acc x,y,z then gyro x,y,z: counts, or Q12.20 m/s^2 / Q10.22 rad/s */
  sc_q16_16_t temp_degc; /* Q16.16 */
  uint16_t seq;
  uint8_t flags; /* SC_FLAG_* | SC_STREAM_FLAG_* | epoch */
  uint8_t kind;  /* SC_STREAM_KIND_* */
} sc_stream_set_t;

void sc_stream_set_encode(const sc_stream_set_t *s, uint8_t data[SC_STREAM_FRAMES][8]);
/* Decode the four frames' data; SC_ERR_FIELD for an unknown kind. */
sc_status_t sc_stream_set_decode(const uint8_t data[SC_STREAM_FRAMES][8], sc_stream_set_t *out);

#ifdef __cplusplus
}
#endif

#endif /* SC_WIRE_H */
