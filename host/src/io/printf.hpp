// strapcal host — one printf-formatted piece of text (the format checked by the compiler at
// every call), at most 511 characters: the line builder of the text outputs.
#pragma once

#include <cstdarg>
#include <cstdio>
#include <string>

namespace sc::text {

inline std::string printf_line(const char *f, ...) __attribute__((format(printf, 1, 2)));
inline std::string printf_line(const char *f, ...) {
  char b[512];
  va_list ap;
  va_start(ap, f);
  std::vsnprintf(b, sizeof b, f, ap);
  va_end(ap);
  return b;
}

}  // namespace sc::text
