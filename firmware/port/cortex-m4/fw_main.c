/* strapcal — the firmware image for the Cortex-M4 port, as run on QEMU's netduinoplus2
 * (STM32F405). It boots the whole device core (compensation, power-cut-safe store, in-field
 * routines, UDS on ISO-TP, I2C target) on a port table and answers one UDS request, so that
 * `arm-none-eabi-size` of this ELF is the real footprint and ctest (m4.fw_boot) shows it runs.
 *
 * What is emulated here and would be a driver on a board: the NOR flash is a RAM array with the
 * same rules as the STM32F4 flash (erase to 0xFF, program 1 -> 0 by words); CAN frames go to a
 * mailbox the test inspects (bxCAN is not emulated by QEMU); time is a counter advanced by the
 * sample loop; entropy mixes SysTick with a counter (QEMU emulates no TRNG; on the board it is
 * the RNG peripheral at 0x50060800). */
#include <stddef.h>
#include <stdint.h>

#include "sc/device.h"
#include "sc/version.h"
#include "sc_m4_rt.h"

int main(void);

#define SC_FW_SECTOR_SIZE 4096u
#define SC_FW_SECTORS 4u

static uint8_t sc_fw_flash[SC_FW_SECTOR_SIZE * SC_FW_SECTORS];
static uint32_t sc_fw_ms;
static uint8_t sc_fw_last_frame[8];
static uint32_t sc_fw_last_id;
static uint32_t sc_fw_frames;
static sc_device_t sc_fw_dev;

static sc_status_t sc_fw_read(void *ctx, uint32_t addr, uint8_t *buf, uint32_t len) {
  (void)ctx;
  if (addr + len > sizeof sc_fw_flash) return SC_ERR_ARG;
  for (uint32_t i = 0; i < len; ++i) buf[i] = sc_fw_flash[addr + i];
  return SC_OK;
}

static sc_status_t sc_fw_erase(void *ctx, uint32_t sector) {
  (void)ctx;
  if (sector >= SC_FW_SECTORS) return SC_ERR_ARG;
  for (uint32_t i = 0; i < SC_FW_SECTOR_SIZE; ++i)
    sc_fw_flash[sector * SC_FW_SECTOR_SIZE + i] = 0xFFu;
  return SC_OK;
}

static sc_status_t sc_fw_program(void *ctx, uint32_t addr, const uint8_t *buf, uint32_t len) {
  (void)ctx;
  if (addr % 4u != 0u || len % 4u != 0u || addr + len > sizeof sc_fw_flash) return SC_ERR_ARG;
  for (uint32_t i = 0; i < len; ++i)
    if ((uint8_t)(buf[i] & ~sc_fw_flash[addr + i]) != 0u) return SC_ERR_FLASH; /* 0 -> 1 */
  for (uint32_t i = 0; i < len; ++i) sc_fw_flash[addr + i] = buf[i];
  return SC_OK;
}

static uint32_t sc_fw_now_ms(void *ctx) {
  (void)ctx;
  return sc_fw_ms;
}

static sc_status_t sc_fw_entropy(void *ctx, uint8_t *buf, uint32_t len) {
  (void)ctx;
  static uint32_t counter = 0x9E3779B9u;
  const volatile uint32_t *systick_val = (const volatile uint32_t *)0xE000E018u;
  for (uint32_t i = 0; i < len; ++i) {
    counter = counter * 1664525u + 1013904223u + *systick_val;
    buf[i] = (uint8_t)(counter >> 24);
  }
  return SC_OK;
}

static sc_status_t sc_fw_can_send(void *ctx, uint32_t id, const uint8_t *data, uint8_t dlc) {
  (void)ctx;
  sc_fw_last_id = id;
  for (uint8_t i = 0; i < 8u; ++i) sc_fw_last_frame[i] = i < dlc ? data[i] : 0u;
  ++sc_fw_frames;
  return SC_OK;
}

int main(void) {
  for (uint32_t s = 0; s < SC_FW_SECTORS; ++s) (void)sc_fw_erase(0, s);
  sc_port_t port = {
      {SC_FW_SECTOR_SIZE, SC_FW_SECTORS, 4u, sc_fw_read, sc_fw_erase, sc_fw_program, 0},
      sc_fw_now_ms,
      sc_fw_entropy,
      sc_fw_can_send,
      0};
  sc_device_config_t cfg;
  sc_device_config_default(&cfg);
  cfg.stream_mode = 0; /* stream off: the only frame expected is the UDS answer */
  if (sc_device_init(&sc_fw_dev, &port, &cfg) != SC_OK) return 1;
  /* One second of samples at rest (200 Hz), then ReadDataByIdentifier F195 as a single frame. */
  const sc_raw_sample_t rest = {{0, 0, 2048}, {0, 0, 0}, 25 << 16};
  for (int i = 0; i < 200; ++i) {
    sc_fw_ms += 5u;
    sc_device_sample(&sc_fw_dev, &rest);
    sc_device_poll(&sc_fw_dev);
  }
  static const uint8_t req[8] = {0x03, 0x22, 0xF1, 0x95, 0xCC, 0xCC, 0xCC, 0xCC};
  sc_device_can_rx(&sc_fw_dev, cfg.can_request_id, req, 8);
  for (int i = 0; i < 10; ++i) {
    sc_fw_ms += 1u;
    sc_device_poll(&sc_fw_dev);
  }
  /* A first frame of the positive response 62 F1 95 "strapcal-fw ..." on the response id. */
  const int ok = sc_fw_frames >= 1u && sc_fw_last_id == cfg.can_response_id &&
                 (sc_fw_last_frame[0] & 0xF0u) == 0x10u && sc_fw_last_frame[2] == 0x62u &&
                 sc_fw_last_frame[3] == 0xF1u && sc_fw_last_frame[4] == 0x95u;
  sc_m4_puts(sc_fw_version());
  sc_m4_puts(ok ? ": device core booted, UDS answered on the M4\n" : ": no UDS answer\n");
  return ok ? 0 : 2;
}
