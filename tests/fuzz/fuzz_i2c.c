/* libFuzzer harness: the I2C target register machine with the fake handler table. Records
 * [ctl][len][len bytes]: ctl bit 0 = read (len bytes, len may exceed 32) else write of
 * [reg][data], bits 1-3 = time step (x 1000 ms), bits 4-7 = the fake's answer mode. A write of
 * length 0xFF writes the correct key for the seed currently in the SEED register. Invariant: a
 * read returns exactly the requested length (1..32) or 0. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_fake.h"
#include "sc/i2c_target.h"

static sc_fuzz_dev_t g_dev;
static sc_i2c_target_t g_t;

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  sc_fuzz_dev_init(&g_dev);
  sc_i2c_config_t c = {&g_dev.ops, &g_dev.sa};
  if (sc_i2c_init(&g_t, &c, 0) != SC_OK) abort();
  uint32_t now = 0;
  size_t pos = 0;
  while (pos + 2u <= size) {
    const uint8_t ctl = data[pos];
    size_t len = data[pos + 1u];
    pos += 2u;
    for (uint32_t i = 0; i < ((ctl >> 1) & 7u); ++i) {
      now += 1000u;
      sc_i2c_poll(&g_t, now);
    }
    g_dev.mode = (uint8_t)(ctl >> 4);
    if (ctl & 1u) {
      uint8_t out[64];
      const size_t want = len > sizeof out ? sizeof out : len;
      const size_t got = sc_i2c_read(&g_t, out, want, now);
      if (!(got == 0u || (got == want && want <= SC_I2C_BLOCK_MAX))) abort();
      if ((want == 0u || want > SC_I2C_BLOCK_MAX) != (got == 0u)) abort();
      continue;
    }
    if (len == 0xFFu) {
      uint8_t reg = SC_I2C_REG_SEED, seed[SC_UDS_SEED_LEN], w[1 + SC_UDS_KEY_LEN];
      (void)sc_i2c_write(&g_t, &reg, 1, now);
      (void)sc_i2c_read(&g_t, seed, sizeof seed, now);
      w[0] = SC_I2C_REG_KEY;
      sc_sa_compute_key(g_dev.secret, seed, w + 1);
      (void)sc_i2c_write(&g_t, w, sizeof w, now);
      continue;
    }
    if (pos + len > size) len = size - pos;
    (void)sc_i2c_write(&g_t, data + pos, len, now);
    pos += len;
    sc_i2c_poll(&g_t, now);
  }
  return 0;
}
