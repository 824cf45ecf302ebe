/* Links the installed core: CRC-32C (common) and SHA-256 (firmware core) of known vectors. */
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "sc/crc32c.h"
#include "sc/sha256.h"

int main(void) {
  const uint8_t check[] = "123456789";
  const uint32_t crc = sc_crc32c(check, 9u);
  uint8_t d[SC_SHA256_DIGEST_LEN];
  sc_sha256((const uint8_t *)"abc", 3u, d);
  /* SHA-256("abc") begins ba7816bf (FIPS 180-2, appendix B.1); CRC-32C("123456789") = e3069283. */
  const int ok = crc == 0xe3069283u && d[0] == 0xba && d[1] == 0x78 && d[2] == 0x16 && d[3] == 0xbf;
  printf("consumer: crc32c %08x, sha256 %02x%02x%02x%02x...: %s\n", (unsigned)crc, d[0], d[1], d[2],
         d[3], ok ? "ok" : "WRONG");
  return ok ? 0 : 1;
}
