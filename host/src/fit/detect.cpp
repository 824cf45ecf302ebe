// strapcal host — static-interval detection (see detect.hpp for the rule). The coarse ellipsoid
// fit lives in detect_ellipsoid.cpp.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "fit/detect.hpp"
#include "io/constants.hpp"
#include "fit/detect_detail.hpp"
#include "io/error.hpp"
#include "io/printf.hpp"

namespace sc::fit {
namespace {
// Standard normal quantile (Acklam's rational approximation, |rel err| < 1.2e-9).
double normal_quantile(double p) {
  static const double a[6] = {-3.969683028665376e+01, 2.209460984245205e+02,
                              -2.759285104469687e+02, 1.383577518672690e+02,
                              -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[5] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                              6.680131188771972e+01, -1.328068155288572e+01};
  static const double c[6] = {-7.784894002430293e-03, -3.223964580411365e-01,
                              -2.400758277161838e+00, -2.549732539343734e+00,
                              4.374664141464968e+00,  2.938163982698783e+00};
  static const double d[4] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                              3.754408661907416e+00};
  p = std::clamp(p, 1e-12, 1 - 1e-12);
  if (p < 0.02425) {
    const double q = std::sqrt(-2 * std::log(p));
    return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
           ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  }
  if (p > 1 - 0.02425) return -normal_quantile(1 - p);
  const double q = p - 0.5, r = q * q;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
         (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
}

}  // namespace

// Quantile p of chi2(nu) / nu (Wilson-Hilferty; within ~1 % for nu >= 10).
double detect_detail::chi2_ratio_quantile(double p, double nu) {
  const double z = normal_quantile(p), a = 2.0 / (9.0 * nu);
  const double t = 1 - a + z * std::sqrt(a);
  return std::max(t * t * t, 1e-6);
}

namespace {

using detect_detail::chi2_ratio_quantile;
using detect_detail::gate_key;
using detect_detail::GateKeys;
using detect_detail::raw_runs;

double channel(const Sample &s, int ch) {
  const double *p = ch < 3 ? s.acc : s.gyr;
  return p[ch % 3];
}

double quantile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  const auto k = static_cast<std::size_t>(
      std::clamp(p * static_cast<double>(v.size() - 1), 0.0, static_cast<double>(v.size() - 1)));
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(k);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// Sliding centred window: calls out(c, var[6], mean[6]) for every stride-th centre c in
// [c_begin, c_end) from c_begin (c_begin >= h, c_end <= n - h). Running sums about a reference
// that is reset (and the sums recomputed exactly) every 4096 centres, so rounding cannot
// accumulate over a long session; the sums step through every centre whatever the stride.
template <class F>
void sliding(const std::vector<Sample> &v, std::size_t w, std::size_t c_begin, std::size_t c_end,
             F out, std::size_t stride = 1) {
  const std::size_t h = w / 2;
  double ref[6], s1[6], s2[6], var[6], mean[6];
  const double inv_n = 1.0 / static_cast<double>(w);
  const double corr = static_cast<double>(w) / static_cast<double>(w - 1);
  std::size_t skip = 0;  // centres until the next one reported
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
    if (skip > 0) {
      --skip;
      continue;
    }
    skip = stride - 1;
    for (int ch = 0; ch < 6; ++ch) {
      const double m = s1[ch] * inv_n;
      var[ch] = std::max(0.0, (s2[ch] * inv_n - m * m) * corr);
      mean[ch] = ref[ch] + m;
    }
    out(c, var, mean);
  }
}

// A window sampled every `stride` centres (pass 1).
struct Probe {
  std::size_t c = 0;
  double var[6] = {0, 0, 0, 0, 0, 0};
  double mean[6] = {0, 0, 0, 0, 0, 0};
};

// Block sums of the accelerometer (for interval means in O(block) per interval).
struct AccSums {
  static constexpr std::size_t kBlock = 64;
  const std::vector<Sample> *v = nullptr;
  Eigen::Vector3d ref = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> cum;  // cum[b] = sum of samples [0, b * kBlock)
  AccSums(const std::vector<Sample> &s, const detect_detail::ExactSums &exact) : v(&s) {
    ref = Eigen::Vector3d(s[0].acc[0], s[0].acc[1], s[0].acc[2]);
    cum.assign(s.size() / kBlock + 1, Eigen::Vector3d::Zero());
    if (exact.ok) {
      // Integers: the loop below sums x - x_0 exactly, to the integer sum(x) - i x_0.
      static_assert(kBlock == detect_detail::ExactSums::kBlock, "the same blocks");
      for (std::size_t b = 0; b < cum.size(); ++b)
        for (int ax = 0; ax < 3; ++ax)
          cum[b][ax] = exact.cum[b][static_cast<std::size_t>(ax)] -
                       static_cast<double>(b * kBlock) * ref[ax];
      return;
    }
    Eigen::Vector3d acc = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (i % kBlock == 0) cum[i / kBlock] = acc;
      acc += Eigen::Vector3d(s[i].acc[0], s[i].acc[1], s[i].acc[2]) - ref;
    }
    if (s.size() % kBlock == 0) cum[s.size() / kBlock] = acc;
  }
  Eigen::Vector3d prefix(std::size_t i) const {  // sum of [0, i)
    const std::size_t b = i / kBlock;
    Eigen::Vector3d r = cum[b];
    for (std::size_t k = b * kBlock; k < i; ++k)
      r += Eigen::Vector3d((*v)[k].acc[0], (*v)[k].acc[1], (*v)[k].acc[2]) - ref;
    return r;
  }
  Eigen::Vector3d mean(const Interval &iv) const {
    return ref + (prefix(iv.last) - prefix(iv.first)) / static_cast<double>(iv.last - iv.first);
  }
};

