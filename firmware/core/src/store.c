/* strapcal — power-cut-safe parameter store on NOR flash (API and layout: sc/store.h; the
 * argument why every power cut leaves the old or the new data active: docs/store.md).
 *
 * Invariants the write order keeps:
 *  - The active image slot is never erased or programmed; a write goes to the other slot.
 *  - A slot becomes valid only when its commit unit is programmed, and that is done last,
 *    after the whole slot body has been read back and compared with the RAM copy. A partially
 *    programmed (torn) unit only clears a subset of the bits it should clear, so it can never
 *    equal its target value: a torn commit unit, CRC word or header is always detected.
 *  - A field record is valid only with a matching CRC in its last word, programmed last; the
 *    previous record (or, after a garbage collection, the other sector) stays intact until the
 *    new one is complete.
 *  - Mount only reads.
 * All multi-byte fields are little-endian (sc/le.h).
 */
#include "sc/store.h"

#include <stddef.h>

#include "sc/crc32c.h"
#include "sc/le.h"

#define SECT_MAGIC 0x54434553u   /* "SECT" */
#define SLOT_MAGIC 0x544F4C53u   /* "SLOT" */
#define COMMIT_MAGIC 0x544D4F43u /* "COMT", xor the slot CRC */
#define FIELD_MAGIC 0x41494246u  /* "FBIA" */

#define SLOT_A 0u
#define FIELD_0 2u

/* ---------------------------------------------------------------- small helpers */

static int sc_seq_newer(uint32_t a, uint32_t b) {
  /* Serial-number arithmetic (RFC 1982 style): a is newer than b when a - b is in 1..2^31-1. */
  return (uint32_t)(a - b - 1u) < 0x7FFFFFFFu;
}

static uint32_t sc_sect_addr(const sc_store_t *s, uint32_t sector) {
  return sector * s->flash.sector_size;
}

static void sc_fill_ff(uint8_t *p, uint32_t n) {
  uint32_t i;
  for (i = 0; i < n; ++i) p[i] = 0xFFu;
}

static int sc_all_ff(const uint8_t *p, uint32_t n) {
  uint32_t i;
  for (i = 0; i < n; ++i)
    if (p[i] != 0xFFu) return 0;
  return 1;
}

static uint32_t sc_pad_up(uint32_t n, uint32_t unit) { return (n + unit - 1u) / unit * unit; }

static uint32_t sc_commit_word(uint32_t crc) {
  uint32_t w = COMMIT_MAGIC ^ crc;
  /* The erased value must never be a valid commit. */
  return (w == 0xFFFFFFFFu) ? 0u : w;
}

static sc_status_t sc_fl_read(sc_store_t *s, uint32_t addr, uint8_t *buf, uint32_t len) {
  sc_status_t st = s->flash.read(s->flash.ctx, addr, buf, len);
  if (st != SC_OK) {
    ++s->flash_error_count;
    return SC_ERR_FLASH;
  }
  return SC_OK;
}

static void sc_sect_header(uint32_t erase_count, uint8_t out[SC_STORE_SECTOR_HDR]) {
  sc_le_put32(out + 0, SECT_MAGIC);
  sc_le_put32(out + 4, erase_count);
  sc_le_put32(out + 8, ~erase_count);
  sc_le_put32(out + 12, sc_crc32c(out, 12));
}

/* The field record in its byte form. */
/* Word 32 ("meta"): byte 0 the source, byte 1 the SecurityAccess failed-attempt counter
 * (sc/uds.h, power-up delay), bytes 2-3 the DroneCAN node settings (sc_store_node_cfg; 0 = never
 * set). Records written before the counter existed have byte 1 = 0: no failed attempt. */
