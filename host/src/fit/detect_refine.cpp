// strapcal host — rest boundaries where the sensor has settled, and the stationarity test of each
// rest (docs/fit.md, "Boundaries"; detect.cpp calls it on the gate's raw runs).
//
// For a raw run [i, j) of the gate, its core is the run trimmed by W/2 (the detector window
// straddles the motions there). Short windows of L = max(3, 0.04 s * rate) samples give two
// statistics, each about the core's own mean (so a pose's g-sensitivity, the Earth rate or a
// hand's steady tilt are part of the rest):
//   gyro   mean over the window and the axes of (w - mean)^2 / sigma^2  (white: chi2(3L)/(3L))
//   acc    mean over the axes of (window mean - mean)^2 / (sigma^2 / L)  (white: chi2(3)/3)
// A window is settled when both are within max(white 1e-6 quantile, 2 x the core's 90 % level):
// the white bound for a clean rest, the rest's own level for one held in a hand with tremor.
// The rest starts after the last unsettled window found from the previous run's end up to 1.5 s
// into the core (a put-down's ringing included), and ends before the first unsettled window from
// 1.5 s before the core's end up to the next run's start, after following a motion's tail (onset)
// past the bound while its windows stay above the white bound and keep falling (rising): a turn's
// decay is monotone, tremor is not for long. At a clean rest the motion's last (first) sample is
// the unsettled window's first (last); under a tremor bound the whole window is taken. Then a
// margin of L (a motion's start and end are below the noise for a few samples; 2 L when a hand's
// tremor sets a bound). Under a tremor-set gyro bound, a window above it after 0.25 s of settled
// windows (from the motion's side) is a tremor peak and counts only above 4 x the bound. Two runs
// without an unsettled window between them (a gate break inside one rest) are one rest. Then the
// stationarity test: the rest in blocks of max(L, 0.1 s) samples, per channel the two halves' mean
// difference against the scatter of the block means (floored at the white sigma of a block mean); a
// rest with |z| > 6 on any of the six channels AND a jump between consecutive block means (> 6
// robust sigmas of the changes) -- a step inside it -- is refused; a drift alone (a temperature
// ramp or cycle under one orientation) is not a step. Kept: rests of at
// least 3/4 min_len samples (a 1 s rest loses its two margins). A run whose mean rate differs from
// the session's rest rate by more than the gyro gate (a steady turn about the vertical) is refused.
#include <algorithm>
#include <cmath>

#include "fit/detect_detail.hpp"

namespace sc::fit::detect_detail {
namespace {

constexpr double kShortWindowS = 0.04;
constexpr double kSettleS = 1.5;
constexpr double kBlockS = 0.1;
constexpr double kFalseAlarm = 1e-6;
constexpr double kLevelFactor = 2.0;
constexpr double kHalvesZ = 6.0;
constexpr double kJumpZ = 6.0;
constexpr double kQuietGapS = 0.25;
constexpr double kFarFactor = 4.0;

double q90(std::vector<double> x) {
  if (x.empty()) return 0;
  const auto k = static_cast<std::ptrdiff_t>(0.9 * static_cast<double>(x.size() - 1));
  std::nth_element(x.begin(), x.begin() + k, x.end());
  return x[static_cast<std::size_t>(k)];
}

// Short-window statistics over the span [lo, hi) about the core's means, from prefix sums over
// the span. The prefixes are kept for every sample of the span's ends, up to head and from tail
// (where the edges are looked for), and every L-th one from the core's start on (the windows of
// the core's level; four dense arrays over a 1400 s rest at 1 kHz were 45 MB; issue 30). One in
// between is summed on from the kept one before it, term by term in the order of the pass that
// kept them, so it is the same double; two cursors follow a scan (a window's two ends) so that
// its step costs one term.
class Span {
 public:
  Span(const std::vector<Sample> &v, std::size_t lo, std::size_t hi, std::size_t cb, std::size_t ce,
       std::size_t L, const double nv[6], std::size_t head, std::size_t tail,
       const ExactSums *exact)
      : v_(v), lo_(lo), L_(L) {
    double mean[6] = {0, 0, 0, 0, 0, 0};
    if (exact && exact->ok)
      exact->sum(v, cb, ce, mean);  // the loop's double (ExactSums)
    else
      for (std::size_t i = cb; i < ce; ++i)
        for (int ch = 0; ch < 6; ++ch) mean[ch] += ch_of(v[i], ch);
    for (double &m : mean) m /= static_cast<double>(ce - cb);
    std::copy(mean, mean + 6, mean_);
    std::copy(nv + 3, nv + 6, nv_g_);
    for (int ax = 0; ax < 3; ++ax) sig2_[ax] = nv[ax] / static_cast<double>(L);
    const std::size_t m = hi - lo;
    nh_ = std::min(m, head > lo ? head - lo : 0);
    t0_ = std::max(nh_, std::min(m, tail > lo ? tail - lo : 0));
    head_.resize(nh_ + 1);
    tail_.resize(m - t0_ + 1);
    g0_ = std::min(m, cb - lo);
    kept_.resize((m - g0_) / L + 1);
    Sums p;
    std::size_t next_kept = g0_;  // the grid's next prefix (a counter: no division per sample)
    for (std::size_t k = 0;; ++k) {
      if (k == next_kept) {
        kept_[(k - g0_) / L] = p;
        next_kept += L;
      }
      if (k <= nh_) head_[k] = p;
      if (k >= t0_) tail_[k - t0_] = p;
      if (k == m) break;
      add(p, k);
    }
  }
  // Both statistics of the window [c, c + L).
  void stats(std::size_t c, double &gyr, double &acc) const {
    const std::size_t k = c - lo_;
    const Sums a = at(k), b = at(k + L_);
    gyr = (b.g - a.g) / static_cast<double>(L_);
    acc = acc_of(a, b);
  }
  // Statistics of the window [c, c + L) (c absolute, lo <= c, c + L <= hi).
  double gyr(std::size_t c) const {
    const std::size_t k = c - lo_;
    const double a = at(k).g;
    return (at(k + L_).g - a) / static_cast<double>(L_);
  }
  double acc(std::size_t c) const {
    const std::size_t k = c - lo_;
    return acc_of(at(k), at(k + L_));
  }
  const double *mean_gyr() const { return mean_ + 3; }

