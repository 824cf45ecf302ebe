/* strapcal — portable C test harness (see sc_check.h). */
#include "sc_check.h"

int sc_check_failures = 0;
int sc_check_count = 0;

void sc_check_fail(const char *file, int line, const char *what) {
  ++sc_check_failures;
  sc_check_out("FAIL ");
  sc_check_out(file);
  sc_check_out(":");
  sc_check_out_i64(line);
  sc_check_out(": ");
  sc_check_out(what);
  sc_check_out("\n");
}

int sc_check_report(const char *name) {
  sc_check_out(name);
  sc_check_out(": ");
  sc_check_out_i64(sc_check_count);
  sc_check_out(" checks, ");
  sc_check_out_i64(sc_check_failures);
  sc_check_out(" failed\n");
  return sc_check_failures;
}
