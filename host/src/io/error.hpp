// strapcal host — the error type of the host library. C status codes and library errors are
// turned into sc::Error at the boundary; the CLI prints what() as one line and exits with the
// status of the error's code (exit_status below; the table is in README.md, "Exit status").
// The message is for people, the code for programs and tests.
#pragma once

#include <stdexcept>
#include <string>

#include "sc/status.h"

namespace sc {

// What kind of failure an error is. The values are the exit statuses of `strapcal`.
enum class ErrorCode : int {
  BadInput = 1,       // an argument or an input file's content is refused (the default)
  Internal = 2,       // a bug, or a library failing where it should not
  NotObservable = 3,  // the session cannot determine what was asked (poses, motions, rank)
  Rejected = 4,       // a result fails its quality checks (fit refusals; --force overrides)
  DeviceRefused = 5,  // the sensor answered with a negative response, or holds another image
  Io = 6,             // a file could not be opened, read, written or renamed
  Transport = 7,      // no answer from the sensor, a timeout, a bus or link failure
};

// Short lower-case name of a code ("bad input", "device refused").
inline const char *error_code_name(ErrorCode c) {
  switch (c) {
    case ErrorCode::BadInput: return "bad input";
    case ErrorCode::Internal: return "internal error";
    case ErrorCode::NotObservable: return "not observable";
    case ErrorCode::Rejected: return "rejected";
    case ErrorCode::DeviceRefused: return "device refused";
    case ErrorCode::Io: return "I/O error";
    case ErrorCode::Transport: return "transport";
  }
  return "unknown";
}

// The exit status of `strapcal` for an error of this code.
inline int exit_status(ErrorCode c) { return static_cast<int>(c); }

// Text from a file (a topic, format or parameter name in an error or a listing) made safe for
// a terminal: control bytes (ESC, CR, LF, ... below 0x20, and DEL) become \xHH, so a name can
// neither move the cursor, rewrite a line nor forge one. keep_newlines keeps '\n' (for
// multi-line text the tool wrote itself, such as a listing). Other bytes (UTF-8) are kept.
inline std::string printable(const std::string &s, bool keep_newlines = false) {
  static const char *hex = "0123456789abcdef";
  std::string out;
  out.reserve(s.size());
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if ((c >= 0x20 && c != 0x7F) || (keep_newlines && c == '\n')) {
      out += ch;
    } else {
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 0xF];
    }
  }
  return out;
}

class Error : public std::runtime_error {
 public:
  // Most errors are refusals of what the user gave: BadInput unless a code is named.
  explicit Error(const std::string &what) : Error(ErrorCode::BadInput, what) {}
  Error(ErrorCode code, const std::string &what) : std::runtime_error(what), code_(code) {}
  ErrorCode code() const { return code_; }

 private:
  ErrorCode code_;
};

// Throws sc::Error("<context>: <status text>") unless st == SC_OK. The C status codes that
// check() sees come from validating or converting input (ranges, formats, CRCs): BadInput
// unless the caller names another code.
inline void check(sc_status_t st, const std::string &context,
                  ErrorCode code = ErrorCode::BadInput) {
  if (st != SC_OK) throw Error(code, context + ": " + sc_status_str(st));
}

}  // namespace sc