 private:
  struct Sums {
    double g = 0, a[3] = {0, 0, 0};
  };
  struct Cursor {
    std::size_t k = 0;
    Sums p;
  };
  double acc_of(const Sums &a, const Sums &b) const {
    double s = 0;
    for (int ax = 0; ax < 3; ++ax) {
      const double d = (b.a[ax] - a.a[ax]) / static_cast<double>(L_);
      s += d * d / sig2_[ax];
    }
    return s / 3.0;
  }
  // Prefix k -> k + 1: the term of sample lo + k.
  void add(Sums &p, std::size_t k) const {
    const Sample &s = v_[lo_ + k];
    double g = 0;
    for (int ax = 0; ax < 3; ++ax) {
      const double dg = s.gyr[ax] - mean_[3 + ax];
      g += dg * dg / nv_g_[ax];
      p.a[ax] = p.a[ax] + (s.acc[ax] - mean_[ax]);
    }
    p.g = p.g + g / 3.0;
  }
  // The prefix of the first k samples of the span.
  Sums at(std::size_t k) const {
    if (k <= nh_) return head_[k];
    if (k >= t0_) return tail_[k - t0_];
    // nh_ > g0_ (head reaches past the core's start): here g0_ < k < t0_.
    const std::size_t j = (k - g0_) / L_;
    if (g0_ + j * L_ == k) return kept_[j];
    Cursor *c = nullptr;
    for (auto &x : cur_)
      if (x.k <= k && k - x.k < L_ && (!c || x.k > c->k)) c = &x;
    if (!c) {
      c = &cur_[next_];
      next_ ^= 1;
      c->k = g0_ + j * L_;
      c->p = kept_[j];
    }
    for (; c->k < k; ++c->k) add(c->p, c->k);
    return c->p;
  }