// Smallest positive step between consecutive values of each channel (its quantisation, for
// physical columns written from counts); 0 when the channel never changes. One pass for the six
// (a pass over a 1 kHz hour's samples streams 218 MB; issue 30).
void min_steps(const std::vector<Sample> &v, double out[6]) {
  double m[6];
  for (double &x : m) x = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < v.size(); ++i)
    for (int ch = 0; ch < 6; ++ch) {
      const double d = std::abs(channel(v[i], ch) - channel(v[i - 1], ch));
      if (d > 0 && d < m[ch]) m[ch] = d;
    }
  for (int ch = 0; ch < 6; ++ch) out[ch] = std::isfinite(m[ch]) ? m[ch] : 0.0;
}

// Scores the intervals of a candidate: coarse ellipsoid through their accelerometer means
// (weighted by their sample counts), distinct orientations, and the reduced chi of the
// ellipsoid residuals against the white-noise sigma of each mean (acc_var: per-sample noise).
void score_candidate(const std::vector<Interval> &iv, const AccSums &sums, double dt_s,
                     const double acc_var[3], ThresholdCandidate &c, CoarseEllipsoid *ell_out) {
  c.n_intervals = iv.size();
  c.static_s = 0;
  std::vector<Eigen::Vector3d> means;
  std::vector<double> counts;
  means.reserve(iv.size());
  for (const auto &x : iv) {
    means.push_back(sums.mean(x));
    counts.push_back(static_cast<double>(x.last - x.first));
    c.static_s += static_cast<double>(x.last - x.first) * dt_s;
  }
  const CoarseEllipsoid e = coarse_ellipsoid(means, counts);
  std::vector<Eigen::Vector3d> dirs;
  dirs.reserve(means.size());
  for (const auto &m : means) dirs.push_back(e.ok ? e.direction(m) : m.normalized());
  c.n_orientations = count_distinct_directions(dirs);
  c.score = std::numeric_limits<double>::infinity();
  if (e.ok && means.size() > 9) {
    double chi2 = 0;
    for (std::size_t k = 0; k < means.size(); ++k) {
      const Eigen::Vector3d u = e.m * (means[k] - e.bias);
      const Eigen::Vector3d g = e.m.transpose() * u.normalized();  // d r / d x
      double var = 0;
      for (int a = 0; a < 3; ++a) var += g[a] * g[a] * acc_var[a];
      const double r = u.norm() - 1;
      chi2 += r * r * counts[k] / var;
    }
    c.score = std::sqrt(chi2 / static_cast<double>(means.size() - 9));
  }
  c.eligible = e.ok && c.n_orientations >= kMinOrientations && iv.size() >= 10;
  if (ell_out) *ell_out = e;
}

}  // namespace

std::size_t count_distinct_directions(const std::vector<Eigen::Vector3d> &unit_dirs,
                                      double min_sep_deg) {
  const double cos_sep = std::cos(min_sep_deg * kPi / 180.0);
  std::vector<Eigen::Vector3d> kept;
  for (const auto &d : unit_dirs) {
    if (!d.allFinite()) continue;
    bool dup = false;
    for (const auto &e : kept)
      if (d.dot(e) > cos_sep) dup = true;
    if (!dup) kept.push_back(d);
  }
  return kept.size();
}

