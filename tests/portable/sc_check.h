/* strapcal — a minimal C test harness for tests that run both natively and on the emulated
 * Cortex-M4 (GoogleTest needs a hosted C++ runtime). A test program's exit status is its number
 * of failed checks. The platform supplies sc_check_out(). */
#ifndef SC_CHECK_H
#define SC_CHECK_H

#include <stdint.h>

void sc_check_out(const char *s);    /* platform: write a string */
void sc_check_out_i64(int64_t v);    /* platform: write a decimal */
void sc_check_out_hex32(uint32_t v); /* platform: write 0x%08x */

extern int sc_check_failures;
extern int sc_check_count;

void sc_check_fail(const char *file, int line, const char *what);
/* Print "name: N checks, F failed" and return F (for main's return). */
int sc_check_report(const char *name);

#define SC_CHECK(cond)                                     \
  do {                                                     \
    ++sc_check_count;                                      \
    if (!(cond)) sc_check_fail(__FILE__, __LINE__, #cond); \
  } while (0)

#define SC_CHECK_EQ_U32(a, b)                                    \
  do {                                                           \
    const uint32_t sc_a_ = (uint32_t)(a), sc_b_ = (uint32_t)(b); \
    ++sc_check_count;                                            \
    if (sc_a_ != sc_b_) {                                        \
      sc_check_fail(__FILE__, __LINE__, #a " == " #b);           \
      sc_check_out("  got ");                                    \
      sc_check_out_hex32(sc_a_);                                 \
      sc_check_out(" want ");                                    \
      sc_check_out_hex32(sc_b_);                                 \
      sc_check_out("\n");                                        \
    }                                                            \
  } while (0)

#endif /* SC_CHECK_H */
