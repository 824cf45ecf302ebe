/* The image's byte order is fixed by hand-computed vectors: the bytes below were written by
 * hand from the layout tables in docs/image.md, and the CRCs by an independent implementation
 * (tests/tools/crc32c.py). Version 2 is what the encoder writes; version 1 (the same set's bytes
 * 0..299 under the version 1 header, with the CRC this test held before version 2 existed) must
 * still decode, to the set without the version 2 terms. Runs natively and on the emulated
 * Cortex-M4, so both machines produce and accept the same bytes. */
#include <stdint.h>
#include <string.h>

#include "sc/image.h"
#include "sc_check.h"

int main(void);

static void golden_cal(sc_cal_t *c) {
  memset(c, 0, sizeof *c);
  memcpy(c->serial, "SN-0001", 7);
  c->cal_id = 0x01020304u;
  c->t_ref_degc = 25 << 16;    /* 00 00 19 00 */
  c->t_min_degc = -(40 << 16); /* 00 00 d8 ff */
  c->t_max_degc = 85 << 16;    /* 00 00 55 00 */
  c->acc.lsb_weight = 0x12345678;
  c->gyr.lsb_weight = 0x00010000;
  for (int i = 0; i < 3; ++i) {
    c->acc.m[i][i] = 1 << 29;
    c->gyr.m[i][i] = 1 << 29;
  }
  c->acc.bias[0][0] = -2; /* fe ff ff ff */
  /* Just inside the admissibility rule |s1'| + |s2'| < 1/2 (sc/image.h; this vector held
   * 0x7FFFFFFF before the rule, a set the compensation refused): */
  c->gyr.scale_tc[2][1] = (int32_t)0x3FFFFFFF;           /* ff ff ff 3f */
  c->g_sens_rad_s_per_mps2[2][2] = -(int32_t)0x01000000; /* 00 00 00 ff */
  /* Version 2 terms */
  c->acc_k2_s2_per_m[0] = 1;                      /* 01 00 00 00 */
  c->acc_k2_s2_per_m[1] = -2;                     /* fe ff ff ff */
  c->acc_k2_s2_per_m[2] = 0x12345678;             /* 78 56 34 12 */
  c->g_sens2_rad_s_per_mps2sq[0][0] = 0x01020304; /* 04 03 02 01 */
  c->g_sens2_rad_s_per_mps2sq[2][5] = -1;         /* ff ff ff ff */
  c->acc.sat_counts = 32767;                      /* ff 7f 00 00 */
  c->gyr.sat_counts = 32768;                      /* 00 80 00 00 */
  c->overload_hold_ms = 100u;                     /* 64 00 00 00 */
}

int main(void) {
  sc_cal_t cal;
  golden_cal(&cal);
  uint8_t img[SC_IMAGE_SIZE];
  size_t len = 0;
  SC_CHECK(sc_image_encode(&cal, img, sizeof img, &len) == SC_OK);
  SC_CHECK(len == 400u);

  static const uint8_t head[40] = {0x53, 0x43, 0x41, 0x4c, 0x02, 0x00, 0x90, 0x01, 'S',  'N',
                                   '-',  '0',  '0',  '0',  '1',  0,    0,    0,    0,    0,
                                   0,    0,    0,    0,    0x04, 0x03, 0x02, 0x01, 0x00, 0x00,
                                   0x19, 0x00, 0x00, 0x00, 0xd8, 0xff, 0x00, 0x00, 0x55, 0x00};
  SC_CHECK(memcmp(img, head, sizeof head) == 0);
  static const uint8_t w[4] = {0x78, 0x56, 0x34, 0x12};
  SC_CHECK(memcmp(img + 40, w, 4) == 0);
  static const uint8_t bias[4] = {0xfe, 0xff, 0xff, 0xff};
  SC_CHECK(memcmp(img + 44, bias, 4) == 0);
  static const uint8_t m00[4] = {0x00, 0x00, 0x00, 0x20}; /* 1.0 in Q3.29 */
  SC_CHECK(memcmp(img + 40 + 52, m00, 4) == 0);
  static const uint8_t gw[4] = {0x00, 0x00, 0x01, 0x00};
  SC_CHECK(memcmp(img + 152, gw, 4) == 0);
  static const uint8_t s21[4] = {0xff, 0xff, 0xff, 0x3f};
  SC_CHECK(memcmp(img + 152 + 88 + 20, s21, 4) == 0);
  static const uint8_t g22[4] = {0x00, 0x00, 0x00, 0xff};
  SC_CHECK(memcmp(img + 264 + 32, g22, 4) == 0);
  static const uint8_t k2[12] = {0x01, 0x00, 0x00, 0x00, 0xfe, 0xff,
                                 0xff, 0xff, 0x78, 0x56, 0x34, 0x12};
  SC_CHECK(memcmp(img + 300, k2, sizeof k2) == 0);
  static const uint8_t g2_00[4] = {0x04, 0x03, 0x02, 0x01};
  SC_CHECK(memcmp(img + 312, g2_00, 4) == 0);
  static const uint8_t g2_25[4] = {0xff, 0xff, 0xff, 0xff};
  SC_CHECK(memcmp(img + 312 + (2 * 6 + 5) * 4, g2_25, 4) == 0);
  /* sat_counts, hold, and the CRC-32C of bytes 0..395 from tests/tools/crc32c.py. */
  static const uint8_t tail[16] = {0xff, 0x7f, 0x00, 0x00, 0x00, 0x80, 0x00, 0x00,
                                   0x64, 0x00, 0x00, 0x00, 0xe6, 0x79, 0xae, 0x6f};
  SC_CHECK(memcmp(img + 384, tail, sizeof tail) == 0);

  sc_cal_t back;
  SC_CHECK(sc_image_decode(img, len, &back) == SC_OK);
  SC_CHECK(memcmp(&back, &cal, sizeof cal) == 0);
  SC_CHECK(sc_image_version(img, len) == 2u);

  /* Version 1: bytes 0..299 of the above, header 01 00 30 01, CRC-32C of bytes 0..299 (the
   * value this test stored for the version 1 encoder). */
  uint8_t v1[304];
  memcpy(v1, img, 300);
  v1[4] = 0x01;
  v1[5] = 0x00;
  v1[6] = 0x30;
  v1[7] = 0x01;
  static const uint8_t crc1[4] = {0x88, 0x16, 0xc3, 0x98};
  memcpy(v1 + 300, crc1, 4);
  sc_cal_t old;
  SC_CHECK(sc_image_decode(v1, sizeof v1, &old) == SC_OK);
  SC_CHECK(sc_image_version(v1, sizeof v1) == 1u);
  sc_cal_t want = cal;
  memset(want.acc_k2_s2_per_m, 0, sizeof want.acc_k2_s2_per_m);
  memset(want.g_sens2_rad_s_per_mps2sq, 0, sizeof want.g_sens2_rad_s_per_mps2sq);
  want.acc.sat_counts = 0;
  want.gyr.sat_counts = 0;
  want.overload_hold_ms = 0u;
  SC_CHECK(memcmp(&old, &want, sizeof want) == 0);
  return sc_check_report("image_golden");
}
