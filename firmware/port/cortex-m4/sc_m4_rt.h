/* strapcal — Cortex-M4 bare-metal runtime for QEMU (netduinoplus2): reset, semihosting output
 * and exit. Used by the firmware image and by the on-target test and benchmark runners. */
#ifndef SC_M4_RT_H
#define SC_M4_RT_H

#include <stdint.h>

/* Exit code of a HardFault (distinct from any test failure count). */
#define SC_M4_EXIT_HARDFAULT 250

void sc_m4_puts(const char *s);   /* semihosting SYS_WRITE0 (QEMU writes it to stderr) */
void sc_m4_put_u32(uint32_t v);   /* decimal */
void sc_m4_put_i32(int32_t v);    /* decimal */
void sc_m4_put_i64(int64_t v);    /* decimal */
void sc_m4_put_hex32(uint32_t v); /* 0x%08x */
void sc_m4_exit(int code) __attribute__((noreturn)); /* SYS_EXIT_EXTENDED: exact exit code */

#endif /* SC_M4_RT_H */
