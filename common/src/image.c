/* strapcal — binary parameter image, versions 1 and 2. See sc/image.h and docs/image.md.
 *
 * Layout (all little-endian, int32 fields two's complement):
 *   off  size  field
 *     0     4  magic 0x4C414353 ("SCAL")
 *     4     2  format version (1 or 2)
 *     6     2  total length in bytes, CRC included (304 or 400)
 *     8    16  serial number, printable ASCII, NUL-padded
 *    24     4  calibration id (uint32)
 *    28     4  T_ref  Q16.16 degC
 *    32     4  T_min  Q16.16 degC
 *    36     4  T_max  Q16.16 degC
 *    40   112  accelerometer triad (layout below), bias in Q10.22 m/s^2
 *   152   112  gyro triad, bias in Q8.24 rad/s
 *   264    36  G[3][3] Qm5.37 (rad/s)/(m/s^2), row-major
 * version 1:
 *   300     4  CRC-32C of bytes 0..299
 * version 2 (bytes 0..299 as version 1):
 *   300    12  K2[3] Qm9.41 s^2/m
 *   312    72  G2[3][6] Qm16.47 (rad/s)/(m/s^2)^2, row-major, products in SC_GSENS2_TERMS order
 *   384     4  accelerometer sat_counts (int32, 0 = no detection)
 *   388     4  gyro sat_counts
 *   392     4  overload hold, uint32 ms
 *   396     4  CRC-32C of bytes 0..395
 * Triad (offsets relative to its start):
 *     0     4  lsb_weight Q17.15 internal LSB per count
 *     4    48  bias[axis][k], axis-major, c0..c3 normalised (c_k * 128^k)
 *    52    36  M[3][3] Q3.29, row-major
 *    88    24  scale_tc[axis][k], s1', s2' normalised, Q1.31
 */
#include "sc/image.h"

#include "sc/crc32c.h"
#include "sc/le.h"

#define SC_OFF_MAGIC 0u
#define SC_OFF_VERSION 4u
#define SC_OFF_LENGTH 6u
#define SC_OFF_SERIAL 8u
#define SC_OFF_CAL_ID 24u
#define SC_OFF_TREF 28u
#define SC_OFF_TMIN 32u
#define SC_OFF_TMAX 36u
#define SC_OFF_ACC 40u
#define SC_OFF_GYR 152u
#define SC_OFF_GSENS 264u
#define SC_OFF_CRC_V2 396u
#define SC_HEADER_SIZE 8u
#define SC_TRIAD_SIZE 112u

/* 128 degC in Q16.16: the polynomial span, |T - T_ref| must stay below it. */
#define SC_TAU_SPAN_Q16 ((int32_t)128 << 16)

static uint8_t *sc_put_i32(uint8_t *p, int32_t v) {
  sc_le_put32(p, sc_i32_to_u32(v));
  return p + 4;
}
static const uint8_t *sc_get_i32(const uint8_t *p, int32_t *v) {
  *v = sc_u32_to_i32(sc_le_get32(p));
  return p + 4;
}

static void sc_put_triad(uint8_t *p, const sc_cal_triad_t *t) {
  p = sc_put_i32(p, t->lsb_weight);
  for (unsigned i = 0; i < SC_AXES; ++i)
    for (unsigned k = 0; k < SC_BIAS_TERMS; ++k) p = sc_put_i32(p, t->bias[i][k]);
  for (unsigned i = 0; i < SC_AXES; ++i)
    for (unsigned j = 0; j < SC_AXES; ++j) p = sc_put_i32(p, t->m[i][j]);
  for (unsigned i = 0; i < SC_AXES; ++i)
    for (unsigned k = 0; k < SC_SCALE_TERMS; ++k) p = sc_put_i32(p, t->scale_tc[i][k]);
}

