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
