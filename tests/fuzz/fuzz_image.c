/* libFuzzer harness: the parameter image decoder (common/src/image.c). Any input must decode
 * without reading outside the buffer; a version 2 image that decodes must re-encode to the very
 * same bytes (the image read back from a device is byte-identical to the one written), a
 * version 1 image to version 2 with the same bytes 8..299 (docs/image.md). */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "sc/image.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  sc_cal_t cal;
  if (sc_image_decode(data, size, &cal) != SC_OK) return 0;
  if (sc_cal_validate(&cal) != SC_OK) abort();
  uint8_t buf[SC_IMAGE_SIZE];
  size_t len = 0;
  if (sc_image_encode(&cal, buf, sizeof buf, &len) != SC_OK) abort();
  if (sc_image_version(data, size) == 1u) {
    if (size != SC_IMAGE_V1_SIZE || len != SC_IMAGE_SIZE || memcmp(buf + 8, data + 8, 292) != 0)
      abort();
    return 0;
  }
  if (len != size || memcmp(buf, data, len) != 0) abort();
  return 0;
}