  const std::vector<Sample> &v_;
  std::size_t lo_, L_;
  double mean_[6] = {0, 0, 0, 0, 0, 0};
  double nv_g_[3] = {0, 0, 0};
  double sig2_[3] = {0, 0, 0};
  std::size_t nh_ = 0, t0_ = 0, g0_ = 0;
  std::vector<Sums> head_, tail_, kept_;
  mutable Cursor cur_[2];
  mutable int next_ = 0;
};

// Where a rest begins and ends inside the span [lo, hi) around a raw run's core [cb, ce).
class Edges {
 public:
  Edges(const Span &sp, std::size_t cb, std::size_t ce, std::size_t lo, std::size_t hi,
        std::size_t L, std::size_t gap)
      : sp_(sp), lo_(lo), hi_(hi), L_(L), gap_(gap) {
    std::vector<double> lg, la;
    for (std::size_t c = cb; c + L <= ce; c += L) {
      double g = 0, a = 0;
      sp.stats(c, g, a);
      lg.push_back(g);
      la.push_back(a);
    }
    white_g_ = chi2_ratio_quantile(1 - kFalseAlarm, 3.0 * static_cast<double>(L));
    white_a_ = chi2_ratio_quantile(1 - kFalseAlarm, 3.0);
    bg_ = std::max(white_g_, kLevelFactor * q90(lg));
    ba_ = std::max(white_a_, kLevelFactor * q90(la));
    tremor_ = bg_ > white_g_;
    // Margin: L at a clean rest, 2 L when a hand's tremor sets a bound (it hides more of a
    // motion's slow start and end).
    mg_ = bg_ > white_g_ || ba_ > white_a_ ? 2 * L : L;
    // The window at w is unsettled and the one at w + 1 is not. At a clean rest (white gyro
    // bound) the difference is w's own sample: the motion's last sample is w, the rest begins at
    // w + 1. Under a tremor bound a window's excess is spread over its samples: the rest begins
    // at w + L. Then the margin. The end is the mirror image (the motion's first sample
    // w + L - 1, or w).
    edge_ = tremor_ ? L : 1;
  }

  // The rest's first sample: after the last unsettled window from lo up to `limit`, the motion's
  // tail followed up to `mid`; lo when there is none.
  std::size_t start(std::size_t limit, std::size_t mid) const {
    std::size_t last_u = hi_, quiet = 0;
    bool far = false;
    for (std::size_t c = lo_; c + L_ <= hi_ && c < limit; ++c) {
      if (unsettled(c, far)) {
        last_u = c, quiet = 0, far = false;
      } else if (tremor_ && last_u < hi_ && ++quiet >= gap_) {
        far = true;
      }
    }
    if (last_u == hi_) return lo_;
    std::size_t w = last_u;
    while (w + 1 + L_ <= hi_ && w + 1 < mid && excess(w + 1) > 1 && excess(w + 1) <= excess(w)) ++w;
    return w + edge_ + mg_;
  }

  // One past the rest's last sample: before the first unsettled window from `from` to hi, the
  // motion's onset followed back to `start`; hi when there is none.
  std::size_t end(std::size_t from, std::size_t start) const {
    std::size_t first_u = hi_, quiet = 0;
    bool far = false;
    for (std::size_t c = hi_ - L_ + 1; c-- > from;) {
      if (unsettled(c, far)) {
        first_u = c, quiet = 0, far = false;
      } else if (tremor_ && first_u < hi_ && ++quiet >= gap_) {
        far = true;
      }
    }
    if (first_u == hi_) return hi_;
    std::size_t w = first_u;
    while (w > start && excess(w - 1) > 1 && excess(w - 1) <= excess(w)) --w;
    const std::size_t first = w + L_ - edge_;
    return first > mg_ ? first - mg_ : 0;
  }

 private:
  // A window is unsettled above the bounds. Under a tremor-set gyro bound, a window above it
  // after a settled stretch of kQuietGapS (counted from the motion's side: `far`) is a tremor
  // peak, not the motion: a motion's tail and onset are contiguous. Beyond such a stretch the
  // gyro counts only above kFarFactor x its bound (a hand's nudge); the accelerometer's bound
  // stays as it is (a slow lean is a motion: on the MPU-6050 file a looser accelerometer let
  // 1 deg leans into four rests, 2026-12-24).
  bool unsettled(std::size_t c, bool far) const {
    return sp_.gyr(c) > (far ? kFarFactor : 1.0) * bg_ || sp_.acc(c) > ba_;
  }
  // A motion's tail (onset) goes on past (before) the bound: windows still above the white bound
  // and still falling (rising) towards the rest belong to the motion, not to the tremor.
  double excess(std::size_t c) const {
    return std::max(sp_.gyr(c) / white_g_, sp_.acc(c) / white_a_);
  }

