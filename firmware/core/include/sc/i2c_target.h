/* strapcal — I2C target register machine (register map in sc/protocol.h and docs/protocol.md).
 *
 * Transaction-level: the port (an I2C peripheral ISR, or the simulator bus) hands over each
 * complete write transaction [reg][data...] with sc_i2c_write, and serves each read with
 * sc_i2c_read, which returns the bytes of the register last addressed by a write (an SMBus
 * I2C-block read is exactly: write [reg], repeated start, read n bytes). Every transaction
 * carries at most SC_I2C_BLOCK_MAX (32) data bytes.
 *
 * The target uses the same handler table (sc_uds_ops_t) and the same SecurityAccess state
 * (sc_sa_t) as the UDS server, so the image validation, store and unlock rule are those of CAN:
 * writing the window, COMMIT_DID, ROUTINE and RESET need the target unlocked (result 0x33);
 * the unlock lapses after SC_UDS_S3_MS without a transaction, on LOCK, and on re-init.
 * Each write sets STATUS.result to an NRC wire value (0x00 done, 0x78 busy: poll STATUS, the
 * operation finishes from sc_i2c_poll). A refused write changes nothing else.
 * The buffer behind the window holds up to SC_UDS_MAX_MSG bytes (an image is SC_IMAGE_SIZE).
 */
#ifndef SC_I2C_TARGET_H
#define SC_I2C_TARGET_H

#include <stddef.h>
#include <stdint.h>

#include "sc/protocol.h"
#include "sc/status.h"
#include "sc/uds.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SC_I2C_BUF_SIZE SC_UDS_MAX_MSG

typedef struct {
  const sc_uds_ops_t *ops;
  sc_sa_t *sa;
} sc_i2c_config_t;

typedef struct {
  uint32_t writes;
  uint32_t reads;
  uint32_t refused; /* writes whose result was an NRC other than 0x78 */
  uint32_t nacks;   /* transactions rejected at the bus level (bad length) */
} sc_i2c_stats_t;

/* All fields private. */
typedef struct {
  sc_i2c_config_t cfg;
  sc_i2c_stats_t stats;
  uint8_t reg; /* register pointer of the last write */
  uint8_t unlocked;
  uint8_t seed_valid;
  uint8_t seed[SC_UDS_SEED_LEN];
  uint8_t result; /* last result, NRC wire value */
  uint8_t last_cmd;
  uint8_t pending; /* an operation answered 0x78 and is polled */
  uint8_t pending_cmd;
  uint32_t last_activity_ms;
  uint16_t win_offset;
  uint16_t buf_len;   /* bytes loaded by LOAD_DID, or high-water mark of window writes */
  uint8_t buf_secure; /* the buffer holds a DID readable only when unlocked */
  uint8_t result_len;
  uint8_t result_data[SC_I2C_BLOCK_MAX - 1u];
  uint8_t buf[SC_I2C_BUF_SIZE];
} sc_i2c_target_t;

/* Initialise: locked, buffer cleared (0xFF). SC_ERR_ARG when ops (with read_did, write_did,
 * routine, poll_pending, ecu_reset) or sa is missing. */
sc_status_t sc_i2c_init(sc_i2c_target_t *t, const sc_i2c_config_t *cfg, uint32_t now_ms);

/* One write transaction: data[0] is the register, data[1..len) at most 32 bytes. A write of
 * only [reg] sets the register pointer for the following read. SC_ERR_ARG (NACK) when len is 0
 * or more than 33; otherwise SC_OK (ACK) and the outcome is in STATUS.result. */
sc_status_t sc_i2c_write(sc_i2c_target_t *t, const uint8_t *data, size_t len, uint32_t now_ms);

/* One read transaction of len bytes (1..32) from the register last addressed. Returns the
 * number of bytes written to out (len; bytes past a register's end read as 0xFF), 0 when len
 * is 0 or more than 32 (NACK). Reading WIN_DATA advances the window offset. */
size_t sc_i2c_read(sc_i2c_target_t *t, uint8_t *out, size_t len, uint32_t now_ms);

/* Unlock expiry and pending operations. */
void sc_i2c_poll(sc_i2c_target_t *t, uint32_t now_ms);

#ifdef __cplusplus
}
#endif

#endif /* SC_I2C_TARGET_H */
