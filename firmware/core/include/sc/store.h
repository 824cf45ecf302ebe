/* strapcal — the parameter store: a power-cut-safe home for the parameter image and the field
 * bias on NOR flash (sc_flash_t of sc/port.h). No malloc, no OS; all state lives in sc_store_t.
 *
 * Flash layout (details and the argument why no power cut can lose data: docs/store.md).
 * Addresses given to sc_flash_t are offsets from the start of the store's region; sector k
 * starts at k * sector_size. The store needs sector_count >= 4 and uses:
 *   sector 0, 1  image slots A and B (one slot = one sector)
 *   sector 2, 3  field-bias log, two sectors used alternately (append-only, garbage-collected)
 * Further sectors are left alone.
 *
 * Every sector starts with a 16-byte sector header {magic, erase_count, ~erase_count, CRC-32C}
 * programmed right after each erase, so the erase count per sector survives (docs/store.md).
 *
 * Image slot: sector header | slot header {magic, seq, len, CRC-32C of magic..image} | image
 * (len bytes, padded to prog_unit) | commit unit (prog_unit bytes, programmed last, only after
 * the whole slot has been read back and compared). Mount selects, among the slots whose commit
 * unit, CRC and image (sc_image_decode) are valid, the one with the newest sequence number. A
 * write always goes to the slot that is not active, so the active image is never touched.
 *
 * Field log record (40 bytes, prog_unit-aligned): {magic, seq, bias[3], sigma[3], source and
 * SecurityAccess failed-attempt counter, CRC}; the newest valid record over both field sectors
 * is the field bias and the counter (a counter update carries the field bias over unchanged;
 * source NONE: no field bias stored yet). When the current field
 * sector is full, the other one is erased and the new record written there first; the old
 * sector keeps the previous value until then. The image slots are never touched by a field
 * update.
 *
 * Cost: sc_store_t is ~550 bytes (it holds one image buffer). Every flash operation is bounded:
 * one erase, or one program of one prog_unit, or a read of at most one slot. The write API is
 * stepwise (start + step) so that a protocol server can answer responsePending between steps;
 * the blocking wrappers loop over the steps.
 *
 * Counters only grow (corruption counts since mount, erase counts over the device's life).
 */
#ifndef SC_STORE_H
#define SC_STORE_H

#include <stdint.h>

#include "sc/fixed.h"
#include "sc/image.h"
#include "sc/params.h"
#include "sc/port.h"
#include "sc/status.h"
#include "sc/wire.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SC_STORE_SECTORS 4u         /* sectors used: 2 image slots + 2 field-log sectors */
#define SC_STORE_SECTOR_HDR 16u     /* bytes of the sector header at the start of every sector */
#define SC_STORE_SLOT_HDR 16u       /* bytes of the image slot header */
#define SC_STORE_FIELD_RECORD 40u   /* bytes per field-bias record */
#define SC_STORE_MIN_SECTOR 512u    /* smallest sector_size accepted */
#define SC_STORE_ERASE_RATED 10000u /* typical rated erase cycles (status flag `worn`) */

/* One field-bias value as stored. Output units (the b_field of the model, sc/params.h). */
typedef struct {
  sc_q10_22_t bias_rad_s[SC_AXES];  /* Q10.22 rad/s */
  sc_q10_22_t sigma_rad_s[SC_AXES]; /* Q10.22 rad/s, 1-sigma uncertainty, 0 = not known */
  uint8_t source;                   /* sc_field_src_t */
} sc_field_bias_t;

/* The operation a stepwise write is doing. */
typedef enum {
  SC_STORE_OP_NONE = 0,
  SC_STORE_OP_IMAGE = 1, /* image write in progress */
  SC_STORE_OP_FIELD = 2  /* field-bias write in progress */
} sc_store_op_t;

/* Status snapshot (sc_store_status). */
typedef struct {
  int32_t active_slot;       /* 0 or 1; -1 = no valid image */
  uint32_t image_seq;        /* sequence number of the active image (0 if none) */
  int32_t field_sector;      /* 2 or 3: sector holding the newest field record; -1 = none */
  uint32_t field_seq;        /* sequence number of the newest field record (0 if none) */
  uint32_t field_free;       /* records that still fit in the current field sector */
  uint32_t field_per_sector; /* records per field sector */
  uint32_t erase_count[SC_STORE_SECTORS]; /* erases over the device's life (see docs) */
  uint32_t erase_count_lost;    /* sectors whose count had to be estimated (header unreadable) */
  uint32_t corrupt_slot_count;  /* image slots found written but invalid (torn/flipped) */
  uint32_t corrupt_field_count; /* field records found written but invalid */
  uint32_t flash_error_count;   /* program/erase/read failures and read-back mismatches */
  uint32_t image_write_count;   /* image writes completed since mount */
  uint32_t field_write_count;   /* field writes completed since mount */
  uint8_t worn;                 /* 1 when a sector has reached SC_STORE_ERASE_RATED */
  uint8_t op;                   /* sc_store_op_t in progress */
} sc_store_status_t;