  const Span &sp_;
  std::size_t lo_, hi_, L_, gap_, mg_ = 0, edge_ = 1;
  double white_g_ = 0, white_a_ = 0, bg_ = 0, ba_ = 0;
  bool tremor_ = false;
};

// A step between consecutive block means m: the largest change stands out of the others (more
// than kJumpZ robust sigmas of the changes, floored at the white sigma of a change). A slow drift
// -- a hand's lean, a bias following a temperature ramp or cycle -- changes every block alike.
bool has_jump(const std::vector<double> &m, double white_var_block) {
  std::vector<double> d;
  d.reserve(m.size());
  for (std::size_t k = 1; k < m.size(); ++k) d.push_back(m[k] - m[k - 1]);
  auto median = [](std::vector<double> x) {
    std::nth_element(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(x.size() / 2), x.end());
    return x[x.size() / 2];
  };
  const double md = median(d);
  std::vector<double> dev;
  dev.reserve(d.size());
  for (double x : d) dev.push_back(std::abs(x - md));
  const double scale = std::max(1.4826 * median(dev), std::sqrt(2.0 * white_var_block));
  return *std::max_element(dev.begin(), dev.end()) > kJumpZ * scale;
}

// The two halves of [a, b) agree within the scatter of the rest's own block means (floored at
// the white sigma of a block mean): refuses a rest with a step in it (a knock, a re-placement the
// gate did not see), not a hand's slow drift.
// The means of the blocks [a + k B, a + (k + 1) B), k < K, of the six channels, appended to
// what `blocks` holds. With exact sums (integers) a block's sum is the difference of two
// prefixes, the double its own loop gives; consecutive blocks share a prefix.
void fill_blocks(const std::vector<Sample> &v, std::size_t a, std::size_t K, std::size_t B,
                 const ExactSums *exact, std::array<std::vector<double>, 6> &blocks) {
  std::size_t k0 = K;
  for (const auto &x : blocks) k0 = std::min(k0, x.size());
  if (k0 >= K) return;
  if (exact && exact->ok) {
    std::array<double, 6> p0 = exact->prefix(v, a + k0 * B);
    for (std::size_t k = k0; k < K; ++k) {
      const std::array<double, 6> p1 = exact->prefix(v, a + (k + 1) * B);
      for (std::size_t ch = 0; ch < 6; ++ch)
        if (blocks[ch].size() == k)
          blocks[ch].push_back((p1[ch] - p0[ch]) / static_cast<double>(B));
      p0 = p1;
    }
    return;
  }
  for (int ch = 0; ch < 6; ++ch) {
    std::vector<double> &all = blocks[static_cast<std::size_t>(ch)];
    for (std::size_t k = all.size(); k < K; ++k) {
      double sum = 0;
      for (std::size_t i = a + k * B; i < a + (k + 1) * B; ++i) sum += ch_of(v[i], ch);
      all.push_back(sum / static_cast<double>(B));
    }
  }
}

bool halves_agree(const std::vector<Sample> &v, std::size_t a, std::size_t b, std::size_t B,
                  const double nv[6], const ExactSums *exact,
                  std::array<std::vector<double>, 6> &blocks) {
  const std::size_t K = (b - a) / B;
  if (K < 4) return true;  // too short to split: the gate and the boundaries judged it
  fill_blocks(v, a, K, B, exact, blocks);
  for (int ch = 0; ch < 6; ++ch) {
    const std::vector<double> &all = blocks[static_cast<std::size_t>(ch)];
    const std::vector<double> m(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(K));
    double mm = 0, vb = 0;
    for (double x : m) mm += x / static_cast<double>(K);
    for (double x : m) vb += (x - mm) * (x - mm);
    const double s2 = std::max(vb / static_cast<double>(K - 1), nv[ch] / static_cast<double>(B));
    const std::size_t K1 = K / 2, K2 = K - K1;
    double m1 = 0, m2 = 0;
    for (std::size_t k = 0; k < K1; ++k) m1 += m[k] / static_cast<double>(K1);
    for (std::size_t k = K1; k < K; ++k) m2 += m[k] / static_cast<double>(K2);
    const double z = (m1 - m2) / std::sqrt(s2 * (1.0 / K1 + 1.0 / K2));
    if (std::abs(z) > kHalvesZ && has_jump(m, nv[ch] / static_cast<double>(B))) return false;
  }
  return true;
}

}  // namespace

namespace {

struct Lengths {
  std::size_t L, settle, B, keep, gap;
  explicit Lengths(const RefineSetup &rs)
      : L(std::max<std::size_t>(3,
                                static_cast<std::size_t>(std::lround(kShortWindowS * rs.rate_hz)))),
        settle(static_cast<std::size_t>(std::lround(kSettleS * rs.rate_hz))),
        B(std::max(L, static_cast<std::size_t>(std::lround(kBlockS * rs.rate_hz)))),
        keep(std::max<std::size_t>(2, rs.min_len * 3 / 4)),
        gap(std::max<std::size_t>(
            L, static_cast<std::size_t>(std::lround(kQuietGapS * rs.rate_hz)))) {}
};

// The edges of the raw run k.first..k.last between its neighbours' ends k.prev and k.next.
RefineCache::RunEdges run_edges(const std::vector<Sample> &v, const RefineCache::RunKey &k,
                                const RefineSetup &rs, const Lengths &len) {
  const std::size_t n = v.size(), L = len.L, settle = len.settle;
  const std::size_t i = k.first, j = k.last;
  const std::size_t cb = i == 0 ? i : i + rs.h, ce = j == n ? j : j - rs.h;
  RefineCache::RunEdges out;
  if (ce <= cb || ce - cb < 2 * L) return out;
  const std::size_t lo = std::max(k.prev, i > 2 * rs.w ? i - 2 * rs.w : 0);
  const std::size_t hi = std::min(k.next, j + 2 * rs.w);
  const std::size_t mid = cb + (ce - cb) / 2;
  // The edges are looked for up to settle into the core and from settle before its end (the
  // scans of Edges::start and Edges::end); a window there reaches L samples further.
  const Span sp(v, lo, hi, cb, ce, L, rs.nv, std::min(cb + settle, mid) + L + 1,
                std::max(mid, ce > settle ? ce - settle : 0), rs.exact);
  // A steady turn about the vertical keeps the accelerometer still and the gyro steady: a rest
  // turns at the session's rest rate, within the gate (kGyroGate noise variances).
  double dev = 0;
  for (int ax = 0; ax < 3; ++ax) {
    const double dm = sp.mean_gyr()[ax] - rs.gyr_rest[ax];
    dev += dm * dm / rs.nv[3 + ax] / 3.0;
  }
  out.state = 1;
  if (dev > kGyroGate) return out;
  const Edges ed(sp, cb, ce, lo, hi, L, len.gap);
  out.state = 2;
  out.start = ed.start(std::min(cb + settle, mid), mid);
  out.end = ed.end(std::max({mid, ce > settle ? ce - settle : 0, out.start}), out.start);
  return out;
}

}  // namespace

std::vector<Interval> refine_runs(const std::vector<Sample> &v, const std::vector<Interval> &raw,
                                  const RefineSetup &rs, std::size_t *n_rejected,
                                  RefineCache *cache) {
  const std::size_t n = v.size();
  const Lengths len(rs);
  RefineCache local;
  RefineCache &c = cache ? *cache : local;
  // The block means serve this call's merges; kept across the candidates they were one vector
  // per distinct rest start (~40 MB over a 1 kHz hour's 24 candidates).
  c.blocks.clear();
  auto agree = [&](std::size_t a, std::size_t b) {
    const auto it = c.halves.find({a, b});
    if (it != c.halves.end()) return it->second;
    return c.halves[{a, b}] = halves_agree(v, a, b, len.B, rs.nv, rs.exact, c.blocks[{a, len.B}]);
  };
  std::vector<Interval> out;
  std::size_t rejected = 0;
  for (std::size_t r = 0; r < raw.size(); ++r) {
    // The edges depend on the neighbours' ends only through the span they bound (run_edges'
    // lo and hi): keyed on that, a run keeps its edges when a neighbour beyond 2 W moves.
    const std::size_t i = raw[r].first, j = raw[r].last;
    const std::size_t prev = r > 0 ? raw[r - 1].last : 0;
    const std::size_t next = r + 1 < raw.size() ? raw[r + 1].first : n;
    const RefineCache::RunKey key{i, j, std::max(prev, i > 2 * rs.w ? i - 2 * rs.w : 0),
                                  std::min(next, j + 2 * rs.w)};
    auto it = c.edges.find(key);
    if (it == c.edges.end()) it = c.edges.emplace(key, run_edges(v, key, rs, len)).first;
    const RefineCache::RunEdges &e = it->second;
    if (e.state == 0) continue;
    if (e.state == 1) {
      ++rejected;
      continue;
    }
    const std::size_t start = e.start, end = e.end;
    // A gate break without an unsettled window between two runs: one rest.
    if (!out.empty() && start <= out.back().last && end > out.back().last &&
        agree(out.back().first, end)) {
      out.back().last = end;
      continue;
    }
    const std::size_t first = out.empty() ? start : std::max(start, out.back().last);
    if (end <= first || end - first < len.keep) continue;
    if (!agree(first, end)) {
      ++rejected;
      continue;
    }
    out.push_back({first, end});
  }
  if (n_rejected) *n_rejected = rejected;
  return out;
}

}  // namespace sc::fit::detect_detail
