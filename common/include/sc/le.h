/* strapcal — little-endian load/store helpers (byte-wise: alignment- and host-order-free). */
#ifndef SC_LE_H
#define SC_LE_H

#include <stdint.h>

static inline void sc_le_put16(uint8_t *p, uint16_t v) {
  p[0] = (uint8_t)(v & 0xFFu);
  p[1] = (uint8_t)(v >> 8);
}
static inline void sc_le_put32(uint8_t *p, uint32_t v) {
  p[0] = (uint8_t)(v & 0xFFu);
  p[1] = (uint8_t)((v >> 8) & 0xFFu);
  p[2] = (uint8_t)((v >> 16) & 0xFFu);
  p[3] = (uint8_t)(v >> 24);
}
static inline uint16_t sc_le_get16(const uint8_t *p) {
  return (uint16_t)((uint16_t)p[0] | (uint16_t)((uint16_t)p[1] << 8));
}
static inline uint32_t sc_le_get32(const uint8_t *p) {
  return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}
/* Two's-complement reinterpretation without implementation-defined conversion. */
static inline int32_t sc_u32_to_i32(uint32_t v) {
  return (v & 0x80000000u) ? (int32_t)(-(int32_t)(~v) - 1) : (int32_t)v;
}
static inline uint32_t sc_i32_to_u32(int32_t v) {
  return (v < 0) ? ~(uint32_t)(-(v + 1)) : (uint32_t)v;
}

#endif /* SC_LE_H */