/* The store. Treat as opaque; fields are visible only so it can live in static memory. */
typedef struct {
  sc_flash_t flash;
  uint8_t mounted;
  /* image */
  int32_t active_slot;
  uint32_t image_seq;
  uint32_t slot_seq[2]; /* seq of each valid slot (0 = slot invalid) */
  uint8_t slot_valid[2];
  /* field */
  int32_t field_sector;
  uint32_t field_seq;
  uint32_t field_next_off; /* append offset in field_sector; sector_size = full */
  uint8_t field_valid;
  sc_field_bias_t field;
  uint8_t sa_failed; /* SecurityAccess failed-attempt counter of the newest record */
  uint16_t node_cfg; /* DroneCAN node settings of the newest record */
  /* counters */
  uint32_t erase_count[SC_STORE_SECTORS];
  uint8_t erase_count_known[SC_STORE_SECTORS];
  uint32_t erase_count_lost;
  uint32_t corrupt_slot_count;
  uint32_t corrupt_field_count;
  uint32_t flash_error_count;
  uint32_t image_write_count;
  uint32_t field_write_count;
  /* stepwise operation */
  uint8_t op;       /* sc_store_op_t */
  uint32_t step;    /* next step number of the operation */
  uint32_t target;  /* sector being written */
  uint32_t new_seq; /* sequence number being written */
  uint32_t off;     /* offset of the record being written (field) */
  uint8_t gc;       /* field write needs a sector erase first */
  sc_field_bias_t pending_field;
  uint8_t pending_sa_failed;
  uint16_t pending_node_cfg;
  uint8_t buf[SC_STORE_SLOT_HDR + SC_IMAGE_MAX_SIZE + 8u]; /* slot body being written */
  uint32_t buf_len;
} sc_store_t;

/* Mount: check the geometry (sector_size >= SC_STORE_MIN_SECTOR, a multiple of prog_unit,
 * prog_unit 4 or 8, sector_count >= SC_STORE_SECTORS; else SC_ERR_ARG), scan both image slots
 * and both field sectors, select the newest valid image and field record, and count what was
 * found corrupt. Mount never writes to the flash. Returns SC_OK (even when nothing is stored:
 * then reads give SC_ERR_EMPTY) or SC_ERR_FLASH when the flash cannot be read. */
sc_status_t sc_store_mount(sc_store_t *s, const sc_flash_t *flash);

/* Copy the active image into buf (cap >= SC_IMAGE_MAX_SIZE, else SC_ERR_BUF; *len is the
 * stored image's length: a version 1 image stays 304 bytes, version 2 is 400). It is read from the
 * flash again and its slot CRC checked, so the bytes are exactly those written. SC_ERR_EMPTY
 * when no valid image exists; SC_ERR_CRC (counted) when the active slot went bad since mount —
 * the store then falls back to the other slot if that one is valid (call again). */
sc_status_t sc_store_image_read(sc_store_t *s, uint8_t *buf, uint32_t cap, uint32_t *len);

/* Start writing a new image of `len` bytes. The image must pass sc_image_decode (else its
 * error, e.g. SC_ERR_CRC/SC_ERR_LENGTH, and nothing changes). SC_ERR_BUSY while another write
 * is in progress; SC_ERR_STATE when not mounted. The image is copied: buf may be reused. */
sc_status_t sc_store_image_write_start(sc_store_t *s, const uint8_t *image, uint32_t len);

/* Start writing a field bias (appended to the field log; may need one sector erase). */
sc_status_t sc_store_field_write_start(sc_store_t *s, const sc_field_bias_t *bias);

/* Do the next step of the write in progress: exactly one flash erase or one program of one
 * prog_unit, or one read-back verification of what was programmed. *done = 1 when the write
 * has completed (the new data is active), 0 when more steps remain. On an error the write is
 * abandoned, the previous data stays active, and the error is returned (SC_ERR_FLASH for a
 * failed program/erase/verify; counted). SC_ERR_STATE when no write is in progress. */
sc_status_t sc_store_step(sc_store_t *s, int *done);

/* Number of steps a write started now takes in total (for progress reporting), 0 if idle. */
uint32_t sc_store_steps_total(const sc_store_t *s);

/* Blocking forms: start + sc_store_step until done. */
sc_status_t sc_store_image_write(sc_store_t *s, const uint8_t *image, uint32_t len);
sc_status_t sc_store_field_write(sc_store_t *s, const sc_field_bias_t *bias);

/* Store the SecurityAccess failed-attempt counter (sc/uds.h, power-up delay): a new field-log
 * record carrying the current field bias unchanged. Stepwise like a field write. */
sc_status_t sc_store_sa_write_start(sc_store_t *s, uint8_t sa_failed);
sc_status_t sc_store_sa_write(sc_store_t *s, uint8_t sa_failed);
/* The stored counter (0 when nothing was ever stored). */
uint8_t sc_store_sa_failed(const sc_store_t *s);

/* The DroneCAN node settings (16 bits, sc/device.h: SC_DEV_DCAN_CFG_*), in the same log record
 * as the field bias and the counter, which it carries over; 0 when never stored. Stepwise like a
 * field write. */
sc_status_t sc_store_node_write_start(sc_store_t *s, uint16_t node_cfg);
uint16_t sc_store_node_cfg(const sc_store_t *s);

/* The stored field bias; SC_ERR_EMPTY when none was ever stored (the caller uses zero). */
sc_status_t sc_store_field_read(const sc_store_t *s, sc_field_bias_t *out);

/* Status and counters. */
void sc_store_status(const sc_store_t *s, sc_store_status_t *st);

#ifdef __cplusplus
}
#endif

#endif /* SC_STORE_H */
