// strapcal host — time quality and the gap policy (time_quality.hpp).
#include "io/time_quality.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "io/text_scan.hpp"

namespace sc {

double default_max_gap_s(double step_s) {
  return std::max(kMaxGapDefault_s, kMaxGapMinSteps * step_s);
}

TimeQuality measure_time_quality(const std::vector<double> &t, double max_gap_s,
                                 std::size_t *first_long_gap) {
  TimeQuality q;
  if (first_long_gap) *first_long_gap = SIZE_MAX;
  const double h = text::median_step(t);
  q.step_s = h;
  q.rate_hz = h > 0 ? 1.0 / h : 0.0;
  q.max_gap_s = max_gap_s > 0 ? max_gap_s : default_max_gap_s(h);
  if (!(h > 0)) return q;
  double s2 = 0;
  std::size_t n = 0;
  for (std::size_t i = 1; i < t.size(); ++i) {
    const double dt = t[i] - t[i - 1];
    if (dt > kGapStepFactor * h) {
      ++q.gaps;
      q.longest_gap_s = std::max(q.longest_gap_s, dt);
      // Samples missing in the gap, at least 1; in double, since a time of 1e300 s in a file
      // makes dt / h too large for std::lround (the count is capped at 1e15).
      const double missing = std::min(1e15, std::max(1.0, std::round(dt / h) - 1));
      q.dropped += static_cast<std::size_t>(missing);
      if (dt > q.max_gap_s && first_long_gap && *first_long_gap == SIZE_MAX) *first_long_gap = i;
    } else {
      const double d = dt - h;
      s2 += d * d;
      ++n;
      q.jitter_max_s = std::max(q.jitter_max_s, std::abs(d));
    }
  }
  q.jitter_rms_s = n > 0 ? std::sqrt(s2 / static_cast<double>(n)) : 0.0;
  return q;
}

TimeQuality measure_time_quality(const Session &s, double max_gap_s, std::size_t *first_long_gap) {
  std::vector<double> t(s.samples.size());
  for (std::size_t i = 0; i < t.size(); ++i) t[i] = s.samples[i].t_s;
  return measure_time_quality(t, max_gap_s, first_long_gap);
}

TimeQuality stated_rate_quality(double rate_hz) {
  TimeQuality q;
  q.from_rate = true;
  q.rate_hz = rate_hz;
  q.step_s = 1.0 / rate_hz;
  q.max_gap_s = default_max_gap_s(q.step_s);
  return q;
}

namespace {
// Seconds as the shortest readable unit: "0.4 ms", "2.5 s", "12 us".
std::string dur(double s) {
  char b[48];
  const double a = std::abs(s);
  if (a < 1e-9)  // rounding of the time arithmetic, not jitter
    std::snprintf(b, sizeof b, "%s", a == 0 ? "0 s" : "< 1 ns");
  else if (a < 1e-3)
    std::snprintf(b, sizeof b, "%.3g us", s * 1e6);
  else if (a < 1)
    std::snprintf(b, sizeof b, "%.3g ms", s * 1e3);
  else
    std::snprintf(b, sizeof b, "%.4g s", s);
  return b;
}
}  // namespace

std::string describe(const TimeQuality &q) {
  char b[320];
  if (q.from_rate) {
    std::snprintf(b, sizeof b, "rate %.6g Hz as stated (no time column: jitter and gaps unknown)",
                  q.rate_hz);
    return b;
  }
  std::snprintf(b, sizeof b, "rate %.6g Hz (median step %s), jitter rms %s max %s, ", q.rate_hz,
                dur(q.step_s).c_str(), dur(q.jitter_rms_s).c_str(), dur(q.jitter_max_s).c_str());
  std::string out = b;
  if (q.gaps == 0) return out + "no gaps";
  std::snprintf(b, sizeof b, "%zu gap%s (longest %s), about %zu sample%s dropped", q.gaps,
                q.gaps == 1 ? "" : "s", dur(q.longest_gap_s).c_str(), q.dropped,
                q.dropped == 1 ? "" : "s");
  return out + b;
}

std::string long_gap_message(double gap_s, const TimeQuality &q) {
  const double missing = q.step_s > 0 ? std::round(gap_s / q.step_s) - 1 : 0;  // may be 1e300
  return "gap of " + text::fmt_num(gap_s) + " s before this row (about " + text::fmt_num(missing) +
         " samples missing at the median step of " + text::fmt_num(q.step_s) +
         " s; longer than the limit of " + text::fmt_num(q.max_gap_s) +
         " s, across which a motion cannot be integrated; --max-gap-s accepts longer gaps)";
}

}  // namespace sc
