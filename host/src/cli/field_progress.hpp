// strapcal host — what `zero` and `reversal` show while the device measures (transport/ops.hpp
// RoutineOptions::progress): on a terminal, one line rewritten once a second; otherwise (a log,
// a pipe) a line every 10 s, so that a long window is not silent and a log is not flooded.
#pragma once

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <functional>

namespace sc::cli {

inline std::function<void(int, int, double)> field_progress(double window_s) {
  const bool tty = isatty(fileno(stderr)) != 0;
  return [tty, window_s](int pose, int total, double elapsed_s) {
    if (elapsed_s < 0) {
      if (tty) std::fputc('\n', stderr);
      return;
    }
    const long t = std::lround(elapsed_s);
    if (!tty && t % 10 != 0) return;
    std::fprintf(stderr, "%smeasuring pose %d of %d: %ld s (window %.0f s of device time)%s",
                 tty ? "\r" : "", pose, total, t, window_s, tty ? "" : "\n");
    std::fflush(stderr);
  };
}

}  // namespace sc::cli