namespace {

// Per-sample noise variance nv of every channel from the quietest pass-1 windows, floored at the
// channel's quantisation (floor_var).
void probe_noise(const std::vector<Sample> &v, const std::vector<Probe> &probes, double nu,
                 bool lsb_a, bool lsb_g, double nv[6], double floor_var[6]) {
  const double cut_1 = chi2_ratio_quantile(0.999, nu);
  double steps[6] = {1, 1, 1, 1, 1, 1};
  if (!lsb_a || !lsb_g) min_steps(v, steps);
  for (int ch = 0; ch < 6; ++ch) {
    const bool lsb = ch < 3 ? lsb_a : lsb_g;
    const double step = lsb ? 1.0 : steps[ch];
    const double floor_v = std::max(step * step / 12.0, 1e-30);
    floor_var[ch] = floor_v;
    std::vector<double> vars;
    vars.reserve(probes.size());
    for (const auto &p : probes) vars.push_back(p.var[ch]);
    const double q = quantile(vars, kNoiseQuantile);
    // The windows below the quantile are rest windows; the quantile sits at kNoiseQuantile / f
    // of the rest windows' law, f the fraction of windows at rest (refined from the estimate).
    double f = 1.0, sig2 = q / chi2_ratio_quantile(kNoiseQuantile, nu);
    for (int it = 0; it < 4; ++it) {
      std::size_t below = 0;
      for (double x : vars) below += x <= std::max(sig2, floor_v) * cut_1 ? 1 : 0;
      f = std::clamp(static_cast<double>(below) / static_cast<double>(vars.size()) / 0.999,
                     2 * kNoiseQuantile, 1.0);
      sig2 = q / chi2_ratio_quantile(kNoiseQuantile / f, nu);
    }
    nv[ch] = std::max(sig2, floor_v);
  }
}

// The gyro rest rate: a track of 10 s blocks, median mean rate of the accelerometer-quiet
// windows whose gyro variance is within the (tremor-tolerant) gyro gate.
struct RestTrack {
  std::size_t block = 0, nblk = 0;
  std::vector<double> track[3];
  std::vector<double> quiet_mean[6];  // window means of the accelerometer-quiet probes
  double rate(int ax, std::size_t c) const {
    const double pos = (static_cast<double>(c) + 0.5) / static_cast<double>(block) - 0.5;
    if (pos <= 0) return track[ax][0];
    const auto b0 = static_cast<std::size_t>(pos);
    if (b0 + 1 >= nblk) return track[ax][nblk - 1];
    const double f = pos - static_cast<double>(b0);
    return track[ax][b0] * (1 - f) + track[ax][b0 + 1] * f;
  }
};

RestTrack rest_track(const std::vector<Probe> &probes, std::size_t n, std::size_t w, double sd_stat,
                     const double nv[6], Detection &d) {
  RestTrack t;
  const double k_quiet = 1 + 5 * sd_stat;
  t.block = std::max<std::size_t>(w, static_cast<std::size_t>(10.0 * d.rate_hz));
  t.nblk = n / t.block + 1;
  const std::size_t nblk = t.nblk;
  std::vector<std::vector<double>> bm[3];
  for (auto &b : bm) b.resize(nblk);
  std::vector<double> all_g[3];
  for (const auto &p : probes) {
    double ra = 0, rg = 0;
    for (int ch = 0; ch < 3; ++ch) ra += p.var[ch] / nv[ch] / 3.0;
    for (int ch = 3; ch < 6; ++ch) rg += p.var[ch] / nv[ch] / 3.0;
    if (ra > k_quiet) continue;
    for (int ch = 0; ch < 6; ++ch) t.quiet_mean[ch].push_back(p.mean[ch]);
    if (rg > kGyroGate) continue;
    for (int ax = 0; ax < 3; ++ax) {
      bm[ax][p.c / t.block].push_back(p.mean[3 + ax]);
      all_g[ax].push_back(p.mean[3 + ax]);
    }
  }
  for (int ax = 0; ax < 3; ++ax) {
    auto &track = t.track[ax];
    d.gyr_rest_rate[ax] = quantile(all_g[ax].empty() ? t.quiet_mean[3 + ax] : all_g[ax], 0.5);
    track.assign(nblk, std::numeric_limits<double>::quiet_NaN());
    for (std::size_t b = 0; b < nblk; ++b)
      if (bm[ax][b].size() >= 3) track[b] = quantile(bm[ax][b], 0.5);
    // Fill the blocks without rest windows from the nearest block that has some.
    double last = std::numeric_limits<double>::quiet_NaN();
    for (std::size_t b = 0; b < nblk; ++b)
      if (std::isnan(track[b]))
        track[b] = last;
      else
        last = track[b];
    last = std::numeric_limits<double>::quiet_NaN();
    for (std::size_t b = nblk; b-- > 0;) {
      if (!std::isnan(track[b]))
        last = track[b];
      else
        track[b] = last;
    }
    for (auto &x : track)
      if (std::isnan(x)) x = d.gyr_rest_rate[ax];
  }
  return t;
}

// The accelerometer threshold candidates, scored, and the chosen one (d.candidates, d.chosen,
// d.threshold_factor). rests(k, &n_rejected): the rests at threshold factor k.
template <class Rests>
void choose_threshold(Detection &d, const Rests &rests, const AccSums &sums, const double nv[6],
                      double k_lo, double k_white) {
  const double ratio = std::pow(kMaxFactor / k_lo, 1.0 / (kCandidates - 1));
  double best = std::numeric_limits<double>::infinity();
  for (int j = 0; j < kCandidates; ++j) {
    ThresholdCandidate c;
    c.factor = k_lo * std::pow(ratio, j);
    score_candidate(rests(c.factor, &c.n_rejected), sums, d.dt_s, nv, c, nullptr);
    if (c.eligible) best = std::min(best, c.score);
    d.candidates.push_back(c);
  }
  // Acceptable: eligible and consistent (score within kScoreSlack of the best, or below
  // kScoreOk, which white-noise poses reach whatever their number). Chosen: the largest
  // acceptable k -- as many and as long rests as consistency allows; a strict k with fewer rests
  // and a lower score cannot win over a looser one whose rests are consistent.
  bool any = false;
  const double ok = std::max(kScoreSlack * best, kScoreOk);
  for (std::size_t j = 0; j < d.candidates.size(); ++j) {
    const auto &c = d.candidates[j];
    if (c.eligible && c.score <= ok) {
      d.chosen = j;
      any = true;
    }
  }
  if (!any) {
    // No candidate supports a consistent fit: the most orientations, then the candidate nearest
    // to the fixed threshold of a white-noise rest (8 sd), so that the refusal names what a
    // sensible detector sees.
    for (std::size_t j = 0; j < d.candidates.size(); ++j) {
      const auto &c = d.candidates[j], &b = d.candidates[d.chosen];
      if (c.n_orientations > b.n_orientations ||
          (c.n_orientations == b.n_orientations &&
           std::abs(std::log(c.factor / k_white)) < std::abs(std::log(b.factor / k_white))))
        d.chosen = j;
    }
  }
  d.threshold_factor = d.candidates[d.chosen].factor;
}

// The initial rest: statics[0] at the start, long enough, and still -- its median gyro statistic
// within the white-noise gate (a sensor held in the hand is a pose for the accelerometer, not a
// rest for the gyro bias). Throws when opt.require_initial_rest and there is none.
void initial_rest(const Session &s, const DetectOptions &opt, const double nv[6], double k_white,
                  Detection &d) {
  const auto &v = s.samples;
  const std::size_t n = v.size(), w = d.window, h = w / 2;
  const double t0 = v.front().t_s;
  if (!d.statics.empty() && v[d.statics[0].first].t_s - t0 <= 0.5 + d.window_s) {
    const Interval &r0 = d.statics[0];
    const double len = v[r0.last - 1].t_s - v[r0.first].t_s;
    // Variance only: the window mean of a rest differs from the bias track by the pose's
    // g-sensitivity and Earth rate, which do not make a rest less still.
    std::vector<double> g0;
    const std::size_t c0 = std::max(r0.first, h), c1 = std::min(r0.last, n - h);
    if (c1 > c0)
      sliding(v, w, c0, c1, [&](std::size_t, const double *var, const double *) {
        g0.push_back((var[3] / nv[3] + var[4] / nv[4] + var[5] / nv[5]) / 3.0);
      });
    d.initial_gyr_stat = quantile(g0, 0.5);
    if (len >= kMinInitialRestS && d.initial_gyr_stat <= k_white) {
      d.has_initial_rest = true;
      d.initial_rest_s = len;
    }
  }
  if (opt.require_initial_rest && !d.has_initial_rest) {
    const double found = d.statics.empty() || v[d.statics[0].first].t_s - t0 > 0.5 + d.window_s
                             ? 0.0
                             : v[d.statics[0].last - 1].t_s - v[d.statics[0].first].t_s;
    throw Error(sc::ErrorCode::NotObservable,
                s.source +
                    ": no initial rest: a session must start with the sensor at rest for "
                    "at least " +
                    text::printf_line("%.0f s", kMinInitialRestS) + " (found " +
                    text::printf_line("%.1f s", found) +
                    "); `strapcal inspect` shows what the detector saw");
  }
}

// The reported noise (the initial rest's when there is one, else nv as found), the per-interval
// noise and the saturation flags.
void noise_and_rails(const Session &s, double nv[6], const double floor_var[6], const RestTrack &t,
                     Detection &d) {
  const auto &v = s.samples;
  const std::size_t w = d.window, h = w / 2;
  const double nu = static_cast<double>(w - 1);
  d.noise_from = "quietest windows";
  if (d.has_initial_rest && d.initial_rest_s >= kNoiseRestS) {
    std::vector<double> wv[6];
    sliding(v, w, d.statics[0].first + h, d.statics[0].last - h,
            [&](std::size_t, const double *var, const double *) {
              for (int ch = 0; ch < 6; ++ch) wv[ch].push_back(var[ch]);
            });
    if (!wv[0].empty()) {
      const double med = chi2_ratio_quantile(0.5, nu);
      for (int ch = 0; ch < 6; ++ch) {
        nv[ch] = std::max(quantile(wv[ch], 0.5) / med, floor_var[ch]);
      }
      d.noise_from = "initial rest";
    }
  }
  for (int k = 0; k < 3; ++k) {
    d.acc_var[k] = nv[k];
    d.gyr_var[k] = nv[3 + k];
  }
  for (const auto &iv : d.statics) {
    IntervalNoise in;
    double s1[6] = {0, 0, 0, 0, 0, 0}, s2[6] = {0, 0, 0, 0, 0, 0};
    const Sample &r = v[iv.first];
    for (std::size_t i = iv.first; i < iv.last; ++i)
      for (int ch = 0; ch < 6; ++ch) {
        const double x = channel(v[i], ch) - channel(r, ch);
        s1[ch] += x;
        s2[ch] += x * x;
      }
    const double m = static_cast<double>(iv.last - iv.first);
    for (int ch = 0; ch < 6; ++ch) {
      const double var = m > 1 ? std::max(0.0, (s2[ch] - s1[ch] * s1[ch] / m) / (m - 1)) : 0.0;
      (ch < 3 ? in.acc_var : in.gyr_var)[ch % 3] = var;
    }
    d.interval_noise.push_back(in);
  }
  double lo[6], hi[6], sig[6];
  for (int ch = 0; ch < 6; ++ch) {
    sig[ch] = std::sqrt(nv[ch]);
    const auto &qm = t.quiet_mean[ch];
    if (qm.empty()) {
      lo[ch] = hi[ch] = channel(v[0], ch);
    } else {
      lo[ch] = *std::min_element(qm.begin(), qm.end());
      hi[ch] = *std::max_element(qm.begin(), qm.end());
    }
  }
  double mn[6], mx[6];
  detect_detail::extremes(v, mn, mx);
  d.acc_saturated = detect_detail::rails(v, false, s.acc_unit == AccUnit::Lsb, lo, hi, sig, mn, mx);
  d.gyr_saturated = detect_detail::rails(v, true, s.gyr_unit == GyrUnit::Lsb, lo + 3, hi + 3,
                                         sig + 3, mn + 3, mx + 3);
  for (auto f : d.gyr_saturated) d.n_saturated += f;
  for (auto f : d.acc_saturated) d.n_acc_saturated += f;
}

}  // namespace