static void sc_field_encode(const sc_field_bias_t *b, uint8_t sa_failed, uint16_t node_cfg,
                            uint32_t seq, uint8_t out[SC_STORE_FIELD_RECORD]) {
  uint32_t i;
  sc_le_put32(out + 0, FIELD_MAGIC);
  sc_le_put32(out + 4, seq);
  for (i = 0; i < SC_AXES; ++i) {
    sc_le_put32(out + 8 + 4 * i, sc_i32_to_u32(b->bias_rad_s[i]));
    sc_le_put32(out + 20 + 4 * i, sc_i32_to_u32(b->sigma_rad_s[i]));
  }
  sc_le_put32(out + 32,
              (uint32_t)b->source | ((uint32_t)sa_failed << 8) | ((uint32_t)node_cfg << 16));
  sc_le_put32(out + 36, sc_crc32c(out, 36));
}

static int sc_field_decode(const uint8_t in[SC_STORE_FIELD_RECORD], sc_field_bias_t *b,
                           uint8_t *sa_failed, uint16_t *node_cfg, uint32_t *seq) {
  uint32_t i, meta;
  if (sc_le_get32(in + 0) != FIELD_MAGIC) return 0;
  if (sc_le_get32(in + 36) != sc_crc32c(in, 36)) return 0;
  meta = sc_le_get32(in + 32);
  *seq = sc_le_get32(in + 4);
  if (*seq == 0u) return 0;
  for (i = 0; i < SC_AXES; ++i) {
    b->bias_rad_s[i] = sc_u32_to_i32(sc_le_get32(in + 8 + 4 * i));
    b->sigma_rad_s[i] = sc_u32_to_i32(sc_le_get32(in + 20 + 4 * i));
  }
  b->source = (uint8_t)(meta & 0xFFu);
  *sa_failed = (uint8_t)(meta >> 8);
  *node_cfg = (uint16_t)(meta >> 16);
  return 1;
}

/* ---------------------------------------------------------------- slot check (mount, read) */

/* The slot body (header + image) for an image of img_len bytes, padded to the program unit. A
 * slot holds the image as it was written, version 1 (304 bytes, written by older firmware or
 * by a tester) or version 2 (400 bytes): the header's len says which. */
static uint32_t sc_slot_body_len(const sc_store_t *s, uint32_t img_len) {
  return sc_pad_up(SC_STORE_SLOT_HDR + img_len, s->flash.prog_unit);
}

static int sc_img_len_ok(uint32_t len) {
  return len == SC_IMAGE_V1_SIZE || len == SC_IMAGE_V2_SIZE;
}

/* Read and check slot `slot` into img (SC_IMAGE_MAX_SIZE bytes; *img_len receives the image's
 * length). SC_OK valid (seq set), SC_ERR_EMPTY blank slot header, SC_ERR_CRC written but
 * invalid, SC_ERR_FLASH read error. */
static sc_status_t sc_slot_check(sc_store_t *s, uint32_t slot, uint8_t *img, uint32_t *img_len,
                                 uint32_t *seq) {
  uint8_t hdr[SC_STORE_SLOT_HDR];
  uint8_t commit[8];
  uint32_t base = sc_sect_addr(s, slot) + SC_STORE_SECTOR_HDR;
  uint32_t crc, cw, i;
  sc_cal_t cal;
  sc_status_t st = sc_fl_read(s, base, hdr, SC_STORE_SLOT_HDR);
  if (st != SC_OK) return st;
  if (sc_all_ff(hdr, SC_STORE_SLOT_HDR)) return SC_ERR_EMPTY;
  const uint32_t len = sc_le_get32(hdr + 8);
  if (sc_le_get32(hdr) != SLOT_MAGIC || !sc_img_len_ok(len)) return SC_ERR_CRC;
  st = sc_fl_read(s, base + SC_STORE_SLOT_HDR, img, len);
  if (st != SC_OK) return st;
  crc = sc_crc32c_update(SC_CRC32C_INIT, hdr, 12);
  crc = sc_crc32c_update(crc, img, len) ^ SC_CRC32C_XOROUT;
  if (crc != sc_le_get32(hdr + 12)) return SC_ERR_CRC;
  st = sc_fl_read(s, base + sc_slot_body_len(s, len), commit, s->flash.prog_unit);
  if (st != SC_OK) return st;
  cw = sc_commit_word(crc);
  for (i = 0; i < s->flash.prog_unit; i += 4u)
    if (sc_le_get32(commit + i) != cw) return SC_ERR_CRC;
  /* Defence in depth: the image itself must also be valid (the writer refuses bad images). */
  if (sc_image_decode(img, len, &cal) != SC_OK) return SC_ERR_CRC;
  *seq = sc_le_get32(hdr + 4);
  if (*seq == 0u) return SC_ERR_CRC;
  *img_len = len;
  return SC_OK;
}

