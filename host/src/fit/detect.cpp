// strapcal host — static-interval detection (see detect.hpp for the rule).
#include "fit/detect.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "io/error.hpp"

namespace sc::fit {
namespace {

double channel(const Sample &s, int ch) { return ch < 3 ? s.acc[ch] : s.gyr[ch - 3]; }

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

std::string fmt(const char *f, double a) {
  char b[96];
  std::snprintf(b, sizeof b, f, a);
  return b;
}

// Sliding centred window variance of the six channels. Calls out(c, var[6]) for every centre c
// in [h, n - h). Running sums about a reference that is reset (and the sums recomputed exactly)
// every 4096 centres, so rounding cannot accumulate over a long session.
template <class F>
void sliding_variance(const std::vector<Sample> &v, std::size_t w, std::size_t c_begin,
                      std::size_t c_end, F out) {
  const std::size_t h = w / 2;
  double ref[6], s1[6], s2[6], var[6];
  const double inv_n = 1.0 / static_cast<double>(w);
  const double corr = static_cast<double>(w) / static_cast<double>(w - 1);
  for (std::size_t c = c_begin; c < c_end; ++c) {
    if ((c - c_begin) % 4096 == 0) {
      for (int ch = 0; ch < 6; ++ch) {
        ref[ch] = channel(v[c], ch);
        s1[ch] = s2[ch] = 0;
        for (std::size_t i = c - h; i <= c + h; ++i) {
          const double d = channel(v[i], ch) - ref[ch];
          s1[ch] += d;
          s2[ch] += d * d;
        }
      }
    } else {
      for (int ch = 0; ch < 6; ++ch) {
        const double a = channel(v[c + h], ch) - ref[ch];
        const double b = channel(v[c - h - 1], ch) - ref[ch];
        s1[ch] += a - b;
        s2[ch] += a * a - b * b;
      }
    }
    for (int ch = 0; ch < 6; ++ch) {
      const double m = s1[ch] * inv_n;
      var[ch] = std::max(0.0, (s2[ch] * inv_n - m * m) * corr);
    }
    out(c, var);
  }
}

}  // namespace

Detection detect_static(const Session &s) {
  const auto &v = s.samples;
  const std::size_t n = v.size();
  Detection d;
  if (n < 100)
    throw Error(s.source + ": too few samples for a calibration (" + std::to_string(n) +
                "; a session needs an initial rest and many poses)");
  std::vector<double> dts;
  dts.reserve(std::min<std::size_t>(n, 20001));
  const std::size_t stride = std::max<std::size_t>(1, n / 20000);
  for (std::size_t i = 1; i < n; i += stride) dts.push_back(v[i].t_s - v[i - 1].t_s);
  d.dt_s = median(dts);
  if (!(d.dt_s > 0)) throw Error(s.source + ": time does not increase");
  d.rate_hz = 1.0 / d.dt_s;
  std::size_t w = static_cast<std::size_t>(std::lround(0.2 * d.rate_hz));
  w = std::max<std::size_t>(w, 11);
  if (w % 2 == 0) ++w;
  d.window = w;
  d.window_s = static_cast<double>(w) * d.dt_s;
  const std::size_t h = w / 2;
  const double t0 = v.front().t_s;
  // Noise of the initial rest: median window variance over the first kNoiseWindowS.
  std::size_t c_noise_end = h;
  while (c_noise_end < n - h && v[c_noise_end].t_s - t0 < kNoiseWindowS) ++c_noise_end;
  if (c_noise_end <= h + 1 || n < w + 2)
    throw Error(s.source + ": session too short for the detector window");
  std::vector<double> wv[6];
  sliding_variance(v, w, h, c_noise_end, [&](std::size_t, const double *var) {
    for (int ch = 0; ch < 6; ++ch) wv[ch].push_back(var[ch]);
  });
  const bool lsb_a = s.acc_unit == AccUnit::Lsb, lsb_g = s.gyr_unit == GyrUnit::Lsb;
  double nv[6];
  for (int ch = 0; ch < 6; ++ch) {
    nv[ch] = median(wv[ch]);
    const bool lsb = ch < 3 ? lsb_a : lsb_g;
    // Floor: quantisation (1/12 count^2) for counts; for physical columns a tiny relative floor
    // so that noiseless data does not make every window "moving".
    const double floor_v = lsb ? 1.0 / 12.0 : 1e-30;
    nv[ch] = std::max(nv[ch], floor_v);
    (ch < 3 ? d.acc_var[ch] : d.gyr_var[ch - 3]) = nv[ch];
  }
  d.threshold_factor =
      std::max(2.0, 1.0 + 8.0 * std::sqrt(2.0 / (3.0 * static_cast<double>(w - 1))));

  std::vector<unsigned char> stat(n, 0);
  sliding_variance(v, w, h, n - h, [&](std::size_t c, const double *var) {
    double sa = 0, sg = 0;
    for (int ch = 0; ch < 3; ++ch) sa += var[ch] / nv[ch];
    for (int ch = 3; ch < 6; ++ch) sg += var[ch] / nv[ch];
    stat[c] = (sa / 3.0 <= d.threshold_factor && sg / 3.0 <= d.threshold_factor) ? 1 : 0;
  });
  // The first and last h samples take the state of the nearest full window.
  for (std::size_t i = 0; i < h; ++i) stat[i] = stat[h];
  for (std::size_t i = n - h; i < n; ++i) stat[i] = stat[n - h - 1];

  const std::size_t min_len = static_cast<std::size_t>(std::ceil(kMinPoseS * d.rate_hz));
  for (std::size_t i = 0; i < n;) {
    if (!stat[i]) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < n && stat[j]) ++j;
    // Trim half a window at both ends: the detector window straddles a motion's slow tail.
    const std::size_t a = i == 0 ? i : i + h, b = j == n ? j : j - h;
    if (b > a && b - a >= min_len) d.statics.push_back({a, b});
    i = j;
  }
  if (d.statics.empty() || v[d.statics[0].first].t_s - t0 > 0.5 + d.window_s ||
      v[d.statics[0].last - 1].t_s - v[d.statics[0].first].t_s < kMinInitialRestS) {
    const double found = d.statics.empty() || d.statics[0].first > w
                             ? 0.0
                             : v[d.statics[0].last - 1].t_s - v[d.statics[0].first].t_s;
    throw Error(s.source +
                ": no initial rest: a session must start with the sensor at rest for "
                "at least " +
                fmt("%.0f s", kMinInitialRestS) + " (found " + fmt("%.1f s", found) + ")");
  }

