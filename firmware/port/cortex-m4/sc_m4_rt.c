/* strapcal — Cortex-M4 bare-metal runtime: vector table, reset handler, semihosting.
 * newlib's rdimon crt0 does not copy .data under QEMU 7.2, so this reset handler does it. */
#include "sc_m4_rt.h"

#include <stddef.h>

/* Linker-script symbols (stm32f405.ld): only their addresses are meaningful. */
extern uint32_t _estack[], _sidata[], _sdata[], _edata[], _sbss[], _ebss[];
extern int main(void);

void sc_m4_reset(void) __attribute__((noreturn));
void sc_m4_fault(void) __attribute__((noreturn));

/* ARM semihosting call: BKPT 0xAB with the operation in r0 and its argument in r1. */
static uint32_t sc_semihost(uint32_t op, const void *arg) {
  register uint32_t r0 __asm__("r0") = op;
  register const void *r1 __asm__("r1") = arg;
  __asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

void sc_m4_puts(const char *s) { (void)sc_semihost(0x04u, s); }

void sc_m4_put_u32(uint32_t v) {
  char buf[11];
  size_t i = sizeof buf - 1;
  buf[i] = '\0';
  do {
    buf[--i] = (char)('0' + (v % 10u));
    v /= 10u;
  } while (v != 0u);
  sc_m4_puts(&buf[i]);
}

void sc_m4_put_i64(int64_t v) {
  char buf[21];
  size_t i = sizeof buf - 1;
  const int neg = v < 0;
  uint64_t u = neg ? (uint64_t)0 - (uint64_t)v : (uint64_t)v;
  buf[i] = '\0';
  do {
    buf[--i] = (char)('0' + (int)(u % 10u));
    u /= 10u;
  } while (u != 0u);
  if (neg) buf[--i] = '-';
  sc_m4_puts(&buf[i]);
}

void sc_m4_put_i32(int32_t v) { sc_m4_put_i64(v); }

void sc_m4_put_hex32(uint32_t v) {
  static const char digits[] = "0123456789abcdef";
  char buf[11];
  buf[0] = '0';
  buf[1] = 'x';
  for (int i = 0; i < 8; ++i) buf[2 + i] = digits[(v >> (28 - 4 * i)) & 0xFu];
  buf[10] = '\0';
  sc_m4_puts(buf);
}

void sc_m4_exit(int code) {
  /* SYS_EXIT_EXTENDED (0x20) with ADP_Stopped_ApplicationExit passes the exact code. */
  const uint32_t block[2] = {0x20026u, (uint32_t)code};
  (void)sc_semihost(0x20u, block);
  for (;;) {
  }
}

void sc_m4_fault(void) {
  sc_m4_puts("HardFault\n");
  sc_m4_exit(SC_M4_EXIT_HARDFAULT);
}

void sc_m4_reset(void) {
  /* Word counts from the symbols' addresses: the sections are distinct objects to C. */
  const uintptr_t data_words = ((uintptr_t)_edata - (uintptr_t)_sdata) / 4u;
  const uintptr_t bss_words = ((uintptr_t)_ebss - (uintptr_t)_sbss) / 4u;
  for (uintptr_t i = 0; i < data_words; ++i) _sdata[i] = _sidata[i];
  for (uintptr_t i = 0; i < bss_words; ++i) _sbss[i] = 0u;
#if defined(__ARM_FP)
  /* Hard-float builds: enable CP10/CP11 before the first VFP instruction (PM0214 4.6.1). */
  volatile uint32_t *cpacr = (volatile uint32_t *)0xE000ED88u;
  *cpacr |= 0xFu << 20;
  __asm__ volatile("dsb\n\tisb" ::: "memory");
#endif
  sc_m4_exit(main());
}

/* Initial stack pointer, reset, NMI, HardFault, MemManage, BusFault, UsageFault. The table
 * mixes a data address with handler addresses, as the hardware defines it; ISO C has no
 * conversion between function and object pointers, so each handler's is a GNU extension. */
__attribute__((section(".isr_vector"), used)) static const void *const sc_m4_vectors[] = {
    &_estack,
    __extension__(const void *) sc_m4_reset,
    __extension__(const void *) sc_m4_fault,
    __extension__(const void *) sc_m4_fault,
    __extension__(const void *) sc_m4_fault,
    __extension__(const void *) sc_m4_fault,
    __extension__(const void *) sc_m4_fault};
