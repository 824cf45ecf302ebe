#include "noise/allan.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <sstream>

#include "io/constants.hpp"
#include "io/error.hpp"
#include "io/session_csv.hpp"

namespace sc::noise {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Bias instability: the Allan floor of flicker rate noise is sqrt(2 ln2 / pi) B = 0.664 B
// (IEEE Std 952-1997 annex C, table C.1).
const double kBiFactor = std::sqrt(2.0 * std::log(2.0) / kPi);

// ---- chi-square quantiles -----------------------------------------------------------------------
// Regularised lower incomplete gamma P(a, x): power series for x < a + 1, Lentz continued
// fraction for the complement otherwise (both converge fast in their region).
double gamma_p(double a, double x) {
  if (x <= 0) return 0.0;
  const double lg = std::lgamma(a);
  if (x < a + 1.0) {
    double term = 1.0 / a, sum = term;
    for (int n = 1; n < 1000; ++n) {
      term *= x / (a + n);
      sum += term;
      if (std::fabs(term) < std::fabs(sum) * 1e-16) break;
    }
    return sum * std::exp(-x + a * std::log(x) - lg);
  }
  const double tiny = 1e-300;
  double b = x + 1.0 - a, c = 1.0 / tiny, d = 1.0 / b, h = d;
  for (int i = 1; i < 1000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::fabs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::fabs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double del = d * c;
    h *= del;
    if (std::fabs(del - 1.0) < 1e-16) break;
  }
  return 1.0 - std::exp(-x + a * std::log(x) - lg) * h;
}

// x with P(chi2_nu <= x) = p, by bisection (monotone, robust for any nu > 0).
double chi2_quantile(double p, double nu) {
  double lo = 0.0, hi = nu + 10.0 * std::sqrt(2.0 * nu) + 10.0;
  while (gamma_p(nu / 2.0, hi / 2.0) < p) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-13 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (gamma_p(nu / 2.0, mid / 2.0) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

void set_interval(AllanPoint &p, double confidence) {
  // avar_hat * edf / avar ~ chi2(edf): the interval of adev is adev * sqrt(edf / chi2_q).
  const double a = 0.5 * (1.0 - confidence);
  p.lo = p.adev * std::sqrt(p.edf / chi2_quantile(1.0 - a, p.edf));
  p.hi = p.adev * std::sqrt(p.edf / chi2_quantile(a, p.edf));
}

// ---- the inner loop -----------------------------------------------------------------------------
// Sum of squared second differences d = x2[i] - 2 x1[i] + x0[i] for i in [i0, end), added into
// acc[0..7] (eight independent partial sums: the loop is latency-bound otherwise; no
// -ffast-math needed because the summation order is written out). GCC vector extensions: the
// same source is 2 x SSE2 in the generic build and one AVX2 register per vector in the AVX2
// clone, chosen at run time; both give identical sums (same order, no contraction to FMA in
// ISO C++ mode), so the result does not depend on the machine.
typedef double sc_v4d __attribute__((vector_size(32)));

inline __attribute__((always_inline)) void sumsq_kernel(const double *x0, const double *x1,
                                                        const double *x2, std::size_t i0,
                                                        std::size_t end, double acc[8]) {
  sc_v4d a, b;
  std::memcpy(&a, acc, sizeof a);
  std::memcpy(&b, acc + 4, sizeof b);
  std::size_t i = i0;
  for (; i + 8 <= end; i += 8) {
    sc_v4d p0, p1, p2, q0, q1, q2;
    std::memcpy(&p0, x0 + i, sizeof p0);
    std::memcpy(&p1, x1 + i, sizeof p1);
    std::memcpy(&p2, x2 + i, sizeof p2);
    std::memcpy(&q0, x0 + i + 4, sizeof q0);
    std::memcpy(&q1, x1 + i + 4, sizeof q1);
    std::memcpy(&q2, x2 + i + 4, sizeof q2);
    const sc_v4d d = (p2 - (p1 + p1)) + p0;
    const sc_v4d e = (q2 - (q1 + q1)) + q0;
    a += d * d;
    b += e * e;
  }
  std::memcpy(acc, &a, sizeof a);
  std::memcpy(acc + 4, &b, sizeof b);
  for (std::size_t j = 0; i < end; ++i, ++j) {
    const double d = (x2[i] - (x1[i] + x1[i])) + x0[i];
    acc[j & 7u] += d * d;
  }
}

void sumsq_generic(const double *x0, const double *x1, const double *x2, std::size_t i0,
                   std::size_t end, double acc[8]) {
  sumsq_kernel(x0, x1, x2, i0, end, acc);
}

#if defined(__x86_64__) && defined(__GNUC__)
__attribute__((target("avx2"))) void sumsq_avx2(const double *x0, const double *x1,
                                                const double *x2, std::size_t i0, std::size_t end,
                                                double acc[8]) {
  sumsq_kernel(x0, x1, x2, i0, end, acc);
}
#endif

using SumsqFn = void (*)(const double *, const double *, const double *, std::size_t, std::size_t,
                         double *);
SumsqFn pick_sumsq() {
#if defined(__x86_64__) && defined(__GNUC__)
  if (__builtin_cpu_supports("avx2")) return sumsq_avx2;
#endif
  return sumsq_generic;
}

}  // namespace

std::vector<std::size_t> tau_factors(std::size_t n_samples, const AllanOptions &opt) {
  std::vector<std::size_t> out;
  if (n_samples < 3) return out;
  const std::size_t n_phase = n_samples + 1;
  const std::size_t clusters = std::max<std::size_t>(opt.min_clusters, 2);
  const std::size_t m_max = std::min(n_samples / clusters, (n_phase - 1) / 2);
  if (opt.spacing == TauSpacing::Octave) {
    for (std::size_t m = 1; m <= m_max; m *= 2) out.push_back(m);
  } else {
    const int per = std::max(1, opt.dense_per_octave);
    for (int k = 0;; ++k) {
      const double m = std::round(std::pow(2.0, static_cast<double>(k) / per));
      if (m > static_cast<double>(m_max)) break;
      const auto mi = static_cast<std::size_t>(m);
      if (out.empty() || out.back() != mi) out.push_back(mi);
    }
  }
  return out;
}

std::vector<AllanPoint> overlapping_adev(const std::vector<double> &y, double rate_hz,
                                         const std::vector<std::size_t> &factors,
                                         double confidence) {
  if (y.size() < 3) throw Error("Allan deviation needs at least 3 samples");
  if (!(rate_hz > 0) || !std::isfinite(rate_hz)) throw Error("Allan deviation: bad sample rate");
  if (!(confidence > 0 && confidence < 1)) throw Error("Allan deviation: confidence not in (0,1)");
  const std::size_t n = y.size();
  // The phase x with a leading zero, as allantools' frequency2phase builds it: x[0] = 0,
  // x[k+1] = x[k] + (y[k] - mean) / fs. The second difference cancels any straight line in x,
  // so the mean only matters for rounding: it keeps x a zero-mean random walk whose rounding
  // error (~eps |x| sqrt(N)) stays far below the smallest second difference. The mean of the
  // first 2^16 samples does that as well as the full mean (the residual mean leaves a line of
  // slope ~sd/256 in x) and saves a pass over the data, which is what the time goes into for
  // 1e7 samples (memory, not arithmetic). The result equals allantools' to ~1e-14 relative.
  const std::size_t n_mean = std::min<std::size_t>(n, 65536);
  double part_mean[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  for (std::size_t i = 0; i < n_mean; ++i) part_mean[i & 7u] += y[i];
  const double mean = (((part_mean[0] + part_mean[1]) + (part_mean[2] + part_mean[3])) +
                       ((part_mean[4] + part_mean[5]) + (part_mean[6] + part_mean[7]))) /
                      static_cast<double>(n_mean);
  const double dt = 1.0 / rate_hz;
  // Not value-initialised: the loop writes every element (saves a pass over 8 N bytes).
  std::unique_ptr<double[]> xbuf(new double[n + 1]);
  double *const x = xbuf.get();
  x[0] = 0.0;
  double run = 0;
  for (std::size_t i = 0; i < n; ++i) {
    run += y[i] - mean;
    x[i + 1] = run * dt;
  }
  // A NaN or infinity anywhere in y leaves the running sum non-finite (inf - inf is NaN).
  if (!std::isfinite(run) || !std::isfinite(mean)) {
    for (std::size_t i = 0; i < n; ++i)
      if (!std::isfinite(y[i]))
        throw Error("Allan deviation: non-finite sample at index " + std::to_string(i));
    throw Error("Allan deviation: the series overflows (samples too large)");
  }
  const std::size_t np = n + 1;
  for (std::size_t m : factors)
    if (m < 1 || 2 * m >= np) throw Error("Allan deviation: averaging factor out of range");
  // Sum of squared second differences per factor, walking x once in blocks and doing every
  // factor on each block: x[i+m] and x[i+2m] of the small factors are still in cache from the
  // other factors, so memory is read about once instead of once per tau (about 5x less traffic
  // for 1e7 samples). sumsq_kernel() above does the arithmetic.
  const std::size_t nf = factors.size();
  std::vector<double> part(8 * nf, 0.0);
  std::size_t max_terms = 0;
  for (std::size_t m : factors) max_terms = std::max(max_terms, np - 2 * m);
  static const SumsqFn sumsq = pick_sumsq();
  constexpr std::size_t kBlock = 2048;
  for (std::size_t i0 = 0; i0 < max_terms; i0 += kBlock) {
    for (std::size_t k = 0; k < nf; ++k) {
      const std::size_t m = factors[k];
      const std::size_t end = std::min(i0 + kBlock, np - 2 * m);
      if (i0 < end) sumsq(x, x + m, x + 2 * m, i0, end, &part[8 * k]);
    }
  }
  std::vector<AllanPoint> out;
  out.reserve(nf);
  for (std::size_t k = 0; k < nf; ++k) {
    const std::size_t m = factors[k];
    const std::size_t terms = np - 2 * m;
    const double *q = &part[8 * k];
    const double s = ((q[0] + q[1]) + (q[2] + q[3])) + ((q[4] + q[5]) + (q[6] + q[7]));
    const double tau = static_cast<double>(m) * dt;
    AllanPoint p;
    p.tau_s = tau;
    p.m = m;
    p.n_terms = terms;
    p.adev = std::sqrt(s / (2.0 * static_cast<double>(terms))) / tau;
    // IEEE Std 952-1997 annex C: the relative error of an Allan deviation from K = N/m
    // clusters is 1 / sqrt(2 (K - 1)), i.e. chi-square with K - 1 degrees of freedom. It is
    // the non-overlapping count, conservative for the overlapping estimator (docs/allan.md).
    p.edf = std::max(1.0, std::floor(static_cast<double>(n) / static_cast<double>(m)) - 1.0);
    set_interval(p, confidence);
    out.push_back(p);
  }
  return out;
}

// ---- noise terms --------------------------------------------------------------------------------
//
// 1. Local log-log slopes between neighbouring taus tell which noise types are visible: a
//    segment whose slope is within kSlopeTol of -1 (quantization), -1/2 (random walk of the
//    integral: ARW / VRW), 0 (bias instability), +1/2 (rate random walk), +1 (rate ramp).
//    Only segments whose both ends have edf >= kMinEdf count: the last taus are too noisy.
//    Flat (slope 0) needs a run of segments, see kFlatSpan.
// 2. The visible power-law terms are fitted jointly to the Allan variance,
//      avar(tau) = 3 Q^2 / tau^2 + N^2 / tau + (2 ln2 / pi) B^2 + K^2 tau / 3 + R^2 tau^2 / 2,
//    by weighted linear least squares (weight edf / avar^2: var(avar_hat) = 2 avar^2 / edf),
//    dropping a term whose coefficient comes out negative. N and K are thus the values of their
//    slope lines at tau = 1 s and tau = 3 s (IEEE 952 reading), with the other terms taken
//    out rather than read through.
// 3. Bias instability is read graphically (IEEE 952): flat minimum of the curve / 0.664.
// 4. Each term's interval comes from one reading point's interval with the other fitted terms
//    taken out (see below); the points are correlated, so combining them would overstate the
//    confidence.
namespace {
constexpr double kSlopeTol = 0.15;
constexpr double kFlatTol = 0.1;
constexpr double kFlatSpan = 4.0;
// Relative sd of adev is ~1/sqrt(2 edf): 13 % at edf 30, so a segment of one octave has a slope
// error of about 0.25 at worst; fewer degrees of freedom cannot tell -1/2 from 0 from +1/2.
constexpr double kMinEdf = 30.0;

struct TermDef {
  NoiseTerm NoiseTerms::*field;
  double slope;
  const char *what;
  double tau_read;  // where the slope line is read (0: at the reading point)
};

double basis(int k, double tau) {
  switch (k) {
    case 0: return 3.0 / (tau * tau);
    case 1: return 1.0 / tau;
    case 2: return 2.0 * std::log(2.0) / kPi;
    case 3: return tau / 3.0;
    default: return tau * tau / 2.0;
  }
}
}  // namespace

NoiseTerms fit_noise_terms(const std::vector<AllanPoint> &pts, const std::string &unit) {
  NoiseTerms t;
  t.quantization.unit = unit + "*s";
  t.random_walk.unit = unit + "/sqrt(Hz)";
  t.bias_instability.unit = unit;
  t.rate_random_walk.unit = unit + "/sqrt(s)";
  t.rate_ramp.unit = unit + "/s";
  const TermDef defs[5] = {
      {&NoiseTerms::quantization, -1.0, "quantization (slope -1)", 0},
      {&NoiseTerms::random_walk, -0.5, "random walk (slope -1/2)", 1.0},
      {&NoiseTerms::bias_instability, 0.0, "bias instability (slope 0)", 0},
      {&NoiseTerms::rate_random_walk, 0.5, "rate random walk (slope +1/2)", 3.0},
      {&NoiseTerms::rate_ramp, 1.0, "rate ramp (slope +1)", 0}};
  for (const auto &d : defs) {
    (t.*(d.field)).value = kNaN;
    (t.*(d.field)).lo = kNaN;
    (t.*(d.field)).hi = kNaN;
  }
  std::vector<AllanPoint> p;
  for (const auto &q : pts)
    if (q.adev > 0 && std::isfinite(q.adev)) p.push_back(q);
  if (p.size() < 2) {
    for (const auto &d : defs) (t.*(d.field)).note = "not enough taus";
    return t;
  }
  bool visible[5] = {false, false, false, false, false};
  // Slopes of segments whose both ends are good enough to tell slope classes apart.
  std::vector<double> seg_slope(p.size() - 1, kNaN);
  for (std::size_t i = 0; i + 1 < p.size(); ++i) {
    if (p[i].edf < kMinEdf || p[i + 1].edf < kMinEdf) continue;
    const double sl = std::log(p[i + 1].adev / p[i].adev) / std::log(p[i + 1].tau_s / p[i].tau_s);
    seg_slope[i] = sl;
    for (int k = 0; k < 5; ++k)
      if (k != 2 && std::fabs(sl - defs[k].slope) <= kSlopeTol) visible[k] = true;
  }
  // Flat (bias instability): consecutive segments with |slope| <= kFlatTol spanning a tau ratio
  // of at least kFlatSpan. The bowl between white noise and rate random walk alone has chord
  // slopes of about +-0.16 over a factor 4 around its minimum, so it does not count as flat.
  std::size_t flat_begin = 0, flat_end = 0;  // point indices of the longest flat run
  for (std::size_t i = 0; i < seg_slope.size(); ++i) {
    std::size_t j = i;
    while (j < seg_slope.size() && std::fabs(seg_slope[j]) <= kFlatTol) ++j;
    if (j > i && p[j].tau_s / p[i].tau_s >= kFlatSpan * 0.999 &&
        p[j].tau_s / p[i].tau_s > p[flat_end].tau_s / p[flat_begin].tau_s) {
      visible[2] = true;
      flat_begin = i, flat_end = j;
    }
  }

  // Joint weighted least squares. Start from every term (the bias-instability floor as a
  // constant: left out, a flicker floor would be read into N or K), drop negative coefficients,
  // then drop terms that neither show their slope in a segment nor are needed by the data: a term
  // the slope test missed (an octave segment at edf 30 has a slope error of ~0.25) is kept when it
  // carries at least half of the model variance at some measured tau and its coefficient is above 3
  // sigma.
  std::vector<int> active = {0, 1, 2, 3, 4};
  std::map<int, double> c;
  std::vector<bool> dominant(5, false);
  for (int iter = 0; iter < 12 && !active.empty(); ++iter) {
    const auto rows = static_cast<Eigen::Index>(p.size());
    const auto cols = static_cast<Eigen::Index>(active.size());
    Eigen::MatrixXd A(rows, cols);
    Eigen::VectorXd b(rows);
    for (Eigen::Index i = 0; i < rows; ++i) {
      const auto &q = p[static_cast<std::size_t>(i)];
      const double av = q.adev * q.adev;
      const double w = std::sqrt(q.edf / 2.0) / av;  // 1 / sd(avar_hat)
      for (Eigen::Index j = 0; j < cols; ++j)
        A(i, j) = w * basis(active[static_cast<std::size_t>(j)], q.tau_s);
      b(i) = w * av;
    }
    const auto qr = A.colPivHouseholderQr();
    if (qr.rank() < cols) {  // fewer taus than terms: keep the slope-visible ones only
      std::vector<int> keep;
      for (int k : active)
        if (visible[k]) keep.push_back(k);
      if (keep.size() == active.size()) keep.pop_back();
      active = keep;
      continue;
    }
    const Eigen::VectorXd coef = qr.solve(b);
    // Negative coefficients go first, the most negative relative to its scale.
    int worst = -1;
    double worst_score = 0;
    for (Eigen::Index j = 0; j < cols; ++j)
      if (coef(j) <= 0 && (worst < 0 || coef(j) < worst_score))
        worst = static_cast<int>(j), worst_score = coef(j);
    if (worst < 0) {
      const Eigen::MatrixXd cov = (A.transpose() * A).inverse();
      double weakest = std::numeric_limits<double>::infinity();
      for (Eigen::Index j = 0; j < cols; ++j) {
        const int k = active[static_cast<std::size_t>(j)];
        if (visible[k]) continue;
        double share_max = 0;
        for (const auto &q : p) {
          double tot = 0;
          for (Eigen::Index l = 0; l < cols; ++l)
            tot += coef(l) * basis(active[static_cast<std::size_t>(l)], q.tau_s);
          share_max = std::max(share_max, coef(j) * basis(k, q.tau_s) / tot);
        }
        const double z = coef(j) / std::sqrt(cov(j, j));
        dominant[static_cast<std::size_t>(k)] = share_max >= 0.5 && z >= 3.0;
        if (!dominant[static_cast<std::size_t>(k)] && z < weakest)
          weakest = z, worst = static_cast<int>(j);
      }
    }
    if (worst < 0) {
      c.clear();
      for (Eigen::Index j = 0; j < cols; ++j) c[active[static_cast<std::size_t>(j)]] = coef(j);
      break;
    }
    active.erase(active.begin() + worst);
  }

  auto model = [&](double tau) {
    double v = 0;
    for (const auto &kv : c) v += kv.second * basis(kv.first, tau);
    return v;
  };
  for (int k = 0; k < 5; ++k) {
    NoiseTerm &nt = t.*(defs[k].field);
    if (k == 2) continue;  // bias instability below
    if (!c.count(k)) {
      nt.note = std::string(defs[k].what) +
                (visible[k] ? ": slope seen but the joint fit gives it no weight"
                            : ": not visible in the data");
      continue;
    }
    // Reading point (IEEE 952 reads a term where its slope shows): at a tau where the data
    // give the term's own variance as own = adev^2 - rest (rest = the other fitted terms), the
    // chi-square interval [lo^2, hi^2] of avar maps to [lo^2 - rest, hi^2 - rest] / own, a
    // relative interval of the term's variance. The point with the narrowest one sets the
    // term's interval around the joint value.
    std::size_t best = 0;
    double best_width = std::numeric_limits<double>::infinity();
    double rel_lo = kNaN, rel_hi = kNaN;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double rest = model(p[i].tau_s) - c[k] * basis(k, p[i].tau_s);
      const double own = p[i].adev * p[i].adev - rest;
      if (!(own > 0)) continue;
      const double rl = std::sqrt(std::max(0.0, p[i].lo * p[i].lo - rest) / own);
      const double rh = std::sqrt((p[i].hi * p[i].hi - rest) / own);
      if (rh - rl < best_width) best_width = rh - rl, best = i, rel_lo = rl, rel_hi = rh;
    }
    nt.found = true;
    nt.value = std::sqrt(c[k]);
    nt.lo = nt.value * rel_lo;
    nt.hi = nt.value * rel_hi;
    nt.tau_s = defs[k].tau_read > 0 ? defs[k].tau_read : p[best].tau_s;
    std::ostringstream os;
    os << defs[k].what << (visible[k] ? ": slope seen" : ": dominates part of the curve")
       << "; value from the joint fit, interval from tau = " << p[best].tau_s << " s";
    nt.note = os.str();
  }
  // Bias instability: the lowest point of the longest flat run / 0.664 (found), or, without a
  // flat run, the curve's interior minimum / 0.664 as an upper bound (not found).
  {
    NoiseTerm &nt = t.bias_instability;
    std::size_t imin = 0;
    if (flat_end > flat_begin) {
      imin = flat_begin;
      for (std::size_t i = flat_begin; i <= flat_end; ++i)
        if (p[i].adev < p[imin].adev) imin = i;
    } else {
      for (std::size_t i = 1; i < p.size(); ++i)
        if (p[i].adev < p[imin].adev) imin = i;
    }
    const bool interior = imin > 0 && imin + 1 < p.size();
    nt.tau_s = p[imin].tau_s;
    std::ostringstream os;
    if (flat_end > flat_begin) {
      nt.found = true;
      os << "flat region tau " << p[flat_begin].tau_s << ".." << p[flat_end].tau_s
         << " s: its minimum / 0.664";
    } else if (interior && c.count(2)) {
      nt.found = true;
      os << "no flat run, but the floor carries half the variance near the minimum: minimum / "
            "0.664";
    } else if (interior) {
      os << "no flat region: the minimum / 0.664 is only an upper bound";
    } else {
      os << "no minimum inside the tau range";
    }
    nt.note = os.str();
    if (nt.found || interior) {
      nt.value = p[imin].adev / kBiFactor;
      nt.lo = p[imin].lo / kBiFactor;
      nt.hi = p[imin].hi / kBiFactor;
    }
  }
  return t;
}

AllanResult analyse_session(const sc::Session &s, const AllanOptions &opt,
                            double acc_lsb_weight_mps2, double gyr_lsb_weight_rad_s) {
  const std::size_t n = s.samples.size();
  if (n < 3) throw Error(s.source + ": Allan deviation needs at least 3 samples");
  std::vector<double> dts(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) dts[i] = s.samples[i + 1].t_s - s.samples[i].t_s;
  std::nth_element(dts.begin(), dts.begin() + static_cast<std::ptrdiff_t>(dts.size() / 2),
                   dts.end());
  const double dt = dts[dts.size() / 2];
  if (!(dt > 0)) throw Error(s.source + ": time does not increase");
  AllanResult r;
  r.rate_hz = 1.0 / dt;
  r.n_samples = n;
  r.source = s.source;
  r.edf_method =
      "IEEE Std 952-1997 annex C: chi-square with N/m - 1 degrees of freedom (non-overlapping "
      "count; conservative for the overlapping estimator)";
  double acc_scale = 1, gyr_scale = 1;
  std::string acc_unit = "m/s^2", gyr_unit = "rad/s";
  if (s.acc_unit == AccUnit::Lsb) {
    if (acc_lsb_weight_mps2 > 0)
      acc_scale = acc_lsb_weight_mps2;
    else
      acc_unit = "lsb";
  } else {
    acc_scale = acc_unit_to_mps2(s.acc_unit);
  }
  if (s.gyr_unit == GyrUnit::Lsb) {
    if (gyr_lsb_weight_rad_s > 0)
      gyr_scale = gyr_lsb_weight_rad_s;
    else
      gyr_unit = "lsb";
  } else {
    gyr_scale = gyr_unit_to_rad_s(s.gyr_unit);
  }
  const auto factors = tau_factors(n, opt);
  const char *names[6] = {"acc_x", "acc_y", "acc_z", "gyr_x", "gyr_y", "gyr_z"};
  std::vector<double> y(n);
  for (int k = 0; k < 6; ++k) {
    const bool acc = k < 3;
    const double scale = acc ? acc_scale : gyr_scale;
    for (std::size_t i = 0; i < n; ++i)
      y[i] = scale * (acc ? s.samples[i].acc[k] : s.samples[i].gyr[k - 3]);
    AllanCurve c;
    c.name = names[k];
    c.unit = acc ? acc_unit : gyr_unit;
    c.points = overlapping_adev(y, r.rate_hz, factors, opt.confidence);
    c.terms = fit_noise_terms(c.points, c.unit);
    r.curves.push_back(std::move(c));
  }
  return r;
}

// ---- consumers ----------------------------------------------------------------------------------

namespace {
double term_or_nan(const NoiseTerm &t) { return t.found ? t.value : kNaN; }
// The bias instability upper bound is still a useful floor for gates; NaN when absent.
double floor_or_nan(const NoiseTerm &t) { return std::isfinite(t.value) ? t.value : kNaN; }
}  // namespace

NoiseModel noise_model(const AllanResult &r) {
  NoiseModel m;
  m.rate_hz = r.rate_hz;
  const char *names[6] = {"acc_x", "acc_y", "acc_z", "gyr_x", "gyr_y", "gyr_z"};
  for (int k = 0; k < 6; ++k) {
    const AllanCurve *cv = nullptr;
    for (const auto &c : r.curves)
      if (c.name == names[k]) cv = &c;
    if (!cv) throw Error(std::string("Allan result has no curve ") + names[k]);
    const bool acc = k < 3;
    const std::string si = acc ? "m/s^2" : "rad/s";
    if (cv->unit != si)
      throw Error(std::string("Allan curve ") + names[k] + " is in " + cv->unit + ", not " + si +
                  " (give the nominal lsb weight to strapcal allan)");
    const int a = k % 3;
    (acc ? m.acc_density_mps2 : m.gyr_density_rad_s)[static_cast<std::size_t>(a)] =
        term_or_nan(cv->terms.random_walk);
    (acc ? m.acc_random_walk_mps2 : m.gyr_random_walk_rad_s)[static_cast<std::size_t>(a)] =
        term_or_nan(cv->terms.rate_random_walk);
    (acc ? m.acc_bias_instability_mps2
         : m.gyr_bias_instability_rad_s)[static_cast<std::size_t>(a)] =
        floor_or_nan(cv->terms.bias_instability);
  }
  return m;
}

namespace {
// sd of a window mean: white part N / sqrt(T), floored by the flicker floor 0.664 B (the Allan
// deviation is the sd of the difference of two window means / sqrt(2), a conservative stand-in).
double mean_sigma(double n, double b, double window_s) {
  if (!(window_s > 0)) throw Error("window must be > 0 s");
  double v = 0;
  if (std::isfinite(n)) v += n * n / window_s;
  if (std::isfinite(b)) v += (kBiFactor * b) * (kBiFactor * b);
  return std::sqrt(v);
}
}  // namespace

double NoiseModel::gyr_mean_sigma_rad_s(int axis, double window_s) const {
  const auto a = static_cast<std::size_t>(axis % 3);
  return mean_sigma(gyr_density_rad_s[a], gyr_bias_instability_rad_s[a], window_s);
}
double NoiseModel::acc_mean_sigma_mps2(int axis, double window_s) const {
  const auto a = static_cast<std::size_t>(axis % 3);
  return mean_sigma(acc_density_mps2[a], acc_bias_instability_mps2[a], window_s);
}

// ---- CSV ----------------------------------------------------------------------------------------

namespace {
const char *kTermNames[5] = {"quantization", "random_walk", "bias_instability", "rate_random_walk",
                             "rate_ramp"};
NoiseTerm NoiseTerms::*const kTermFields[5] = {
    &NoiseTerms::quantization, &NoiseTerms::random_walk, &NoiseTerms::bias_instability,
    &NoiseTerms::rate_random_walk, &NoiseTerms::rate_ramp};

std::string num(double v) {
  if (!std::isfinite(v)) return "nan";
  char buf[40];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}
std::string clean(std::string s) {
  for (char &ch : s)
    if (ch == ',' || ch == '\n' || ch == '\r' || ch == '"') ch = ';';
  return s;
}
double parse_num(const std::string &s, const std::string &where) {
  if (s == "nan") return kNaN;
  double v = 0;
  auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size())
    throw Error(where + ": not a number: '" + s + "'");
  return v;
}
std::size_t parse_size(const std::string &s, const std::string &where) {
  std::size_t v = 0;
  auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size())
    throw Error(where + ": not a count: '" + s + "'");
  return v;
}
constexpr const char *kHeader = "record,axis,name,unit,tau_s,m,n_terms,value,edf,lo,hi,found,note";
}  // namespace