static void sc_select_active(sc_store_t *s) {
  s->active_slot = -1;
  s->image_seq = 0;
  if (s->slot_valid[0] && (!s->slot_valid[1] || !sc_seq_newer(s->slot_seq[1], s->slot_seq[0]))) {
    s->active_slot = 0;
  } else if (s->slot_valid[1]) {
    s->active_slot = 1;
  }
  if (s->active_slot >= 0) s->image_seq = s->slot_seq[s->active_slot];
}

/* ---------------------------------------------------------------- mount */

static sc_status_t sc_scan_field_sector(sc_store_t *s, uint32_t sector) {
  uint8_t rec[SC_STORE_FIELD_RECORD];
  uint32_t off, seq;
  sc_field_bias_t b;
  uint8_t sa_failed = 0;
  uint16_t node_cfg = 0;
  for (off = SC_STORE_SECTOR_HDR; off + SC_STORE_FIELD_RECORD <= s->flash.sector_size;
       off += SC_STORE_FIELD_RECORD) {
    const sc_status_t st = sc_fl_read(s, sc_sect_addr(s, sector) + off, rec, SC_STORE_FIELD_RECORD);
    if (st != SC_OK) return st;
    if (sc_all_ff(rec, SC_STORE_FIELD_RECORD)) continue;
    if (!sc_field_decode(rec, &b, &sa_failed, &node_cfg, &seq)) {
      ++s->corrupt_field_count;
      continue;
    }
    /* ">=": a record whose verify failed but which did reach the flash may share its seq with
     * the retry written after it; the later position is the newer one. */
    if (!s->field_valid || !sc_seq_newer(s->field_seq, seq)) {
      s->field_valid = 1;
      s->field_seq = seq;
      s->field = b;
      s->sa_failed = sa_failed;
      s->node_cfg = node_cfg;
      s->field_sector = (int32_t)sector;
    }
  }
  return SC_OK;
}

