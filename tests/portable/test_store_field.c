/* strapcal — parameter store and zero-rate routine on the target arithmetic: runs natively and
 * on the emulated Cortex-M4 with the same expectations (64-bit divisions, shifts, square roots
 * of the fixed-point code must give identical results on both).
 *  1. Store on a small RAM NOR emulator: write/read, power cut at every mutating step of an image
 *     write, reboot, old-or-new.
 *  2. Zero-rate on deterministic synthetic samples (LCG noise): accepted, bias near the truth,
 *     and bit-identical to the golden values computed natively; a bump is rejected.
 */
#include <stdint.h>

#include "sc/field.h"
#include "sc/image.h"
#include "sc/store.h"
#include "sc_check.h"

/* The zero-rate result of the synthetic session, computed natively (x86-64, gcc 12). */
#define GOLD_B0 924
#define GOLD_B1 (-1965)
#define GOLD_B2 2890
#define GOLD_S0 54
#define GOLD_EV 216

/* ---- RAM NOR flash: 4 sectors of 1 KiB, 4-byte units, power cut after N mutations ---- */
#define SECT 1024u
static uint8_t mem[4 * SECT];
static uint8_t saved[4 * SECT];
static int32_t cut_left = -1; /* < 0: no cut armed */
static int dead = 0;
static uint32_t violations = 0;

static int op_allowed(void) {
  if (dead) return 0;
  if (cut_left == 0) {
    dead = 1;
    return 0;
  }
  if (cut_left > 0) --cut_left;
  return 1;
}
static sc_status_t fl_read(void *ctx, uint32_t addr, uint8_t *buf, uint32_t len) {
  uint32_t i;
  (void)ctx;
  if (dead) return SC_ERR_FLASH;
  if (addr + len > sizeof(mem)) return SC_ERR_ARG;
  for (i = 0; i < len; ++i) buf[i] = mem[addr + i];
  return SC_OK;
}
static sc_status_t fl_erase(void *ctx, uint32_t sector) {
  uint32_t i;
  (void)ctx;
  if (sector >= 4u) return SC_ERR_ARG;
  if (!op_allowed()) return SC_ERR_FLASH;
  for (i = 0; i < SECT; ++i) mem[sector * SECT + i] = 0xFFu;
  return SC_OK;
}
static sc_status_t fl_program(void *ctx, uint32_t addr, const uint8_t *buf, uint32_t len) {
  uint32_t i;
  (void)ctx;
  if (addr % 4u || len % 4u || addr + len > sizeof(mem)) return SC_ERR_ARG;
  for (i = 0; i < len; ++i)
    if ((mem[addr + i] & buf[i]) != buf[i]) {
      ++violations;
      return SC_ERR_FLASH;
    }
  if (!op_allowed()) return SC_ERR_FLASH;
  for (i = 0; i < len; ++i) mem[addr + i] = (uint8_t)(mem[addr + i] & buf[i]);
  return SC_OK;
}
static sc_flash_t the_flash(void) {
  sc_flash_t f;
  f.sector_size = SECT;
  f.sector_count = 4;
  f.prog_unit = 4;
  f.read = fl_read;
  f.erase = fl_erase;
  f.program = fl_program;
  f.ctx = 0;
  return f;
}

/* A valid image: the identity set (weights chosen exactly representable), cal_id varied. */
static void make_image(uint32_t cal_id, uint8_t img[SC_IMAGE_SIZE]) {
  sc_cal_t cal;
  size_t len = 0;
  uint32_t i, j;
  uint8_t *p = (uint8_t *)&cal;
  for (i = 0; i < sizeof(cal); ++i) p[i] = 0;
  cal.serial[0] = 'S';
  cal.serial[1] = 'N';
  cal.cal_id = cal_id;
  cal.t_ref_degc = 25 << 16;
  cal.t_min_degc = -40 * 65536;
  cal.t_max_degc = 85 << 16;
  cal.acc.lsb_weight = 1 << 15;
  cal.gyr.lsb_weight = 1 << 15;
  for (i = 0; i < SC_AXES; ++i) {
    for (j = 0; j < SC_AXES; ++j) {
      cal.acc.m[i][j] = i == j ? (1 << 29) : 0;
      cal.gyr.m[i][j] = i == j ? (1 << 29) : 0;
    }
    cal.gyr.bias[i][0] = (int32_t)(cal_id * (i + 1u));
  }
  SC_CHECK(sc_image_encode(&cal, img, SC_IMAGE_SIZE, &len) == SC_OK);
}

static int same(const uint8_t *a, const uint8_t *b, uint32_t n) {
  uint32_t i;
  for (i = 0; i < n; ++i)
    if (a[i] != b[i]) return 0;
  return 1;
}

