// strapcal host — a number read from a file as an integer of type T without undefined
// behaviour: NaN gives 0, values beyond T's range its limit (a cast of 1.8e19 to uint64 or of
// 1e10 to uint32 is undefined in C++; found by fuzz_dataflash and fuzz_ulog).
#pragma once

#include <cmath>
#include <limits>

namespace sc {

template <class T>
T saturate_cast(double v) {
  if (std::isnan(v)) return T{0};
  constexpr double lo = static_cast<double>(std::numeric_limits<T>::lowest());
  constexpr double hi =
      static_cast<double>(std::numeric_limits<T>::max());  // rounds up for 64 bits
  if (v <= lo) return std::numeric_limits<T>::lowest();
  if (v >= hi) return std::numeric_limits<T>::max();
  return static_cast<T>(v);
}

}  // namespace sc
