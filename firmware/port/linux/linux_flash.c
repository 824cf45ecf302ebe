/* strapcal-device — NOR flash emulated in a file.
 *
 * The same rules as the MCU's flash (sc/port.h): erase sets a sector to 0xFF, program only
 * clears bits in prog_unit-aligned units and refuses (changing nothing) a unit that would need
 * a 0 -> 1 transition. The file is the flash's content byte for byte; every erase or program is
 * written through with pwrite + fdatasync before the call returns, so killing the simulator
 * at any moment leaves the file exactly as a power cut would leave the chip: every completed
 * operation is there, nothing else.
 */
#include "linux_flash.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static sc_status_t sc_lf_write_through(sc_linux_flash_t *f, uint32_t addr, uint32_t len) {
  uint32_t done = 0;
  while (done < len) {
    const ssize_t n = pwrite(f->fd, f->mem + addr + done, len - done, (off_t)(addr + done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      fprintf(stderr, "strapcal-device: flash file write failed: %s\n", strerror(errno));
      return SC_ERR_FLASH;
    }
    done += (uint32_t)n;
  }
  if (fdatasync(f->fd) != 0) {
    fprintf(stderr, "strapcal-device: flash file sync failed: %s\n", strerror(errno));
    return SC_ERR_FLASH;
  }
  return SC_OK;
}

typedef struct {
  sc_linux_flash_t *f;
  uint32_t sector_size, sector_count, prog_unit;
} sc_lf_ctx_t;

static sc_lf_ctx_t sc_lf_ctx;

static sc_status_t sc_lf_read(void *ctx, uint32_t addr, uint8_t *buf, uint32_t len) {
  const sc_lf_ctx_t *c = (const sc_lf_ctx_t *)ctx;
  if (buf == NULL || addr > c->f->size || len > c->f->size - addr) return SC_ERR_ARG;
  memcpy(buf, c->f->mem + addr, len);
  return SC_OK;
}

static sc_status_t sc_lf_erase(void *ctx, uint32_t sector) {
  const sc_lf_ctx_t *c = (const sc_lf_ctx_t *)ctx;
  if (sector >= c->sector_count) return SC_ERR_ARG;
  const uint32_t addr = sector * c->sector_size;
  memset(c->f->mem + addr, 0xFF, c->sector_size);
  c->f->erase_count++;
  return sc_lf_write_through(c->f, addr, c->sector_size);
}

static sc_status_t sc_lf_program(void *ctx, uint32_t addr, const uint8_t *buf, uint32_t len) {
  const sc_lf_ctx_t *c = (const sc_lf_ctx_t *)ctx;
  if (buf == NULL || addr % c->prog_unit != 0 || len % c->prog_unit != 0) return SC_ERR_ARG;
  if (addr > c->f->size || len > c->f->size - addr) return SC_ERR_ARG;
  /* Unit by unit, as the flash controller does: a unit needing a 0 -> 1 transition fails and
   * is left unchanged; the units before it stay programmed. */
  for (uint32_t u = 0; u < len; u += c->prog_unit) {
    uint8_t *dst = c->f->mem + addr + u;
    for (uint32_t i = 0; i < c->prog_unit; ++i)
      if ((uint8_t)(~dst[i] & buf[u + i]) != 0) {
        if (u > 0) (void)sc_lf_write_through(c->f, addr, u);
        return SC_ERR_FLASH;
      }
    for (uint32_t i = 0; i < c->prog_unit; ++i) dst[i] &= buf[u + i];
  }
  c->f->program_count++;
  return sc_lf_write_through(c->f, addr, len);
}

int sc_linux_flash_open(sc_linux_flash_t *f, const char *path, uint32_t sector_size,
                        uint32_t sector_count, uint32_t prog_unit, sc_flash_t *out) {
  memset(f, 0, sizeof *f);
  f->fd = -1;
  if (sector_size == 0 || sector_count == 0 || (prog_unit != 4 && prog_unit != 8) ||
      sector_size % prog_unit != 0 || (uint64_t)sector_size * sector_count > 64u * 1024 * 1024) {
    fprintf(stderr, "strapcal-device: invalid flash geometry %u x %u bytes, unit %u\n",
            sector_count, sector_size, prog_unit);
    return 1;
  }
  f->size = sector_size * sector_count;
  f->fd = open(path, O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (f->fd < 0) {
    fprintf(stderr, "strapcal-device: cannot open flash file %s: %s\n", path, strerror(errno));
    return 1;
  }
  struct stat st;
  if (fstat(f->fd, &st) != 0) {
    fprintf(stderr, "strapcal-device: cannot stat %s: %s\n", path, strerror(errno));
    close(f->fd);
    return 1;
  }
  f->mem = (uint8_t *)malloc(f->size);
  if (f->mem == NULL) {
    fprintf(stderr, "strapcal-device: out of memory\n");
    close(f->fd);
    return 1;
  }
  if (st.st_size == 0) {
    /* A new chip comes erased. */
    memset(f->mem, 0xFF, f->size);
    if (sc_lf_write_through(f, 0, f->size) != SC_OK) {
      sc_linux_flash_close(f);
      return 1;
    }
  } else if ((uint64_t)st.st_size != f->size) {
    fprintf(stderr,
            "strapcal-device: flash file %s has %lld bytes, expected %u (%u sectors of %u): "
            "delete it or pass the geometry it was made with\n",
            path, (long long)st.st_size, f->size, sector_count, sector_size);
    sc_linux_flash_close(f);
    return 1;
  } else {
    uint32_t done = 0;
    while (done < f->size) {
      const ssize_t n = pread(f->fd, f->mem + done, f->size - done, (off_t)done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        fprintf(stderr, "strapcal-device: cannot read flash file %s\n", path);
        sc_linux_flash_close(f);
        return 1;
      }
      done += (uint32_t)n;
    }
  }
  sc_lf_ctx.f = f;
  sc_lf_ctx.sector_size = sector_size;
  sc_lf_ctx.sector_count = sector_count;
  sc_lf_ctx.prog_unit = prog_unit;
  out->sector_size = sector_size;
  out->sector_count = sector_count;
  out->prog_unit = prog_unit;
  out->read = sc_lf_read;
  out->erase = sc_lf_erase;
  out->program = sc_lf_program;
  out->ctx = &sc_lf_ctx;
  return 0;
}

void sc_linux_flash_close(sc_linux_flash_t *f) {
  if (f->fd >= 0) {
    (void)fsync(f->fd);
    close(f->fd);
  }
  free(f->mem);
  f->mem = NULL;
  f->fd = -1;
}