static void sc_get_triad(const uint8_t *p, sc_cal_triad_t *t) {
  p = sc_get_i32(p, &t->lsb_weight);
  for (unsigned i = 0; i < SC_AXES; ++i)
    for (unsigned k = 0; k < SC_BIAS_TERMS; ++k) p = sc_get_i32(p, &t->bias[i][k]);
  for (unsigned i = 0; i < SC_AXES; ++i)
    for (unsigned j = 0; j < SC_AXES; ++j) p = sc_get_i32(p, &t->m[i][j]);
  for (unsigned i = 0; i < SC_AXES; ++i)
    for (unsigned k = 0; k < SC_SCALE_TERMS; ++k) p = sc_get_i32(p, &t->scale_tc[i][k]);
}

static int sc_triad_ok(const sc_cal_triad_t *t) {
  /* Diagonal of M in [0.25, 4): a scale factor outside 0.25..4 is a wrong sensor or a wrong
   * nominal weight, not a calibration. Q3.29 cannot hold 4, so only the lower bound is tested. */
  const int32_t quarter = (int32_t)1 << (SC_Q3_29_FRAC - 2);
  if (t->lsb_weight <= 0) return 0;
  for (unsigned i = 0; i < SC_AXES; ++i)
    if (t->m[i][i] < quarter) return 0;
  return 1;
}

static int64_t sc_abs64(int32_t x) { return x < 0 ? -(int64_t)x : (int64_t)x; }

/* The accumulator limits of the fixed-point chain (firmware/core/src/comp.c, "Admissible
 * parameter sets", (C1)-(C4)): inside them no 64-bit sum of sc_comp_apply can wrap. Part of
 * the one admissibility rule: image encode and decode, the store, the
 * device's write (0x31) and sc_comp_init all refuse exactly the same sets. */
static int sc_triad_admissible(const sc_cal_triad_t *t) {
  for (unsigned i = 0; i < SC_AXES; ++i) {
    int64_t cs = 0, ms = 0;
    for (unsigned k = 0; k < SC_BIAS_TERMS; ++k) cs += sc_abs64(t->bias[i][k]);
    for (unsigned j = 0; j < SC_AXES; ++j) ms += sc_abs64(t->m[i][j]);
    const int64_t ss = sc_abs64(t->scale_tc[i][0]) + sc_abs64(t->scale_tc[i][1]);
    /* (C1) sum |c_k'| < 2^30 internal LSB; (C2) sum |M_ij| < 4 (Q3.29: 2^31);
     * (C3) |s1'| + |s2'| < 1/2 (Q1.31: 2^30) */
    if (cs >= ((int64_t)1 << 30) || ms >= ((int64_t)1 << 31) || ss >= ((int64_t)1 << 30)) return 0;
  }
  return 1;
}

static int sc_cal_admissible(const sc_cal_t *cal) {
  if (!sc_triad_admissible(&cal->acc) || !sc_triad_admissible(&cal->gyr)) return 0;
  for (unsigned i = 0; i < SC_AXES; ++i) {
    /* (C4) sum_j |G_ij| + 2 sum_k |G2_ik| < 2^32 raw: sum |G| < 2^-5 (rad/s)/(m/s^2) when G2 is
     * 0 (the version 1 rule), G2's share of the accumulator counted twice (Qm16.47 vs Qm5.37
     * against their products' bounds, comp.c). */
    int64_t gs = 0;
    for (unsigned j = 0; j < SC_AXES; ++j) gs += sc_abs64(cal->g_sens_rad_s_per_mps2[i][j]);
    for (unsigned k = 0; k < SC_GSENS2_TERMS; ++k)
      gs += 2 * sc_abs64(cal->g_sens2_rad_s_per_mps2sq[i][k]);
    if (gs >= ((int64_t)1 << 32)) return 0;
    /* (C5) -K2 fits int32 (the chain uses the negated coefficient). */
    if (cal->acc_k2_s2_per_m[i] == INT32_MIN) return 0;
  }
  return 1;
}

