/* strapcal-device — NOR flash emulated in a file (the rules of sc_flash_t in sc/port.h). */
#ifndef SC_LINUX_FLASH_H
#define SC_LINUX_FLASH_H

#include <stdint.h>

#include "sc/port.h"

typedef struct {
  int fd;
  uint8_t *mem; /* the whole flash, mirrored in RAM; every change is written through */
  uint32_t size;
  uint32_t erase_count;
  uint32_t program_count;
} sc_linux_flash_t;

/* Open (or create, erased to 0xFF) the flash file. An existing file must have exactly
 * sector_size * sector_count bytes. On error prints one line to stderr and returns non-zero. */
int sc_linux_flash_open(sc_linux_flash_t *f, const char *path, uint32_t sector_size,
                        uint32_t sector_count, uint32_t prog_unit, sc_flash_t *out);
void sc_linux_flash_close(sc_linux_flash_t *f);

#endif