std::string allan_to_csv(const AllanResult &r) {
  std::ostringstream os;
  os << "# strapcal-allan/1\n";
  os << "# rate_hz=" << num(r.rate_hz) << "\n";
  os << "# n_samples=" << r.n_samples << "\n";
  os << "# source=" << clean(r.source) << "\n";
  os << "# edf_method=" << clean(r.edf_method) << "\n";
  if (!r.motion.empty()) os << "# motion=" << clean(r.motion) << "\n";
  os << kHeader << "\n";
  for (const auto &c : r.curves) {
    for (const auto &p : c.points)
      os << "adev," << c.name << ",adev," << c.unit << "," << num(p.tau_s) << "," << p.m << ","
         << p.n_terms << "," << num(p.adev) << "," << num(p.edf) << "," << num(p.lo) << ","
         << num(p.hi) << ",1,\n";
    for (int k = 0; k < 5; ++k) {
      const NoiseTerm &t = c.terms.*kTermFields[k];
      os << "term," << c.name << "," << kTermNames[k] << "," << clean(t.unit) << "," << num(t.tau_s)
         << ",0,0," << num(t.value) << ",nan," << num(t.lo) << "," << num(t.hi) << ","
         << (t.found ? 1 : 0) << "," << clean(t.note) << "\n";
    }
  }
  return os.str();
}