static void test_store(void) {
  static sc_store_t st;
  sc_flash_t fl = the_flash();
  uint8_t old_img[SC_IMAGE_SIZE], new_img[SC_IMAGE_SIZE], got[SC_IMAGE_SIZE];
  uint32_t len = 0, k, n_ops = 0, survived = 0, i;
  for (i = 0; i < sizeof(mem); ++i) mem[i] = 0xFFu;
  SC_CHECK(sc_store_mount(&st, &fl) == SC_OK);
  make_image(11, old_img);
  make_image(22, new_img);
  SC_CHECK(sc_store_image_write(&st, old_img, SC_IMAGE_SIZE) == SC_OK);
  SC_CHECK(sc_store_image_write(&st, old_img, SC_IMAGE_SIZE) == SC_OK);
  SC_CHECK(sc_store_image_read(&st, got, sizeof(got), &len) == SC_OK && len == SC_IMAGE_SIZE);
  SC_CHECK(same(got, old_img, SC_IMAGE_SIZE));
  for (i = 0; i < sizeof(mem); ++i) saved[i] = mem[i];
  /* count the mutating steps: a clean write with an unlimited budget */
  cut_left = 1000000;
  SC_CHECK(sc_store_mount(&st, &fl) == SC_OK);
  SC_CHECK(sc_store_image_write(&st, new_img, SC_IMAGE_SIZE) == SC_OK);
  n_ops = (uint32_t)(1000000 - cut_left);
  SC_CHECK_EQ_U32(n_ops, 110u); /* erase + 4 header units + (16 + 400)/4 body units + commit */
  for (k = 0; k < n_ops; ++k) {
    int ok;
    for (i = 0; i < sizeof(mem); ++i) mem[i] = saved[i];
    dead = 0;
    cut_left = -1;
    SC_CHECK(sc_store_mount(&st, &fl) == SC_OK);
    cut_left = (int32_t)k;
    SC_CHECK(sc_store_image_write(&st, new_img, SC_IMAGE_SIZE) != SC_OK);
    dead = 0; /* reboot */
    cut_left = -1;
    ok = sc_store_mount(&st, &fl) == SC_OK &&
         sc_store_image_read(&st, got, sizeof(got), &len) == SC_OK &&
         (same(got, old_img, SC_IMAGE_SIZE) || same(got, new_img, SC_IMAGE_SIZE));
    if (ok) ++survived;
  }
  SC_CHECK_EQ_U32(survived, n_ops);
  SC_CHECK_EQ_U32(violations, 0u);
}

/* ---- zero-rate on synthetic samples ---- */
static uint32_t lcg = 12345u;
static int32_t noise(int32_t sigma) {
  /* sum of 4 uniforms on [-0.5, 0.5): variance 4/12 = 1/3; scale by sqrt(3) ~ 1732/1000 */
  int64_t s = 0;
  int i;
  for (i = 0; i < 4; ++i) {
    lcg = lcg * 1664525u + 1013904223u;
    s += (int64_t)(lcg >> 16) - 32768; /* [-32768, 32768) */
  }
  return (int32_t)(s * sigma * 1732 / (65536LL * 1000));
}

static void synth(sc_comp_sample_t *s, const int32_t bias[3], int bump) {
  /* up = +z exactly; 45 deg latitude: vertical Earth rate 5.1563e-5 rad/s = 216 LSB on z */
  int i;
  for (i = 0; i < 3; ++i) {
    s->gyr_rad_s[i] = bias[i] + (i == 2 ? 216 : 0) + noise(1551); /* 0.003 dps/rtHz at 50 Hz */
    s->acc_mps2[i] = (i == 2 ? 10283058 : 0) + noise(1454) + (bump && i == 0 ? 514139 : 0);
  }
  s->flags = 0;
}

static void test_zero_rate(void) {
  static sc_field_t f;
  sc_field_config_t cfg;
  sc_field_result_t r;
  sc_comp_sample_t s;
  const int32_t bias[3] = {1000, -2000, 3000};
  uint32_t k;
  int i;
  sc_field_config_default(&cfg, 50);
  cfg.latitude_rad = 421657428; /* 45 deg */
  cfg.window_samples = 20u * cfg.block_samples;
  SC_CHECK(sc_field_config_check(&cfg) == SC_OK);
  SC_CHECK(sc_field_start_zero_rate(&f, &cfg) == SC_OK);
  for (k = 0; k < cfg.window_samples; ++k) {
    synth(&s, bias, 0);
    sc_field_feed(&f, &s);
  }
  SC_CHECK(sc_field_state(&f) == SC_FIELD_DONE);
  SC_CHECK(sc_field_result(&f, &r) == SC_OK);
  for (i = 0; i < 3; ++i) {
    int32_t err = r.bias_rad_s[i] - bias[i];
    SC_CHECK(r.sigma_rad_s[i] > 0);
    SC_CHECK(err < 5 * r.sigma_rad_s[i] && -err < 5 * r.sigma_rad_s[i]);
  }
  /* golden (computed natively): the M4 must give exactly the same integers */
  sc_check_out("bias ");
  for (i = 0; i < 3; ++i) {
    sc_check_out_i64(r.bias_rad_s[i]);
    sc_check_out(" ");
  }
  sc_check_out("sigma ");
  sc_check_out_i64(r.sigma_rad_s[0]);
  sc_check_out(" ev ");
  sc_check_out_i64(r.earth_vertical_rad_s[2]);
  sc_check_out("\n");
  SC_CHECK(r.bias_rad_s[0] == GOLD_B0 && r.bias_rad_s[1] == GOLD_B1 && r.bias_rad_s[2] == GOLD_B2);
  SC_CHECK(r.sigma_rad_s[0] == GOLD_S0 && r.earth_vertical_rad_s[2] == GOLD_EV);

  /* a 0.05 g bump: aborted */
  SC_CHECK(sc_field_start_zero_rate(&f, &cfg) == SC_OK);
  for (k = 0; k < cfg.window_samples && sc_field_state(&f) == SC_FIELD_MEASURE; ++k) {
    synth(&s, bias, k >= 300u && k < 310u);
    sc_field_feed(&f, &s);
  }
  SC_CHECK(sc_field_state(&f) == SC_FIELD_ABORTED);
  SC_CHECK(sc_field_reason(&f) == SC_FIELD_R_ACC_SPIKE);
}

int main(void) {
  test_store();
  test_zero_rate();
  return sc_check_report("test_store_field");
}