sc_status_t sc_store_mount(sc_store_t *s, const sc_flash_t *flash) {
  uint8_t hdr[SC_STORE_SECTOR_HDR];
  uint32_t i, seq;
  sc_status_t st;
  if (!s || !flash || !flash->read || !flash->erase || !flash->program) return SC_ERR_ARG;
  if ((flash->prog_unit != 4u && flash->prog_unit != 8u) ||
      flash->sector_size < SC_STORE_MIN_SECTOR || flash->sector_size % flash->prog_unit != 0u ||
      flash->sector_count < SC_STORE_SECTORS || flash->sector_size > 0x10000000u / SC_STORE_SECTORS)
    return SC_ERR_ARG;
  {
    /* Zero the whole state with a byte loop: the core includes no libc header (no string.h,
     * so no memset to call; the toolchain still supplies the memcpy of struct copies). */
    uint8_t *p = (uint8_t *)s;
    size_t k;
    for (k = 0; k < sizeof(*s); ++k) p[k] = 0;
  }
  s->flash = *flash;
  s->active_slot = -1;
  s->field_sector = -1;

  /* Erase counts from the sector headers. */
  for (i = 0; i < SC_STORE_SECTORS; ++i) {
    st = sc_fl_read(s, sc_sect_addr(s, i), hdr, SC_STORE_SECTOR_HDR);
    if (st != SC_OK) return st;
    if (sc_le_get32(hdr) == SECT_MAGIC && sc_le_get32(hdr + 12) == sc_crc32c(hdr, 12) &&
        sc_le_get32(hdr + 8) == ~sc_le_get32(hdr + 4)) {
      s->erase_count[i] = sc_le_get32(hdr + 4);
      s->erase_count_known[i] = 1;
    } else if (!sc_all_ff(hdr, SC_STORE_SECTOR_HDR)) {
      ++s->erase_count_lost;
    }
  }
  /* A sector whose header is unreadable (a cut right after its erase, or a flip) gets its
   * partner's count: the two sectors of a pair are used alternately, so they differ by at most
   * one erase (docs/store.md). */
  for (i = 0; i < SC_STORE_SECTORS; ++i) {
    uint32_t partner = i ^ 1u;
    if (!s->erase_count_known[i] && s->erase_count_known[partner])
      s->erase_count[i] = s->erase_count[partner];
  }

  /* Image slots (s->buf is free: no write in progress). */
  for (i = 0; i < 2u; ++i) {
    uint32_t img_len = 0;
    st = sc_slot_check(s, SLOT_A + i, s->buf, &img_len, &seq);
    if (st == SC_OK) {
      s->slot_valid[i] = 1;
      s->slot_seq[i] = seq;
    } else if (st == SC_ERR_CRC) {
      ++s->corrupt_slot_count;
    } else if (st != SC_ERR_EMPTY) {
      return st;
    }
  }
  sc_select_active(s);

  /* Field log. */
  for (i = 0; i < 2u; ++i) {
    st = sc_scan_field_sector(s, FIELD_0 + i);
    if (st != SC_OK) return st;
  }
  /* Append position: after the last written record (a torn one included) of the sector that
   * holds the newest record. */
  if (s->field_valid) {
    uint8_t rec[SC_STORE_FIELD_RECORD];
    uint32_t off, last_used = SC_STORE_SECTOR_HDR;
    uint32_t sec = (uint32_t)s->field_sector;
    for (off = SC_STORE_SECTOR_HDR; off + SC_STORE_FIELD_RECORD <= s->flash.sector_size;
         off += SC_STORE_FIELD_RECORD) {
      st = sc_fl_read(s, sc_sect_addr(s, sec) + off, rec, SC_STORE_FIELD_RECORD);
      if (st != SC_OK) return st;
      if (!sc_all_ff(rec, SC_STORE_FIELD_RECORD)) last_used = off + SC_STORE_FIELD_RECORD;
    }
    s->field_next_off = last_used;
  }
  s->mounted = 1;
  return SC_OK;
}

/* ---------------------------------------------------------------- reads */

sc_status_t sc_store_image_read(sc_store_t *s, uint8_t *buf, uint32_t cap, uint32_t *len) {
  uint32_t seq = 0;
  sc_status_t st;
  if (!s || !buf || !len) return SC_ERR_ARG;
  if (!s->mounted) return SC_ERR_STATE;
  if (cap < SC_IMAGE_MAX_SIZE) return SC_ERR_BUF;
  if (s->active_slot < 0) return SC_ERR_EMPTY;
  uint32_t n = 0;
  st = sc_slot_check(s, (uint32_t)s->active_slot, buf, &n, &seq);
  if (st == SC_OK && seq == s->image_seq) {
    *len = n;
    return SC_OK;
  }
  if (st == SC_ERR_FLASH) return st;
  /* The active slot went bad after mount (or a write touched it): drop it, fall back. */
  ++s->corrupt_slot_count;
  s->slot_valid[s->active_slot] = 0;
  sc_select_active(s);
  return SC_ERR_CRC;
}

