// strapcal host — the noise terms read from an Allan deviation curve (allan.hpp; IEEE Std
// 952-1997 annex C).
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>

#include "io/constants.hpp"
#include "noise/allan.hpp"

namespace sc::noise {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Bias instability: the Allan floor of flicker rate noise is sqrt(2 ln2 / pi) B = 0.664 B
// (IEEE Std 952-1997 annex C, table C.1).
const double kBiFactor = std::sqrt(2.0 * std::log(2.0) / kPi);

}  // namespace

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

const TermDef kDefs[5] = {
    {&NoiseTerms::quantization, -1.0, "quantization (slope -1)", 0},
    {&NoiseTerms::random_walk, -0.5, "random walk (slope -1/2)", 1.0},
    {&NoiseTerms::bias_instability, 0.0, "bias instability (slope 0)", 0},
    {&NoiseTerms::rate_random_walk, 0.5, "rate random walk (slope +1/2)", 3.0},
    {&NoiseTerms::rate_ramp, 1.0, "rate ramp (slope +1)", 0}};

// What the slopes show: per term whether its slope is seen, and the longest flat run (point
// indices; flat_end == flat_begin: none).
struct Slopes {
  bool visible[5] = {false, false, false, false, false};
  std::size_t flat_begin = 0, flat_end = 0;
};

Slopes read_slopes(const std::vector<AllanPoint> &p) {
  Slopes v;
  // Slopes of segments whose both ends are good enough to tell slope classes apart.
  std::vector<double> seg_slope(p.size() - 1, kNaN);
  for (std::size_t i = 0; i + 1 < p.size(); ++i) {
    if (p[i].edf < kMinEdf || p[i + 1].edf < kMinEdf) continue;
    const double sl = std::log(p[i + 1].adev / p[i].adev) / std::log(p[i + 1].tau_s / p[i].tau_s);
    seg_slope[i] = sl;
    for (int k = 0; k < 5; ++k)
      if (k != 2 && std::fabs(sl - kDefs[k].slope) <= kSlopeTol) v.visible[k] = true;
  }
  // Flat (bias instability): consecutive segments with |slope| <= kFlatTol spanning a tau ratio
  // of at least kFlatSpan. The bowl between white noise and rate random walk alone has chord
  // slopes of about +-0.16 over a factor 4 around its minimum, so it does not count as flat.
  for (std::size_t i = 0; i < seg_slope.size(); ++i) {
    std::size_t j = i;
    while (j < seg_slope.size() && std::fabs(seg_slope[j]) <= kFlatTol) ++j;
    if (j > i && p[j].tau_s / p[i].tau_s >= kFlatSpan * 0.999 &&
        p[j].tau_s / p[i].tau_s > p[v.flat_end].tau_s / p[v.flat_begin].tau_s) {
      v.visible[2] = true;
      v.flat_begin = i, v.flat_end = j;
    }
  }
  return v;
}

// The index (into active) of the term to drop from this solve, -1 for none: the most negative
// coefficient, else the weakest of the terms that neither show their slope nor dominate.
int term_to_drop(const std::vector<AllanPoint> &p, const std::vector<int> &active,
                 const bool visible[5], const Eigen::MatrixXd &A, const Eigen::VectorXd &coef) {
  const auto cols = static_cast<Eigen::Index>(active.size());
  // Negative coefficients go first, the most negative relative to its scale.
  int worst = -1;
  double worst_score = 0;
  for (Eigen::Index j = 0; j < cols; ++j)
    if (coef(j) <= 0 && (worst < 0 || coef(j) < worst_score))
      worst = static_cast<int>(j), worst_score = coef(j);
  if (worst >= 0) return worst;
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
    const bool dominant = share_max >= 0.5 && z >= 3.0;
    if (!dominant && z < weakest) weakest = z, worst = static_cast<int>(j);
  }
  return worst;
}

// Joint weighted least squares. Start from every term (the bias-instability floor as a
// constant: left out, a flicker floor would be read into N or K), drop negative coefficients,
// then drop terms that neither show their slope in a segment nor are needed by the data: a term
// the slope test missed (an octave segment at edf 30 has a slope error of ~0.25) is kept when it
// carries at least half of the model variance at some measured tau and its coefficient is above 3
// sigma. Returns the coefficients of the kept terms.
std::map<int, double> joint_fit(const std::vector<AllanPoint> &p, const bool visible[5]) {
  std::vector<int> active = {0, 1, 2, 3, 4};
  std::map<int, double> c;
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
    const int worst = term_to_drop(p, active, visible, A, coef);
    if (worst < 0) {
      c.clear();
      for (Eigen::Index j = 0; j < cols; ++j) c[active[static_cast<std::size_t>(j)]] = coef(j);
      break;
    }
    active.erase(active.begin() + worst);
  }
  return c;
}