Detection detect_static(const Session &s, const DetectOptions &opt) {
  const auto &v = s.samples;
  const std::size_t n = v.size();
  Detection d;
  if (n < 100)
    throw Error(sc::ErrorCode::NotObservable, s.source + ": too few samples for a calibration (" +
                                                  std::to_string(n) +
                                                  "; a session needs many poses)");
  std::vector<double> dts;
  dts.reserve(std::min<std::size_t>(n, 20001));
  const std::size_t stride_dt = std::max<std::size_t>(1, n / 20000);
  for (std::size_t i = 1; i < n; i += stride_dt) dts.push_back(v[i].t_s - v[i - 1].t_s);
  d.dt_s = quantile(dts, 0.5);
  if (!(d.dt_s > 0)) throw Error(s.source + ": time does not increase");
  d.rate_hz = 1.0 / d.dt_s;
  std::size_t w = static_cast<std::size_t>(std::lround(0.2 * d.rate_hz));
  w = std::max<std::size_t>(w, 11);
  if (w % 2 == 0) ++w;
  if (n < 4 * w)
    throw Error(sc::ErrorCode::NotObservable,
                s.source + ": session too short for the detector window");
  d.window = w;
  d.window_s = static_cast<double>(w) * d.dt_s;
  const std::size_t h = w / 2;
  const double nu = static_cast<double>(w - 1);
  const double sd_stat = std::sqrt(2.0 / (3.0 * nu));  // sd of a triad's white statistic

  // ---- pass 1: windows every h centres; noise of every channel from the quietest.
  std::vector<Probe> probes;
  probes.reserve(n / h + 1);
  sliding(
      v, w, h, n - h,
      [&](std::size_t c, const double *var, const double *mean) {
        Probe p;
        p.c = c;
        std::copy(var, var + 6, p.var);
        std::copy(mean, mean + 6, p.mean);
        probes.push_back(p);
      },
      h);
  double nv[6], floor_var[6];
  probe_noise(v, probes, nu, s.acc_unit == AccUnit::Lsb, s.gyr_unit == GyrUnit::Lsb, nv, floor_var);
  const RestTrack track = rest_track(probes, n, w, sd_stat, nv, d);
  std::vector<Probe>().swap(probes);  // 3.5 MB for a 1 kHz hour, not needed from here on

  // ---- gyro gate: fixed multiple of the rest noise (tremor tolerated, turns refused).
  const double k_white = std::max(2.0, 1 + 8 * sd_stat);
  d.gyr_threshold_factor = kGyroGate;
  // ---- pass 2: the two statistics of every sample, kept as the gate's key. The gate, the sums
  // and the refinement's cache live in this block only (freed before the per-interval noise and
  // the rails' flags are allocated: the detector's peak memory).
  {
    GateKeys gate;
    gate.key.resize(n);
    const double wfac = nu / static_cast<double>(w);
    sliding(v, w, h, n - h, [&](std::size_t c, const double *var, const double *mean) {
      double a = 0, g = 0;
      for (int ch = 0; ch < 3; ++ch) a += var[ch] / nv[ch];
      for (int ax = 0; ax < 3; ++ax) {
        const double dm = mean[3 + ax] - track.rate(ax, c);
        g += (var[3 + ax] * wfac + dm * dm) / nv[3 + ax];
      }
      gate.key[c] = gate_key(a / 3.0, g / 3.0, d.gyr_threshold_factor);
    });
    for (std::size_t i = 0; i < h; ++i) gate.key[i] = gate.key[h];
    for (std::size_t i = n - h; i < n; ++i) gate.key[i] = gate.key[n - h - 1];
    gate.finish();

    // ---- accelerometer threshold candidates.
    const detect_detail::ExactSums exact(v);
    const AccSums sums(v, exact);
    detect_detail::RefineSetup rs;
    rs.h = h;
    rs.w = w;
    rs.min_len =
        std::max<std::size_t>(2, static_cast<std::size_t>(std::ceil(opt.min_pose_s * d.rate_hz)));
    rs.rate_hz = d.rate_hz;
    std::copy(nv, nv + 6, rs.nv);
    std::copy(d.gyr_rest_rate, d.gyr_rest_rate + 3, rs.gyr_rest);
    rs.exact = &exact;
    detect_detail::RefineCache cache;
    auto rests = [&](double k, std::size_t *rej) {
      return detect_detail::refine_runs(v, raw_runs(gate, k), rs, rej, &cache);
    };
    choose_threshold(d, rests, sums, nv, 1 + 4 * sd_stat, k_white);
    d.statics = rests(d.threshold_factor, &d.n_rejected);
    {
      ThresholdCandidate c;
      score_candidate(d.statics, sums, d.dt_s, nv, c, &d.ellipsoid);
      d.n_orientations = c.n_orientations;
    }
  }
  initial_rest(s, opt, nv, k_white, d);
  noise_and_rails(s, nv, floor_var, track, d);
  return d;
}

}  // namespace sc::fit