sc_status_t sc_store_field_read(const sc_store_t *s, sc_field_bias_t *out) {
  if (!s || !out) return SC_ERR_ARG;
  if (!s->mounted) return SC_ERR_STATE;
  /* A log holding only SecurityAccess counters (source NONE) holds no field bias. */
  if (!s->field_valid || s->field.source == (uint8_t)SC_FIELD_SRC_NONE) return SC_ERR_EMPTY;
  *out = s->field;
  return SC_OK;
}

void sc_store_status(const sc_store_t *s, sc_store_status_t *st) {
  uint32_t i;
  uint32_t per = 0;
  if (!st) return;
  {
    uint8_t *p = (uint8_t *)st;
    size_t k;
    for (k = 0; k < sizeof(*st); ++k) p[k] = 0;
  }
  st->active_slot = -1;
  st->field_sector = -1;
  if (!s || !s->mounted) return;
  per = (s->flash.sector_size - SC_STORE_SECTOR_HDR) / SC_STORE_FIELD_RECORD;
  st->active_slot = s->active_slot;
  st->image_seq = s->image_seq;
  st->field_sector = s->field_valid ? s->field_sector : -1;
  st->field_seq = s->field_valid ? s->field_seq : 0u;
  st->field_per_sector = per;
  st->field_free = s->field_valid && s->field_next_off <= s->flash.sector_size
                       ? (s->flash.sector_size - s->field_next_off) / SC_STORE_FIELD_RECORD
                       : 0u;
  for (i = 0; i < SC_STORE_SECTORS; ++i) {
    st->erase_count[i] = s->erase_count[i];
    if (s->erase_count[i] >= SC_STORE_ERASE_RATED) st->worn = 1;
  }
  st->erase_count_lost = s->erase_count_lost;
  st->corrupt_slot_count = s->corrupt_slot_count;
  st->corrupt_field_count = s->corrupt_field_count;
  st->flash_error_count = s->flash_error_count;
  st->image_write_count = s->image_write_count;
  st->field_write_count = s->field_write_count;
  st->op = s->op;
}

/* ---------------------------------------------------------------- writes (stepwise)
 *
 * Image write steps (P = prog_unit, H = 16/P, B = body/P):
 *   0            erase the target slot's sector, check it reads blank
 *   1..H         program the sector header (new erase count)
 *   H+1..H+B     program the slot header + image, one unit per step
 *   H+B+1        read back the body and compare with the RAM copy
 *   H+B+2        program the commit unit, read it back; the slot is active from here
 * Field write steps: [erase + H header units when the current sector is full], the record's
 * 40/P units, then a read-back compare; the record is active from there.
 */

static uint32_t sc_hdr_units(const sc_store_t *s) {
  return SC_STORE_SECTOR_HDR / s->flash.prog_unit;
}

static uint32_t sc_op_total(const sc_store_t *s) {
  if (s->op == SC_STORE_OP_IMAGE)
    return 1u + sc_hdr_units(s) + s->buf_len / s->flash.prog_unit + 2u;
  if (s->op == SC_STORE_OP_FIELD)
    return (s->gc ? 1u + sc_hdr_units(s) : 0u) + SC_STORE_FIELD_RECORD / s->flash.prog_unit + 1u;
  return 0u;
}

uint32_t sc_store_steps_total(const sc_store_t *s) { return s ? sc_op_total(s) : 0u; }