sc_status_t sc_cal_validate(const sc_cal_t *cal) {
  if (cal == 0) return SC_ERR_ARG;
  if (!(cal->t_min_degc < cal->t_max_degc)) return SC_ERR_FIELD;
  if (cal->t_ref_degc < cal->t_min_degc || cal->t_ref_degc > cal->t_max_degc) return SC_ERR_FIELD;
  /* Differences computed in int64: the Q16.16 inputs span the whole int32 range. */
  if ((int64_t)cal->t_max_degc - cal->t_ref_degc >= SC_TAU_SPAN_Q16) return SC_ERR_FIELD;
  if ((int64_t)cal->t_ref_degc - cal->t_min_degc >= SC_TAU_SPAN_Q16) return SC_ERR_FIELD;
  if (!sc_triad_ok(&cal->acc) || !sc_triad_ok(&cal->gyr)) return SC_ERR_FIELD;
  if (!sc_cal_admissible(cal)) return SC_ERR_FIELD;
  if (cal->acc.sat_counts < 0 || cal->gyr.sat_counts < 0) return SC_ERR_FIELD;
  if (cal->overload_hold_ms > SC_OVERLOAD_HOLD_MAX_MS) return SC_ERR_FIELD;
  /* Serial: printable ASCII, then NULs only. */
  unsigned i = 0;
  while (i < SC_SERIAL_LEN && cal->serial[i] != '\0') {
    const unsigned char c = (unsigned char)cal->serial[i];
    if (c < 0x20u || c > 0x7Eu) return SC_ERR_FIELD;
    ++i;
  }
  for (; i < SC_SERIAL_LEN; ++i)
    if (cal->serial[i] != '\0') return SC_ERR_FIELD;
  return SC_OK;
}

sc_status_t sc_image_encode(const sc_cal_t *cal, uint8_t *buf, size_t cap, size_t *len) {
  if (cal == 0 || buf == 0 || len == 0) return SC_ERR_ARG;
  if (cap < SC_IMAGE_SIZE) return SC_ERR_BUF;
  const sc_status_t st = sc_cal_validate(cal);
  if (st != SC_OK) return st;
  sc_le_put32(buf + SC_OFF_MAGIC, SC_IMAGE_MAGIC);
  sc_le_put16(buf + SC_OFF_VERSION, (uint16_t)SC_IMAGE_VERSION);
  sc_le_put16(buf + SC_OFF_LENGTH, (uint16_t)SC_IMAGE_SIZE);
  for (unsigned i = 0; i < SC_SERIAL_LEN; ++i) buf[SC_OFF_SERIAL + i] = (uint8_t)cal->serial[i];
  sc_le_put32(buf + SC_OFF_CAL_ID, cal->cal_id);
  (void)sc_put_i32(buf + SC_OFF_TREF, cal->t_ref_degc);
  (void)sc_put_i32(buf + SC_OFF_TMIN, cal->t_min_degc);
  (void)sc_put_i32(buf + SC_OFF_TMAX, cal->t_max_degc);
  sc_put_triad(buf + SC_OFF_ACC, &cal->acc);
  sc_put_triad(buf + SC_OFF_GYR, &cal->gyr);
  uint8_t *p = buf + SC_OFF_GSENS;
  for (unsigned i = 0; i < SC_AXES; ++i)
    for (unsigned j = 0; j < SC_AXES; ++j) p = sc_put_i32(p, cal->g_sens_rad_s_per_mps2[i][j]);
  for (unsigned i = 0; i < SC_AXES; ++i) p = sc_put_i32(p, cal->acc_k2_s2_per_m[i]);
  for (unsigned i = 0; i < SC_AXES; ++i)
    for (unsigned k = 0; k < SC_GSENS2_TERMS; ++k)
      p = sc_put_i32(p, cal->g_sens2_rad_s_per_mps2sq[i][k]);
  p = sc_put_i32(p, cal->acc.sat_counts);
  p = sc_put_i32(p, cal->gyr.sat_counts);
  sc_le_put32(p, cal->overload_hold_ms);
  sc_le_put32(buf + SC_OFF_CRC_V2, sc_crc32c(buf, SC_OFF_CRC_V2));
  *len = SC_IMAGE_SIZE;
  return SC_OK;
}

