// strapcal host — the one formatter of numbers in text: printf_line, a printf-formatted piece
// of text (the format checked by the compiler at every call) of at most 511 characters, and
// the two shapes most outputs need, a %g with a given number of significant digits and a %f
// with a given number of decimals. Every room formats through these (no local snprintf
// helpers with a format passed in, which the compiler cannot check).
#pragma once

#include <cmath>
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

// v as "%.<digits>g" writes it; if_not_finite instead when v is NaN or infinite and it is given.
inline std::string g(double v, int digits = 6, const char *if_not_finite = nullptr) {
  if (if_not_finite && !std::isfinite(v)) return if_not_finite;
  return printf_line("%.*g", digits, v);
}

// v as "%.<decimals>f" writes it; if_not_finite instead when v is NaN or infinite and it is given.
inline std::string fixed(double v, int decimals, const char *if_not_finite = nullptr) {
  if (if_not_finite && !std::isfinite(v)) return if_not_finite;
  return printf_line("%.*f", decimals, v);
}

}  // namespace sc::text
