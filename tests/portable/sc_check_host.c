/* strapcal — sc_check output for native builds. */
#include <inttypes.h>
#include <stdio.h>

#include "sc_check.h"

void sc_check_out(const char *s) { fputs(s, stdout); }
void sc_check_out_i64(int64_t v) { printf("%" PRId64, v); }
void sc_check_out_hex32(uint32_t v) { printf("0x%08" PRIx32, v); }
