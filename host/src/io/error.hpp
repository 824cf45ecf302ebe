// strapcal host — the error type of the host library. C status codes and library errors are
// turned into sc::Error at the boundary; the CLI prints what() as one line and exits non-zero.
#pragma once

#include <stdexcept>
#include <string>

#include "sc/status.h"

namespace sc {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string &what) : std::runtime_error(what) {}
};

// Throws sc::Error("<context>: <status text>") unless st == SC_OK.
inline void check(sc_status_t st, const std::string &context) {
  if (st != SC_OK) throw Error(context + ": " + sc_status_str(st));
}

}  // namespace sc