AllanResult allan_from_csv(const std::string &text, const std::string &source) {
  AllanResult r;
  std::istringstream is(text);
  std::string line;
  int ln = 0;
  bool header = false, magic = false;
  std::map<std::string, std::size_t> index;
  while (std::getline(is, line)) {
    ++ln;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string where = source + ":" + std::to_string(ln);
    if (line.empty()) continue;
    if (line[0] == '#') {
      const std::string body = line.substr(line.find_first_not_of("# "));
      if (body == "strapcal-allan/1") magic = true;
      const auto eq = body.find('=');
      if (eq == std::string::npos) continue;
      const std::string key = body.substr(0, eq), val = body.substr(eq + 1);
      if (key == "rate_hz") r.rate_hz = parse_num(val, where);
      if (key == "n_samples") r.n_samples = parse_size(val, where);
      if (key == "source") r.source = val;
      if (key == "edf_method") r.edf_method = val;
      if (key == "motion") r.motion = val;
      continue;
    }
    if (!header) {
      if (line != kHeader) throw Error(where + ": not a strapcal Allan CSV header");
      if (!magic) throw Error(where + ": missing '# strapcal-allan/1' line");
      header = true;
      continue;
    }
    std::vector<std::string> f;
    std::size_t pos = 0;
    while (true) {
      const auto c = line.find(',', pos);
      f.push_back(line.substr(pos, c == std::string::npos ? std::string::npos : c - pos));
      if (c == std::string::npos) break;
      pos = c + 1;
    }
    if (f.size() != 13)
      throw Error(where + ": expected 13 fields, got " + std::to_string(f.size()));
    if (!index.count(f[1])) {
      index[f[1]] = r.curves.size();
      r.curves.push_back({});
      r.curves.back().name = f[1];
    }
    AllanCurve &c = r.curves[index[f[1]]];
    if (f[0] == "adev") {
      AllanPoint p;
      c.unit = f[3];
      p.tau_s = parse_num(f[4], where);
      p.m = parse_size(f[5], where);
      p.n_terms = parse_size(f[6], where);
      p.adev = parse_num(f[7], where);
      p.edf = parse_num(f[8], where);
      p.lo = parse_num(f[9], where);
      p.hi = parse_num(f[10], where);
      if (!(p.tau_s > 0) || !(p.adev >= 0)) throw Error(where + ": bad tau or deviation");
      c.points.push_back(p);
    } else if (f[0] == "term") {
      int k = -1;
      for (int j = 0; j < 5; ++j)
        if (f[2] == kTermNames[j]) k = j;
      if (k < 0) throw Error(where + ": unknown noise term '" + f[2] + "'");
      NoiseTerm &t = c.terms.*kTermFields[k];
      t.unit = f[3];
      t.tau_s = parse_num(f[4], where);
      t.value = parse_num(f[7], where);
      t.lo = parse_num(f[9], where);
      t.hi = parse_num(f[10], where);
      if (f[11] != "0" && f[11] != "1") throw Error(where + ": found must be 0 or 1");
      t.found = f[11] == "1";
      t.note = f[12];
    } else {
      throw Error(where + ": unknown record '" + f[0] + "'");
    }
  }
  if (!header) throw Error(source + ": no strapcal Allan CSV header");
  if (r.curves.empty()) throw Error(source + ": no Allan data rows");
  return r;
}

}  // namespace sc::noise
