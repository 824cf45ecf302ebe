/* strapcal — names of the internal status codes. */
#include "sc/status.h"

const char *sc_status_str(sc_status_t st) {
  switch (st) {
    case SC_OK: return "ok";
    case SC_ERR_ARG: return "invalid argument";
    case SC_ERR_RANGE: return "value out of the range of its format";
    case SC_ERR_NOT_FINITE: return "value not finite (NaN or infinity)";
    case SC_ERR_MAGIC: return "wrong magic number";
    case SC_ERR_VERSION: return "unsupported format version";
    case SC_ERR_LENGTH: return "wrong length";
    case SC_ERR_CRC: return "CRC mismatch";
    case SC_ERR_FIELD: return "field out of its allowed range";
    case SC_ERR_BUF: return "buffer too small";
    case SC_ERR_STATE: return "not allowed in the current state";
    case SC_ERR_BUSY: return "busy";
    case SC_ERR_TIMEOUT: return "timeout";
    case SC_ERR_FLASH: return "flash program/erase/verify failure";
    case SC_ERR_EMPTY: return "nothing stored";
    case SC_ERR_MOTION: return "sensor not stationary";
    case SC_ERR_REJECTED: return "result rejected by its acceptance checks";
    case SC_ERR_UNSUPPORTED: return "term not supported by this firmware build";
  }
  return "unknown status";
}
