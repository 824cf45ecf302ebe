/* A fake device behind the UDS handler table for the UDS and I2C fuzz harnesses: the handlers
 * answer OK, NRCs or pending depending on a few bytes of fuzz input, so every server path is
 * reachable. Fixed secret (bytes 0..15) so the harness can send correct keys. */
#ifndef SC_FUZZ_FAKE_H
#define SC_FUZZ_FAKE_H

#include <stddef.h>
#include <stdint.h>

#include "sc/uds.h"

typedef struct {
  sc_uds_ops_t ops;
  sc_sa_t sa;
  uint8_t secret[SC_UDS_SECRET_LEN];
  uint8_t mode;          /* chooses the handlers' answers; set by the harness from the input */
  uint32_t pending_left; /* polls until a pending operation completes */
  uint32_t entropy_calls;
  uint8_t store[512];
  size_t store_len;
} sc_fuzz_dev_t;

void sc_fuzz_dev_init(sc_fuzz_dev_t *d);

#endif