sc_status_t sc_store_image_write_start(sc_store_t *s, const uint8_t *image, uint32_t len) {
  sc_cal_t cal;
  sc_status_t st;
  uint32_t i, crc, target;
  if (!s || !image) return SC_ERR_ARG;
  if (!s->mounted) return SC_ERR_STATE;
  if (s->op != SC_STORE_OP_NONE) return SC_ERR_BUSY;
  st = sc_image_decode(image, len, &cal);
  if (st != SC_OK) return st;
  /* The older slot: the one that is not active (an invalid or blank one if there is one). */
  target = (s->active_slot == 0) ? 1u : 0u;
  s->new_seq = s->image_seq + 1u;
  /* 0 is reserved for "never written": skip it when the counter wraps after 2^32 writes
   * (cppcheck does not model the unsigned wrap). */
  /* cppcheck-suppress knownConditionTrueFalse */
  if (s->new_seq == 0u) s->new_seq = 1u;
  /* The image is stored as given, either version (sc_image_decode checked len). */
  s->buf_len = sc_slot_body_len(s, len);
  sc_fill_ff(s->buf, sizeof(s->buf));
  sc_le_put32(s->buf + 0, SLOT_MAGIC);
  sc_le_put32(s->buf + 4, s->new_seq);
  sc_le_put32(s->buf + 8, len);
  for (i = 0; i < len; ++i) s->buf[SC_STORE_SLOT_HDR + i] = image[i];
  crc = sc_crc32c_update(SC_CRC32C_INIT, s->buf, 12);
  crc = sc_crc32c_update(crc, s->buf + SC_STORE_SLOT_HDR, len) ^ SC_CRC32C_XOROUT;
  sc_le_put32(s->buf + 12, crc);
  s->target = SLOT_A + target;
  s->op = SC_STORE_OP_IMAGE;
  s->step = 0;
  s->gc = 1;
  return SC_OK;
}

/* A new field-log record: the field bias and the SecurityAccess counter (store.h). */
static sc_status_t sc_field_record_start(sc_store_t *s, const sc_field_bias_t *bias,
                                         uint8_t sa_failed, uint16_t node_cfg) {
  if (!s->mounted) return SC_ERR_STATE;
  if (s->op != SC_STORE_OP_NONE) return SC_ERR_BUSY;
  if (bias->source > SC_FIELD_SRC_EXTERNAL) return SC_ERR_ARG;
  s->pending_field = *bias;
  s->pending_sa_failed = sa_failed;
  s->pending_node_cfg = node_cfg;
  s->new_seq = s->field_seq + 1u;
  /* 0 is reserved for "never written": skip it when the counter wraps after 2^32 writes
   * (cppcheck does not model the unsigned wrap). */
  /* cppcheck-suppress knownConditionTrueFalse */
  if (s->new_seq == 0u) s->new_seq = 1u;
  if (s->field_valid && s->field_next_off + SC_STORE_FIELD_RECORD <= s->flash.sector_size) {
    s->target = (uint32_t)s->field_sector;
    s->off = s->field_next_off;
    s->gc = 0;
  } else {
    /* Full (or nothing stored yet): start the other sector; the current one keeps the value. */
    s->target = s->field_valid ? ((uint32_t)s->field_sector ^ 1u) : FIELD_0;
    s->off = SC_STORE_SECTOR_HDR;
    s->gc = 1;
  }
  s->buf_len = SC_STORE_FIELD_RECORD;
  sc_field_encode(bias, sa_failed, node_cfg, s->new_seq, s->buf);
  s->op = SC_STORE_OP_FIELD;
  s->step = 0;
  return SC_OK;
}

sc_status_t sc_store_field_write_start(sc_store_t *s, const sc_field_bias_t *bias) {
  if (!s || !bias) return SC_ERR_ARG;
  return sc_field_record_start(s, bias, s->sa_failed, s->node_cfg);
}

/* A record carrying the field bias over unchanged (source NONE when none is stored). */
static sc_status_t sc_carry_start(sc_store_t *s, uint8_t sa_failed, uint16_t node_cfg) {
  sc_field_bias_t none;
  if (s->field_valid) {
    none = s->field; /* carried over unchanged */
  } else {
    for (unsigned i = 0; i < SC_AXES; ++i) {
      none.bias_rad_s[i] = 0;
      none.sigma_rad_s[i] = 0;
    }
    none.source = (uint8_t)SC_FIELD_SRC_NONE;
  }
  return sc_field_record_start(s, &none, sa_failed, node_cfg);
}