// The power-law terms (all but bias instability) from the joint coefficients c.
void read_power_terms(NoiseTerms &t, const std::vector<AllanPoint> &p,
                      const std::map<int, double> &c, const bool visible[5]) {
  auto model = [&](double tau) {
    double v = 0;
    for (const auto &kv : c) v += kv.second * basis(kv.first, tau);
    return v;
  };
  for (int k = 0; k < 5; ++k) {
    NoiseTerm &nt = t.*(kDefs[k].field);
    if (k == 2) continue;  // bias instability below
    if (!c.count(k)) {
      nt.note = std::string(kDefs[k].what) +
                (visible[k] ? ": slope seen but the joint fit gives it no weight"
                            : ": not visible in the data");
      continue;
    }
    const double ck = c.at(k);
    // Reading point (IEEE 952 reads a term where its slope shows): at a tau where the data
    // give the term's own variance as own = adev^2 - rest (rest = the other fitted terms), the
    // chi-square interval [lo^2, hi^2] of avar maps to [lo^2 - rest, hi^2 - rest] / own, a
    // relative interval of the term's variance. The point with the narrowest one sets the
    // term's interval around the joint value.
    std::size_t best = 0;
    double best_width = std::numeric_limits<double>::infinity();
    double rel_lo = kNaN, rel_hi = kNaN;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double rest = model(p[i].tau_s) - ck * basis(k, p[i].tau_s);
      const double own = p[i].adev * p[i].adev - rest;
      if (!(own > 0)) continue;
      const double rl = std::sqrt(std::max(0.0, p[i].lo * p[i].lo - rest) / own);
      const double rh = std::sqrt((p[i].hi * p[i].hi - rest) / own);
      if (rh - rl < best_width) best_width = rh - rl, best = i, rel_lo = rl, rel_hi = rh;
    }
    nt.found = true;
    nt.value = std::sqrt(ck);
    nt.lo = nt.value * rel_lo;
    nt.hi = nt.value * rel_hi;
    nt.tau_s = kDefs[k].tau_read > 0 ? kDefs[k].tau_read : p[best].tau_s;
    std::ostringstream os;
    os << kDefs[k].what << (visible[k] ? ": slope seen" : ": dominates part of the curve")
       << "; value from the joint fit, interval from tau = " << p[best].tau_s << " s";
    nt.note = os.str();
  }
}

// Bias instability: the lowest point of the longest flat run / 0.664 (found), or, without a
// flat run, the curve's interior minimum / 0.664 as an upper bound (not found).
void read_bias_instability(NoiseTerm &nt, const std::vector<AllanPoint> &p, const Slopes &v,
                           bool floor_fitted) {
  const std::size_t flat_begin = v.flat_begin, flat_end = v.flat_end;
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
  } else if (interior && floor_fitted) {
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

}  // namespace

NoiseTerms fit_noise_terms(const std::vector<AllanPoint> &pts, const std::string &unit) {
  NoiseTerms t;
  t.quantization.unit = unit + "*s";
  t.random_walk.unit = unit + "/sqrt(Hz)";
  t.bias_instability.unit = unit;
  t.rate_random_walk.unit = unit + "/sqrt(s)";
  t.rate_ramp.unit = unit + "/s";
  for (const auto &d : kDefs) {
    (t.*(d.field)).value = kNaN;
    (t.*(d.field)).lo = kNaN;
    (t.*(d.field)).hi = kNaN;
  }
  std::vector<AllanPoint> p;
  for (const auto &q : pts)
    if (q.adev > 0 && std::isfinite(q.adev)) p.push_back(q);
  if (p.size() < 2) {
    for (const auto &d : kDefs) (t.*(d.field)).note = "not enough taus";
    return t;
  }
  const Slopes v = read_slopes(p);
  const std::map<int, double> c = joint_fit(p, v.visible);
  read_power_terms(t, p, c, v.visible);
  read_bias_instability(t.bias_instability, p, v, c.count(2) > 0);
  return t;
}

}  // namespace sc::noise
