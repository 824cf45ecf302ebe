/* The image's byte order is fixed by a hand-computed vector: the bytes below were written by
 * hand from the layout table in docs/image.md, and the CRC by an independent implementation
 * (tests/tools/crc32c.py). Runs natively and on the emulated Cortex-M4, so both machines
 * produce and accept the same bytes. */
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
}

int main(void) {
  sc_cal_t cal;
  golden_cal(&cal);
  uint8_t img[SC_IMAGE_SIZE];
  size_t len = 0;
  SC_CHECK(sc_image_encode(&cal, img, sizeof img, &len) == SC_OK);
  SC_CHECK(len == 304u);

  static const uint8_t head[40] = {0x53, 0x43, 0x41, 0x4c, 0x01, 0x00, 0x30, 0x01, 'S',  'N',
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
  /* CRC-32C of bytes 0..299, from tests/tools/crc32c.py over this exact image. */
  static const uint8_t crc[4] = {0x88, 0x16, 0xc3, 0x98};
  SC_CHECK(memcmp(img + 300, crc, 4) == 0);

  sc_cal_t back;
  SC_CHECK(sc_image_decode(img, len, &back) == SC_OK);
  SC_CHECK(memcmp(&back, &cal, sizeof cal) == 0);
  return sc_check_report("image_golden");
}