sc_status_t sc_store_sa_write_start(sc_store_t *s, uint8_t sa_failed) {
  if (!s) return SC_ERR_ARG;
  return sc_carry_start(s, sa_failed, s->node_cfg);
}

sc_status_t sc_store_node_write_start(sc_store_t *s, uint16_t node_cfg) {
  if (!s) return SC_ERR_ARG;
  return sc_carry_start(s, s->sa_failed, node_cfg);
}

uint16_t sc_store_node_cfg(const sc_store_t *s) { return s ? s->node_cfg : 0u; }

uint8_t sc_store_sa_failed(const sc_store_t *s) { return s ? s->sa_failed : 0u; }

static sc_status_t sc_fail(sc_store_t *s, sc_status_t st) {
  ++s->flash_error_count;
  s->op = SC_STORE_OP_NONE;
  s->step = 0;
  return st;
}

static sc_status_t sc_do_program(sc_store_t *s, uint32_t addr, const uint8_t *src) {
  if (s->flash.program(s->flash.ctx, addr, src, s->flash.prog_unit) != SC_OK) return SC_ERR_FLASH;
  return SC_OK;
}

/* Erase the target sector and check that it reads blank (a worn sector may not). */
static sc_status_t sc_do_erase(sc_store_t *s) {
  uint8_t chunk[64];
  uint32_t off, n;
  /* The count goes up before the erase: an erase that was attempted has worn the sector. */
  ++s->erase_count[s->target];
  s->erase_count_known[s->target] = 1;
  if (s->flash.erase(s->flash.ctx, s->target) != SC_OK) return SC_ERR_FLASH;
  for (off = 0; off < s->flash.sector_size; off += n) {
    n = s->flash.sector_size - off;
    if (n > sizeof(chunk)) n = sizeof(chunk);
    if (s->flash.read(s->flash.ctx, sc_sect_addr(s, s->target) + off, chunk, n) != SC_OK)
      return SC_ERR_FLASH;
    if (!sc_all_ff(chunk, n)) return SC_ERR_FLASH;
  }
  return SC_OK;
}

static sc_status_t sc_do_verify(sc_store_t *s, uint32_t addr, const uint8_t *expect, uint32_t len) {
  uint8_t chunk[64];
  uint32_t off, n, i;
  for (off = 0; off < len; off += n) {
    n = len - off;
    if (n > sizeof(chunk)) n = sizeof(chunk);
    if (s->flash.read(s->flash.ctx, addr + off, chunk, n) != SC_OK) return SC_ERR_FLASH;
    for (i = 0; i < n; ++i)
      if (chunk[i] != expect[off + i]) return SC_ERR_FLASH;
  }
  return SC_OK;
}

static sc_status_t sc_step_header(sc_store_t *s, uint32_t k) {
  uint8_t hdr[SC_STORE_SECTOR_HDR];
  uint32_t p = s->flash.prog_unit;
  sc_sect_header(s->erase_count[s->target], hdr);
  return sc_do_program(s, sc_sect_addr(s, s->target) + k * p, hdr + k * p);
}

