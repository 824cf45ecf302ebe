/* strapcal — firmware identification. */
#include "sc/version.h"

#define SC_STR_(x) #x
#define SC_STR(x) SC_STR_(x)

const char *sc_fw_version(void) {
  return "strapcal-fw " SC_STR(SC_FW_VERSION_MAJOR) "." SC_STR(SC_FW_VERSION_MINOR) "." SC_STR(
      SC_FW_VERSION_PATCH);
}
