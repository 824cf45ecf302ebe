/* strapcal — internal status codes shared by firmware and host.
 *
 * One enum, 0 = OK, negative = error. Protocol codes (UDS NRCs, I2C status bytes) are
 * their own enums with their wire values (see sc/protocol.h) and are never mixed with these.
 */
#ifndef SC_STATUS_H
#define SC_STATUS_H

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
  SC_OK = 0,
  SC_ERR_ARG = -1,         /* null pointer or invalid argument */
  SC_ERR_RANGE = -2,       /* value outside the range of its fixed-point format */
  SC_ERR_NOT_FINITE = -3,  /* NaN or infinity where a number was expected */
  SC_ERR_MAGIC = -4,       /* image: wrong magic number */
  SC_ERR_VERSION = -5,     /* image: unsupported format version */
  SC_ERR_LENGTH = -6,      /* image: buffer length does not match the encoded length */
  SC_ERR_CRC = -7,         /* image or record: CRC-32C mismatch */
  SC_ERR_FIELD = -8,       /* image: a field is outside its allowed range */
  SC_ERR_BUF = -9,         /* output buffer too small */
  SC_ERR_STATE = -10,      /* operation not allowed in the current state */
  SC_ERR_BUSY = -11,       /* resource busy, try again */
  SC_ERR_TIMEOUT = -12,    /* protocol or routine timeout */
  SC_ERR_FLASH = -13,      /* flash program/erase/verify failure */
  SC_ERR_EMPTY = -14,      /* nothing stored / no valid slot */
  SC_ERR_MOTION = -15,     /* in-field routine: sensor not stationary */
  SC_ERR_REJECTED = -16,   /* in-field routine: result failed its acceptance checks */
  SC_ERR_UNSUPPORTED = -17 /* a term this firmware build does not apply (sc/comp.h) */
} sc_status_t;

/* A short, static, human-readable name for a status code (never NULL). */
const char *sc_status_str(sc_status_t st);

#ifdef __cplusplus
}
#endif

#endif /* SC_STATUS_H */