static sc_status_t sc_step_image(sc_store_t *s, int *done) {
  uint32_t p = s->flash.prog_unit;
  uint32_t h = sc_hdr_units(s);
  uint32_t b = s->buf_len / p;
  uint32_t k = s->step;
  uint32_t base = sc_sect_addr(s, s->target) + SC_STORE_SECTOR_HDR;
  sc_status_t st;
  if (k == 0u) {
    /* The slot we are about to erase no longer counts as valid. */
    s->slot_valid[s->target - SLOT_A] = 0;
    st = sc_do_erase(s);
  } else if (k <= h) {
    st = sc_step_header(s, k - 1u);
  } else if (k <= h + b) {
    uint32_t u = k - h - 1u;
    st = sc_do_program(s, base + u * p, s->buf + u * p);
  } else if (k == h + b + 1u) {
    st = sc_do_verify(s, base, s->buf, s->buf_len);
  } else {
    uint8_t commit[8];
    uint32_t i, cw = sc_commit_word(sc_le_get32(s->buf + 12));
    for (i = 0; i < p; i += 4u) sc_le_put32(commit + i, cw);
    st = sc_do_program(s, base + s->buf_len, commit);
    if (st == SC_OK) st = sc_do_verify(s, base + s->buf_len, commit, p);
    if (st == SC_OK) {
      uint32_t slot = s->target - SLOT_A;
      s->slot_valid[slot] = 1;
      s->slot_seq[slot] = s->new_seq;
      sc_select_active(s);
      ++s->image_write_count;
      s->op = SC_STORE_OP_NONE;
      s->step = 0;
      *done = 1;
      return SC_OK;
    }
  }
  if (st != SC_OK) return sc_fail(s, st);
  ++s->step;
  return SC_OK;
}

static sc_status_t sc_step_field(sc_store_t *s, int *done) {
  uint32_t p = s->flash.prog_unit;
  uint32_t h = s->gc ? 1u + sc_hdr_units(s) : 0u;
  uint32_t r = SC_STORE_FIELD_RECORD / p;
  uint32_t k = s->step;
  uint32_t base = sc_sect_addr(s, s->target) + s->off;
  sc_status_t st;
  if (s->gc && k == 0u) {
    st = sc_do_erase(s);
  } else if (s->gc && k < h) {
    st = sc_step_header(s, k - 1u);
  } else if (k < h + r) {
    uint32_t u = k - h;
    st = sc_do_program(s, base + u * p, s->buf + u * p);
  } else {
    st = sc_do_verify(s, base, s->buf, SC_STORE_FIELD_RECORD);
    if (st == SC_OK) {
      s->field = s->pending_field;
      s->sa_failed = s->pending_sa_failed;
      s->node_cfg = s->pending_node_cfg;
      s->field_seq = s->new_seq;
      s->field_valid = 1;
      s->field_sector = (int32_t)s->target;
      s->field_next_off = s->off + SC_STORE_FIELD_RECORD;
      ++s->field_write_count;
      s->op = SC_STORE_OP_NONE;
      s->step = 0;
      *done = 1;
      return SC_OK;
    }
  }
  if (st != SC_OK) {
    /* A failed record occupies its position: append after it next time. */
    if (s->field_valid && s->field_sector == (int32_t)s->target && k >= h)
      s->field_next_off = s->off + SC_STORE_FIELD_RECORD;
    return sc_fail(s, st);
  }
  ++s->step;
  return SC_OK;
}

sc_status_t sc_store_step(sc_store_t *s, int *done) {
  if (!s || !done) return SC_ERR_ARG;
  *done = 0;
  if (s->op == SC_STORE_OP_IMAGE) return sc_step_image(s, done);
  if (s->op == SC_STORE_OP_FIELD) return sc_step_field(s, done);
  return SC_ERR_STATE;
}

static sc_status_t sc_run(sc_store_t *s) {
  int done = 0;
  sc_status_t st = SC_OK;
  while (!done && st == SC_OK) st = sc_store_step(s, &done);
  return st;
}

sc_status_t sc_store_image_write(sc_store_t *s, const uint8_t *image, uint32_t len) {
  sc_status_t st = sc_store_image_write_start(s, image, len);
  return st == SC_OK ? sc_run(s) : st;
}

sc_status_t sc_store_sa_write(sc_store_t *s, uint8_t sa_failed) {
  const sc_status_t st = sc_store_sa_write_start(s, sa_failed);
  if (st != SC_OK) return st;
  return sc_run(s);
}

sc_status_t sc_store_field_write(sc_store_t *s, const sc_field_bias_t *bias) {
  sc_status_t st = sc_store_field_write_start(s, bias);
  return st == SC_OK ? sc_run(s) : st;
}
