/* strapcal — double <-> fixed-point conversion with range checks. See sc/fixed.h.
 * No libm: powers of two are built by exact multiplications, so the code also links into the
 * firmware without a math library. */
#include "sc/fixed.h"

double sc_fix_lsb(int frac_bits) {
  double v = 1.0;
  for (int i = 0; i < frac_bits; ++i) v *= 0.5;
  for (int i = 0; i > frac_bits; --i) v *= 2.0;
  return v;
}

static double sc_pow2(int e) { return sc_fix_lsb(-e); }

sc_status_t sc_fix_from_double(double value, int frac_bits, int32_t *out) {
  if (out == 0) return SC_ERR_ARG;
  /* NaN fails every comparison; infinities fail the range test below. */
  if (!(value == value) || value - value != 0.0) return SC_ERR_NOT_FINITE;
  double scaled = value * sc_pow2(frac_bits); /* exact: a power-of-two scaling */
  /* Round half away from zero, then check against the int32 range. */
  double r = (scaled >= 0.0) ? scaled + 0.5 : scaled - 0.5;
  if (!(r > -2147483649.0 && r < 2147483648.0)) return SC_ERR_RANGE;
  /* Truncation toward zero of r is the rounded value; the cast is in range here. */
  int32_t q = (int32_t)r;
  *out = q;
  return SC_OK;
}

double sc_fix_to_double(int32_t raw, int frac_bits) { return (double)raw * sc_fix_lsb(frac_bits); }
