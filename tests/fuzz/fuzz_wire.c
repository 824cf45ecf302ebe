/* libFuzzer harness: the decoders of the device's wire records (common/src/wire.c, sc/wire.h).
 * The first byte picks the record, the rest is its bytes. Any input must decode without
 * reading outside the buffer; a record that decodes must re-encode to the very same bytes
 * (the host reads exactly what the device wrote); a refused record leaves *out untouched. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "sc/wire.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (size < 1) return 0;
  const uint8_t which = data[0] % 7u;
  const uint8_t *b = data + 1;
  const size_t n = size - 1;
  uint8_t out[SC_DEVICE_STATUS_LEN];
  size_t len = 0;
  switch (which) {
    case 0: {
      sc_status_record_t r;
      memset(&r, 0x5A, sizeof r);
      if (sc_status_record_decode(b, n, &r) != SC_OK) {
        const uint8_t *p = (const uint8_t *)&r;
        for (size_t i = 0; i < sizeof r; ++i)
          if (p[i] != 0x5A) abort();
        return 0;
      }
      if (r.version == SC_DEVICE_STATUS_VERSION) {
        if (sc_status_record_encode(&r, out, sizeof out, &len) != SC_OK) abort();
        if (len != n || memcmp(out, b, n) != 0) abort();
      } else if (r.input_saturations != 0 || r.overloads != 0) {
        abort(); /* versions 1 and 2: the version-3 counters are zero */
      } else if (r.version == 1u && (r.install_refused != 0 || r.flags2 != 0)) {
        abort(); /* version 1: the version-2 fields are zero */
      }
      return 0;
    }
    case 1: {
      sc_routine_record_t r;
      if (sc_routine_record_decode(b, n, &r) != SC_OK) return 0;
      if (sc_routine_record_encode(&r, out, sizeof out, &len) != SC_OK) abort();
      if (len != n || memcmp(out, b, n) != 0) abort();
      return 0;
    }
    case 2:
    case 3: {
      const int rev = which == 3;
      sc_routine_opt_t o;
      if (sc_routine_opt_decode(b, n, rev, &o) != SC_OK) return 0;
      if (sc_routine_opt_encode(&o, rev, out, sizeof out, &len) != SC_OK) abort();
      if (len != n || memcmp(out, b, n) != 0) abort();
      return 0;
    }
    case 4: {
      sc_q10_22_t fb[SC_AXES];
      if (sc_field_bias_record_decode(b, n, fb) != SC_OK) return 0;
      if (sc_field_bias_record_encode(fb, out, sizeof out, &len) != SC_OK) abort();
      if (len != n || memcmp(out, b, n) != 0) abort();
      return 0;
    }
    case 5: {
      sc_stream_config_t c;
      if (sc_stream_config_decode(b, n, &c) != SC_OK) return 0;
      if (sc_stream_config_encode(&c, out, sizeof out, &len) != SC_OK) abort();
      if (len != n || memcmp(out, b, n) != 0) abort();
      return 0;
    }
    default: {
      if (n != SC_STREAM_FRAMES * 8u) return 0;
      uint8_t fr[SC_STREAM_FRAMES][8], back[SC_STREAM_FRAMES][8];
      memcpy(fr, b, sizeof fr);
      sc_stream_set_t s;
      if (sc_stream_set_decode((const uint8_t(*)[8])fr, &s) != SC_OK) return 0;
      sc_stream_set_encode(&s, back);
      if (memcmp(fr, back, sizeof fr) != 0) abort();
      (void)sc_nrc_name(b[0]);
      return 0;
    }
  }
}