  // Gyro rails: an axis whose extreme value is a rail (below), far (> 100 rest sigmas) from the
  // rest mean, is saturated where it holds that value.
  d.gyr_saturated.assign(n, 0);
  for (int ax = 0; ax < 3; ++ax) {
    double mx = v[0].gyr[ax], mn = mx, rest = 0;
    for (const auto &smp : v) {
      mx = std::max(mx, smp.gyr[ax]);
      mn = std::min(mn, smp.gyr[ax]);
    }
    for (std::size_t i = d.statics[0].first; i < d.statics[0].last; ++i) rest += v[i].gyr[ax];
    rest /= static_cast<double>(d.statics[0].last - d.statics[0].first);
    const double sig = std::sqrt(nv[3 + ax]);
    for (double ext : {mx, mn}) {
      if (std::abs(ext - rest) < 100 * sig) continue;
      // Counts: a rail is the end of a two's-complement range, 2^k - 1 or -2^k (k >= 7), held
      // for >= 2 samples. Physical columns: the same value held for >= 5 samples (noisy data
      // never repeats exactly unless clipped).
      std::size_t need = 5;
      if (lsb_g) {
        const double m = ext > 0 ? ext + 1 : -ext;
        const double l2 = std::log2(m);
        if (!(m >= 128 && std::abs(l2 - std::round(l2)) < 1e-12)) continue;
        need = 2;
      }
      std::size_t run = 0;
      for (std::size_t i = 0; i < n; ++i) {
        run = v[i].gyr[ax] == ext ? run + 1 : 0;
        if (run == need)
          for (std::size_t k = i + 1 - need; k <= i; ++k) d.gyr_saturated[k] = 1;
        else if (run > need)
          d.gyr_saturated[i] = 1;
      }
    }
  }
  for (auto f : d.gyr_saturated) d.n_saturated += f;
  return d;
}

}  // namespace sc::fit
