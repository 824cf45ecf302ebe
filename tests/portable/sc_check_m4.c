/* strapcal — sc_check output on the emulated Cortex-M4 (semihosting). */
#include "sc_check.h"
#include "sc_m4_rt.h"

void sc_check_out(const char *s) { sc_m4_puts(s); }
void sc_check_out_i64(int64_t v) { sc_m4_put_i64(v); }
void sc_check_out_hex32(uint32_t v) { sc_m4_put_hex32(v); }
