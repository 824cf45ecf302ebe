// Fixed-point compensation (firmware/core/src/comp.c) against the double reference of
// common/src/params.c: >= 1e6 seeded random cases on each input path (int16 and int32), parameter
// sets drawn raw in the firmware formats across their (admissible) ranges, temperatures across and
// beyond -40..+85 degC, plus the clamp and saturation edges. Every set has K2 and, when the
// linked comp.c applies it (sc_comp_supports; this file is also built against the other build
// of comp.c as test_comp_accuracy_alt), G2.
//
// The reference is sc_cal_to_params(cal) (the exact double value of every fixed-point field)
// followed by sc_ref_compensate, with the Q16.16 temperature converted exactly. Where the chain
// saturates (u outside the chain's range +-2^31 internal LSB, an output outside its format, the
// int32 path's count/product clamps: comp.c), the expected value is the same double model
// evaluated with those quantities clipped (model_saturating below, checked to equal
// sc_ref_compensate whenever nothing clips), the sample must carry SC_FLAG_SATURATED, and an
// output whose model value lies beyond its format must be exactly INT32_MAX / INT32_MIN.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <random>

#include "sc/comp.h"
#include "sc/image.h"

namespace {

constexpr double kAccIntLsb = 1.0 / 4194304.0;   // 2^-22 m/s^2
constexpr double kGyrIntLsb = 1.0 / 16777216.0;  // 2^-24 rad/s
constexpr double kAccOutLsb = 1.0 / 1048576.0;   // 2^-20 m/s^2
constexpr double kGyrOutLsb = 1.0 / 4194304.0;   // 2^-22 rad/s
constexpr double kI32Max = 2147483647.0, kI32Min = -2147483648.0;

double clip(double x, double lsb, bool *clipped) {
  const double hi = kI32Max * lsb, lo = kI32Min * lsb;
  if (x > hi) {
    *clipped = true;
    return hi;
  }
  if (x < lo) {
    *clipped = true;
    return lo;
  }
  return x;
}

double poly3(const double c[4], double dt) { return c[0] + dt * (c[1] + dt * (c[2] + dt * c[3])); }
double sfac(const double s[2], double dt) { return 1.0 + s[0] * dt + s[1] * dt * dt; }

// The model of sc/params.h with the chain's saturation points of comp.c: on the int32 path
// the counts clip to [-2^23, 2^23 - 1] and w*r to the chain range; u clips to int32 of the
// internal format; each output clips to int32 of its output format (the gyro's g-sensitivity
// uses the clipped acceleration output), and the gyro output clips again after the field bias.
// `clipped` tells whether any of them did; `near_edge` whether a clipped quantity came within
// 4 internal LSB of its limit (the flag may legitimately go either way there).
struct ModelOut {
  double acc[3], gyr[3], v_abs_max = 0;
  int acc_sat[3] = {0, 0, 0}, gyr_sat[3] = {0, 0, 0};  // +-1: the output is beyond its range
  bool clipped = false, near_edge = false;
  unsigned tflags = 0;
};

void edge(double x, double lsb, bool *near) {
  const double m = 4.0 * lsb;
  if (std::fabs(x - kI32Max * lsb) < m || std::fabs(x - kI32Min * lsb) < m) *near = true;
}

// +1 / -1 when x is beyond the int32 range of its format by more than 2 LSB (the fixed-point
// output must then be exactly INT32_MAX / INT32_MIN), else 0.
int beyond(double x, double lsb) {
  if (x > (kI32Max + 2.0) * lsb) return 1;
  if (x < (kI32Min - 2.0) * lsb) return -1;
  return 0;
}

double clip_counts(double r, bool *clipped) {
  if (r > 8388607.0) {
    *clipped = true;
    return 8388607.0;
  }
  if (r < -8388608.0) {
    *clipped = true;
    return -8388608.0;
  }
  return r;
}

ModelOut model_saturating(const sc_params_t &p, const double ra_in[3], const double rg_in[3],
                          double t, bool int32_path) {
  ModelOut o;
  double ra[3], rg[3];
  for (int i = 0; i < 3; ++i) {
    ra[i] = int32_path ? clip_counts(ra_in[i], &o.clipped) : ra_in[i];
    rg[i] = int32_path ? clip_counts(rg_in[i], &o.clipped) : rg_in[i];
  }
  if (!(t >= p.t_min_degc)) {
    t = p.t_min_degc;
    o.tflags = SC_FLAG_TEMP_CLAMPED;
  } else if (t > p.t_max_degc) {
    t = p.t_max_degc;
    o.tflags = SC_FLAG_TEMP_CLAMPED;
  }
  const double dt = t - p.t_ref_degc;
  double u[3];
  for (int i = 0; i < 3; ++i) {
    double wr = p.acc.lsb_weight * ra[i];
    if (int32_path) wr = clip(wr, kAccIntLsb, &o.clipped);
    // K2 on u, itself clipped to the chain's range first (comp.c, K2).
    const double x0 = wr - poly3(p.acc.bias[i], dt);
    edge(x0, kAccIntLsb, &o.near_edge);
    const double u0 = clip(x0, kAccIntLsb, &o.clipped);
    const double x = x0 - p.acc_k2_s2_per_m[i] * u0 * u0;
    edge(x, kAccIntLsb, &o.near_edge);
    u[i] = clip(x, kAccIntLsb, &o.clipped);
  }
  for (int i = 0; i < 3; ++i) {
    const double v = p.acc.m[i][0] * u[0] + p.acc.m[i][1] * u[1] + p.acc.m[i][2] * u[2];
    o.v_abs_max = std::max(o.v_abs_max, std::fabs(v) / kAccIntLsb);
    const double y = sfac(p.acc.scale_tc[i], dt) * v;
    edge(y, kAccOutLsb, &o.near_edge);
    o.acc_sat[i] = beyond(y, kAccOutLsb);
    o.acc[i] = clip(y, kAccOutLsb, &o.clipped);
  }
  const double *a = o.acc;
  const double q[6] = {a[0] * a[0], a[1] * a[1], a[2] * a[2],
                       a[0] * a[1], a[0] * a[2], a[1] * a[2]};
  for (int i = 0; i < 3; ++i) {
    const double *g = p.g_sens_rad_s_per_mps2[i];
    double quad = 0.0;
    for (int k = 0; k < 6; ++k) quad += p.g_sens2_rad_s_per_mps2sq[i][k] * q[k];
    double wr = p.gyr.lsb_weight * rg[i];
    if (int32_path) wr = clip(wr, kGyrIntLsb, &o.clipped);
    const double x = wr - poly3(p.gyr.bias[i], dt) -
                     (g[0] * o.acc[0] + g[1] * o.acc[1] + g[2] * o.acc[2]) - quad;
    edge(x, kGyrIntLsb, &o.near_edge);
    u[i] = clip(x, kGyrIntLsb, &o.clipped);
  }
  for (int i = 0; i < 3; ++i) {
    const double v = p.gyr.m[i][0] * u[0] + p.gyr.m[i][1] * u[1] + p.gyr.m[i][2] * u[2];
    o.v_abs_max = std::max(o.v_abs_max, std::fabs(v) / kGyrIntLsb);
    const double y = sfac(p.gyr.scale_tc[i], dt) * v;
    edge(y, kGyrOutLsb, &o.near_edge);
    const double w = clip(y, kGyrOutLsb, &o.clipped) - p.field_bias_rad_s[i];
    edge(w, kGyrOutLsb, &o.near_edge);
    o.gyr_sat[i] = beyond(w, kGyrOutLsb);
    o.gyr[i] = clip(w, kGyrOutLsb, &o.clipped);
  }
  return o;
}

// ---- random parameter sets, drawn raw in the firmware formats ----

struct Rng {
  std::mt19937_64 g;
  explicit Rng(std::uint64_t seed) : g(seed) {}
  double uni(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(g); }
  std::int64_t ival(std::int64_t lo, std::int64_t hi) {
    return std::uniform_int_distribution<std::int64_t>(lo, hi)(g);
  }
  // A signed raw value whose magnitude is log-uniform in [1, 2^max_bits).
  std::int32_t logsigned(double max_bits) {
    const double mag = std::exp2(uni(0.0, max_bits));
    const double v = std::floor(mag) * (g() & 1u ? 1.0 : -1.0);
    return static_cast<std::int32_t>(v);
  }
  bool coin(double p) { return uni(0.0, 1.0) < p; }
};

// Envelope of a drawn set. kPhysical: every parameter within (generously beyond) what a MEMS
// part has; the <= 1 LSB claim of comp.c is asserted there. kWide: M up to twice nominal with
// misalignments to 0.3, scale terms to +-0.24 (s1 to +-1900 ppm/degC), biases and G across their
// whole admissible range; also <= 1 LSB. kFormat: M and the scale terms across the whole
// admissible range (sum |M_ij| < 4, |s1'| + |s2'| < 1/2): the error grows with the gain
// sum_j |M_ij| * |sf| only through the tau^k rounding; also <= 1 LSB.
enum class Env { kPhysical, kWide, kFormat };

std::int32_t q(double v, int frac) {
  std::int32_t r = 0;
  EXPECT_EQ(sc_fix_from_double(v, frac, &r), SC_OK) << v;
  return r;
}

void random_triad(Rng &r, Env env, int f, bool int32_path, int count_bits, sc_cal_triad_t *t) {
  // Weight: the largest count must stay inside the chain (|w r| < 2^31 internal LSB): int16
  // parts up to the format's 65536 LSB/count, wider parts up to 2^31 / 2^(bits-1).
  const double wmax = int32_path ? std::ldexp(1.0, 32 - count_bits) : 65535.99;
  t->lsb_weight = q(std::exp2(r.uni(0.0, std::log2(wmax))), SC_Q17_15_FRAC);
  for (int i = 0; i < 3; ++i) {
    // Bias: sum_k |c_k'| < 2^30 (C1). kPhysical to 2^26 for c0 (16 m/s^2, 4 rad/s) and
    // 2^24 for the temperature terms; the other envelopes to the admissible limit.
    const double b0 = env == Env::kPhysical ? 26.0 : 29.0;
    const double bk = env == Env::kPhysical ? 24.0 : 27.0;
    t->bias[i][0] = r.logsigned(b0);
    for (int k = 1; k < 4; ++k) t->bias[i][k] = r.logsigned(bk);
    if (env != Env::kPhysical && r.coin(0.05)) {  // at the limit of (C1): sum = 2^30 - 1
      t->bias[i][0] = (r.coin(0.5) ? 1 : -1) * ((1 << 30) - 3 * (1 << 28) - 1);
      for (int k = 1; k < 4; ++k) t->bias[i][k] = (r.coin(0.5) ? 1 : -1) * (1 << 28);
    }
    (void)f;
    for (int j = 0; j < 3; ++j) {
      double m;
      switch (env) {
        case Env::kPhysical: m = (i == j) ? r.uni(0.9, 1.1) : r.uni(-0.05, 0.05); break;
        case Env::kWide: m = (i == j) ? r.uni(0.5, 2.0) : r.uni(-0.3, 0.3); break;
        default: m = (i == j) ? r.uni(0.25, 3.99) : r.uni(-3.99, 3.99); break;
      }
      t->m[i][j] = q(m, SC_Q3_29_FRAC);
    }
    if (env == Env::kFormat) {  // keep sum_j |M_ij| < 4 (C2): shrink the off-diagonal terms
      double s = 0;
      for (int j = 0; j < 3; ++j) s += std::fabs(t->m[i][j] / 536870912.0);
      const double d = std::fabs(t->m[i][i] / 536870912.0);
      if (s >= 3.99)
        for (int j = 0; j < 3; ++j)
          if (j != i)
            t->m[i][j] = static_cast<std::int32_t>(t->m[i][j] * ((3.99 - d) / (s - d)) * 0.999);
    }
    const double smax = env == Env::kPhysical ? 0.05 : env == Env::kWide ? 0.24 : 0.2499;
    for (int k = 0; k < 2; ++k) t->scale_tc[i][k] = q(r.uni(-smax, smax), SC_Q1_31_FRAC);
  }
}

sc_cal_t random_cal(Rng &r, Env env, bool int32_path, int count_bits) {
  sc_cal_t c;
  std::memset(&c, 0, sizeof c);
  std::memcpy(c.serial, "ACC-TEST", 8);
  c.t_ref_degc = q(r.uni(-10.0, 60.0), 16);
  c.t_min_degc = q(r.uni(-45.0, -40.0), 16);
  c.t_max_degc = q(r.uni(85.0, 90.0), 16);
  random_triad(r, env, SC_Q10_22_FRAC, int32_path, count_bits, &c.acc);
  random_triad(r, env, SC_Q8_24_FRAC, int32_path, count_bits, &c.gyr);
  // G2 is drawn always (the same stream for both builds) and kept when comp.c applies it.
  static sc_cal_t probe;
  probe.g_sens2_rad_s_per_mps2sq[0][0] = 1;
  const bool g2_built = sc_comp_supports(&probe) == SC_OK;
  // G2: kPhysical to 2e-6 (rad/s)/(m/s^2)^2 per term (0.011 (deg/s)/g^2), the others to 2^-19
  // per term (the 1-LSB envelope of comp.c's G2 paragraph: sum_k |G2_ik| 2^-9 rad/s).
  const double g2_bits = env == Env::kPhysical ? 27.0 : 28.0;
  for (int i = 0; i < 3; ++i) {
    // G across its whole format range (+-8.8 (deg/s)/g per entry), the row within (C4):
    // sum_j |G_ij| + 2 sum_k |G2_ik| < 2^32 raw.
    double s2 = 0, s = 0;  // 2 sum |G2| (< 12 * 2^28 = 3.2e9) and sum |G|
    for (int k = 0; k < 6; ++k) {
      const std::int32_t v = r.logsigned(g2_bits);
      c.g_sens2_rad_s_per_mps2sq[i][k] = g2_built ? v : 0;
      s2 += 2.0 * std::fabs(static_cast<double>(c.g_sens2_rad_s_per_mps2sq[i][k]));
    }
    for (int j = 0; j < 3; ++j) {
      c.g_sens_rad_s_per_mps2[i][j] = static_cast<std::int32_t>(r.ival(INT32_MIN, INT32_MAX));
      s += std::fabs(static_cast<double>(c.g_sens_rad_s_per_mps2[i][j]));
    }
    if (s + s2 >= 4.29e9)  // shrink G so that the row sum is 4.29e9 - margin
      for (int j = 0; j < 3; ++j)
        c.g_sens_rad_s_per_mps2[i][j] =
            static_cast<std::int32_t>(c.g_sens_rad_s_per_mps2[i][j] * ((4.28e9 - s2) / s));
    // K2: kPhysical to 2e-4 s^2/m (2 mg/g^2), kWide to 2^-11 (4.8 mg/g^2), kFormat across the
    // whole format (+-9.6 mg/g^2).
    const double k2_bits = env == Env::kPhysical ? 28.5 : env == Env::kWide ? 30.0 : 30.99;
    c.acc_k2_s2_per_m[i] = r.logsigned(k2_bits);
  }
  return c;
}

struct Stats {
  double max_err = 0, sum_sq = 0;
  std::uint64_t n = 0;
  void add(double e) {
    max_err = std::max(max_err, std::fabs(e));
    sum_sq += e * e;
    ++n;
  }
  double rms() const { return n ? std::sqrt(sum_sq / static_cast<double>(n)) : 0.0; }
};

struct RunResult {
  Stats acc, gyr, acc_sat, gyr_sat;
  std::uint64_t cases = 0, saturated = 0, clamped = 0, edge = 0;
  std::uint64_t out_saturated = 0;  // outputs beyond their format, checked to be exactly saturated
};

// Draw `sets` parameter sets and `per_set` samples each; check every output.
void run_into(std::uint64_t seed, Env env, bool int32_path, int sets, int per_set, RunResult &res) {
  Rng r(seed);
  for (int s = 0; s < sets; ++s) {
    const int bits = int32_path ? static_cast<int>(r.ival(17, 24)) : 16;
    const sc_cal_t cal = random_cal(r, env, int32_path, bits);
    sc_q10_22_t fb[3];
    for (int i = 0; i < 3; ++i) fb[i] = r.logsigned(env == Env::kPhysical ? 22.0 : 30.0);
    sc_comp_t comp;
    ASSERT_EQ(sc_comp_init(&comp, &cal, fb), SC_OK);
    sc_params_t p;
    sc_cal_to_params(&cal, &p);
    for (int i = 0; i < 3; ++i) p.field_bias_rad_s[i] = fb[i] * kGyrOutLsb;
    const std::int64_t cmax = (std::int64_t{1} << (bits - 1)) - 1;
    for (int k = 0; k < per_set; ++k) {
      double ra[3], rg[3];
      sc_comp_sample_t out;
      // Temperature: -50..95 degC (clamps below -40 / above 85), 1 % exactly at a limit.
      std::int32_t tq = static_cast<std::int32_t>(r.ival(-50 * 65536, 95 * 65536));
      if (r.coin(0.01)) tq = r.coin(0.5) ? cal.t_min_degc : cal.t_max_degc;
      if (int32_path) {
        sc_raw_sample_t in;
        for (int i = 0; i < 3; ++i) {
          in.acc_lsb[i] = static_cast<std::int32_t>(r.ival(-cmax - 1, cmax));
          in.gyr_lsb[i] = static_cast<std::int32_t>(r.ival(-cmax - 1, cmax));
          ra[i] = in.acc_lsb[i];
          rg[i] = in.gyr_lsb[i];
        }
        in.temp_degc = tq;
        sc_comp_apply(&comp, &in, &out);
      } else {
        sc_raw16_sample_t in;
        for (int i = 0; i < 3; ++i) {
          in.acc_lsb[i] = static_cast<std::int16_t>(r.ival(-32768, 32767));
          in.gyr_lsb[i] = static_cast<std::int16_t>(r.ival(-32768, 32767));
          ra[i] = in.acc_lsb[i];
          rg[i] = in.gyr_lsb[i];
        }
        in.temp_degc = tq;
        sc_comp_apply16(&comp, &in, &out);
      }
      const double t = tq / 65536.0;
      const ModelOut m = model_saturating(p, ra, rg, t, int32_path);
      ++res.cases;
      ASSERT_EQ(out.flags & SC_FLAG_TEMP_CLAMPED, m.tflags);
      if (m.tflags) ++res.clamped;
      if (m.clipped) ++res.saturated;
      if (m.near_edge) ++res.edge;
      if (!m.near_edge) {
        ASSERT_EQ((out.flags & SC_FLAG_SATURATED) != 0, m.clipped) << "set " << s << " case " << k;
      }
      if (!m.clipped) {
        // Nothing clipped: the saturating model is the reference itself.
        double ar[3], gr[3];
        const unsigned fl = sc_ref_compensate(&p, ra, rg, t, ar, gr);
        ASSERT_EQ(fl, m.tflags);
        for (int i = 0; i < 3; ++i) {
          ASSERT_NEAR(ar[i], m.acc[i], 1e-9 * std::fabs(ar[i]) + 1e-12);
          ASSERT_NEAR(gr[i], m.gyr[i], 1e-9 * std::fabs(gr[i]) + 1e-12);
        }
      }
      for (int i = 0; i < 3; ++i) {
        // Where the model's output is beyond its format, the output is the saturated value.
        if (m.acc_sat[i] != 0) {
          ASSERT_EQ(out.acc_mps2[i], m.acc_sat[i] > 0 ? INT32_MAX : INT32_MIN);
          ++res.out_saturated;
        }
        if (m.gyr_sat[i] != 0) {
          ASSERT_EQ(out.gyr_rad_s[i], m.gyr_sat[i] > 0 ? INT32_MAX : INT32_MIN);
          ++res.out_saturated;
        }
        const double ea = out.acc_mps2[i] - m.acc[i] / kAccOutLsb;
        const double eg = out.gyr_rad_s[i] - m.gyr[i] / kGyrOutLsb;
        (m.clipped ? res.acc_sat : res.acc).add(ea);
        (m.clipped ? res.gyr_sat : res.gyr).add(eg);
        ASSERT_LE(std::fabs(ea), 1.0) << "acc axis " << i << " set " << s << " case " << k;
        ASSERT_LE(std::fabs(eg), 1.0) << "gyr axis " << i << " set " << s << " case " << k;
      }
    }
  }
}

RunResult run(std::uint64_t seed, Env env, bool int32_path, int sets, int per_set) {
  RunResult res;
  run_into(seed, env, int32_path, sets, per_set, res);
  return res;
}

void print(const char *name, const RunResult &r) {
  std::printf(
      "%s: %llu cases (%llu saturated, %llu outputs beyond their format, %llu temperature-clamped,"
      " %llu near a clip point)\n"
      "  acc  max %.4f LSB  rms %.4f LSB   | saturated cases: max %.4f rms %.4f\n"
      "  gyro max %.4f LSB  rms %.4f LSB   | saturated cases: max %.4f rms %.4f\n",
      name, static_cast<unsigned long long>(r.cases), static_cast<unsigned long long>(r.saturated),
      static_cast<unsigned long long>(r.out_saturated), static_cast<unsigned long long>(r.clamped),
      static_cast<unsigned long long>(r.edge), r.acc.max_err, r.acc.rms(), r.acc_sat.max_err,
      r.acc_sat.rms(), r.gyr.max_err, r.gyr.rms(), r.gyr_sat.max_err, r.gyr_sat.rms());
}

// 1,000,000 cases per input path: 500 sets x 1000 samples in each of two envelopes.
TEST(CompAccuracy, Int16PathWithin1Lsb) {
  const RunResult a = run(0x5C0301u, Env::kPhysical, false, 500, 1000);
  print("int16 physical", a);
  const RunResult b = run(0x5C0302u, Env::kWide, false, 500, 1000);
  print("int16 wide", b);
  EXPECT_GE(a.cases + b.cases, 1000000u);
  EXPECT_GT(b.saturated, 0u);
  EXPECT_GT(a.clamped, 0u);
}

TEST(CompAccuracy, Int32PathWithin1Lsb) {
  const RunResult a = run(0x5C0303u, Env::kPhysical, true, 500, 1000);
  print("int32 physical", a);
  const RunResult b = run(0x5C0304u, Env::kWide, true, 500, 1000);
  print("int32 wide", b);
  EXPECT_GE(a.cases + b.cases, 1000000u);
}

// The admissible extremes of M and the scale terms (sum_j |M_ij| to 4, |sf - 1| to 1/2): still
// <= 1 LSB (u's rounding residual keeps M's gain from amplifying it), and outputs beyond their
// format come out exactly saturated.
TEST(CompAccuracy, FormatExtremesWithin1Lsb) {
  const RunResult a = run(0x5C0305u, Env::kFormat, false, 200, 500);
  print("int16 format-extreme", a);
  const RunResult b = run(0x5C0306u, Env::kFormat, true, 200, 500);
  print("int32 format-extreme", b);
  EXPECT_GT(b.out_saturated, 0u);
}

// G2 is always built: a set with a G2 term is accepted (sc_comp_supports, sc_comp_init) and
// applied: the same sample differs from the one of the set without it, by the model's amount
// (the runs above hold every output to 1 LSB of the reference).
TEST(CompBuild, Gsens2IsAppliedNeverIgnored) {
  Rng r(0x5C0307u);
  sc_cal_t cal = random_cal(r, Env::kPhysical, false, 16);
  cal.g_sens2_rad_s_per_mps2sq[1][3] = -(1 << 27);
  ASSERT_EQ(sc_cal_validate(&cal), SC_OK);
  EXPECT_EQ(sc_comp_supports(&cal), SC_OK);
  sc_comp_t c, c0;
  ASSERT_EQ(sc_comp_init(&c, &cal, nullptr), SC_OK);
  sc_cal_t cal0 = cal;
  cal0.g_sens2_rad_s_per_mps2sq[1][3] = 0;
  ASSERT_EQ(sc_comp_init(&c0, &cal0, nullptr), SC_OK);
  const sc_raw16_sample_t in = {{12000, -9000, 7000}, {100, -200, 300}, 30 * 65536};
  sc_comp_sample_t o, o0;
  sc_comp_apply16(&c, &in, &o);
  sc_comp_apply16(&c0, &in, &o0);
  EXPECT_EQ(o.gyr_rad_s[0], o0.gyr_rad_s[0]);
  EXPECT_EQ(o.gyr_rad_s[2], o0.gyr_rad_s[2]);
  // The G2 term's share of gyro y, against the double reference's (within 2 output LSB).
  sc_params_t p, p0;
  sc_cal_to_params(&cal, &p);
  sc_cal_to_params(&cal0, &p0);
  const double ra[3] = {12000, -9000, 7000}, rg[3] = {100, -200, 300};
  double a[3], w[3], a0[3], w0[3];
  sc_ref_compensate(&p, ra, rg, 30.0, a, w);
  sc_ref_compensate(&p0, ra, rg, 30.0, a0, w0);
  const double expect_lsb = (w[1] - w0[1]) * 4194304.0;
  ASSERT_GT(std::abs(expect_lsb), 4.0);  // a term the test can see
  EXPECT_NEAR(static_cast<double>(o.gyr_rad_s[1] - o0.gyr_rad_s[1]), expect_lsb, 2.0);
  EXPECT_STREQ(sc_status_str(SC_ERR_UNSUPPORTED), "term not supported by this firmware build");
}

}  // namespace