sc_status_t sc_image_decode(const uint8_t *buf, size_t len, sc_cal_t *cal) {
  if (buf == 0 || cal == 0) return SC_ERR_ARG;
  if (len < SC_HEADER_SIZE) return SC_ERR_LENGTH;
  if (sc_le_get32(buf + SC_OFF_MAGIC) != SC_IMAGE_MAGIC) return SC_ERR_MAGIC;
  const uint16_t version = sc_le_get16(buf + SC_OFF_VERSION);
  if (version != 1u && version != 2u) return SC_ERR_VERSION;
  const uint32_t size = version == 1u ? SC_IMAGE_V1_SIZE : SC_IMAGE_V2_SIZE;
  const uint16_t enc_len = sc_le_get16(buf + SC_OFF_LENGTH);
  if (enc_len != size || len != (size_t)enc_len) return SC_ERR_LENGTH;
  const uint32_t off_crc = size - 4u;
  if (sc_crc32c(buf, off_crc) != sc_le_get32(buf + off_crc)) return SC_ERR_CRC;
  sc_cal_t tmp;
  for (unsigned i = 0; i < SC_SERIAL_LEN; ++i) tmp.serial[i] = (char)buf[SC_OFF_SERIAL + i];
  tmp.cal_id = sc_le_get32(buf + SC_OFF_CAL_ID);
  (void)sc_get_i32(buf + SC_OFF_TREF, &tmp.t_ref_degc);
  (void)sc_get_i32(buf + SC_OFF_TMIN, &tmp.t_min_degc);
  (void)sc_get_i32(buf + SC_OFF_TMAX, &tmp.t_max_degc);
  sc_get_triad(buf + SC_OFF_ACC, &tmp.acc);
  sc_get_triad(buf + SC_OFF_GYR, &tmp.gyr);
  const uint8_t *p = buf + SC_OFF_GSENS;
  for (unsigned i = 0; i < SC_AXES; ++i)
    for (unsigned j = 0; j < SC_AXES; ++j) p = sc_get_i32(p, &tmp.g_sens_rad_s_per_mps2[i][j]);
  if (version == 1u) { /* the old model exactly: no K2, no G2, no saturation detection */
    for (unsigned i = 0; i < SC_AXES; ++i) {
      tmp.acc_k2_s2_per_m[i] = 0;
      for (unsigned k = 0; k < SC_GSENS2_TERMS; ++k) tmp.g_sens2_rad_s_per_mps2sq[i][k] = 0;
    }
    tmp.acc.sat_counts = 0;
    tmp.gyr.sat_counts = 0;
    tmp.overload_hold_ms = 0u;
  } else {
    for (unsigned i = 0; i < SC_AXES; ++i) p = sc_get_i32(p, &tmp.acc_k2_s2_per_m[i]);
    for (unsigned i = 0; i < SC_AXES; ++i)
      for (unsigned k = 0; k < SC_GSENS2_TERMS; ++k)
        p = sc_get_i32(p, &tmp.g_sens2_rad_s_per_mps2sq[i][k]);
    p = sc_get_i32(p, &tmp.acc.sat_counts);
    p = sc_get_i32(p, &tmp.gyr.sat_counts);
    tmp.overload_hold_ms = sc_le_get32(p);
  }
  const sc_status_t st = sc_cal_validate(&tmp);
  if (st != SC_OK) return st;
  *cal = tmp;
  return SC_OK;
}

unsigned sc_image_version(const uint8_t *buf, size_t len) {
  if (buf == 0 || len < SC_HEADER_SIZE) return 0u;
  if (sc_le_get32(buf + SC_OFF_MAGIC) != SC_IMAGE_MAGIC) return 0u;
  return sc_le_get16(buf + SC_OFF_VERSION);
}
