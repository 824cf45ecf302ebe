// strapcal host — IMU simulator (sim.hpp; docs/formats.md "Simulator").
#include "io/constants.hpp"
#include "sim/sim.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <set>

#include "io/error.hpp"
#include "io/files.hpp"
#include "io/session_csv.hpp"
#include "sc/image.h"
#include "sim/detail.hpp"
#include "sim/traits.hpp"

namespace sc::sim {

using nlohmann::json;

namespace {

// Normal deviates: Marsaglia's polar form of the Box-Muller transform on 53-bit uniforms of a
// std::mt19937_64 (whose output sequence is fixed by the standard), so the stream does not depend
// on the standard library's normal_distribution. Both values of each pair are used; the polar
// form needs one log and one sqrt per pair and no sin/cos (about 1.27 uniform pairs per pair).
class Normal {
 public:
  explicit Normal(std::uint64_t seed) : eng_(seed) {}
  double operator()() {
    if (have_) {
      have_ = false;
      return spare_;
    }
    double u, v, s;
    do {
      u = static_cast<double>(eng_() >> 11) * 0x1.0p-52 - 1.0;  // [-1, 1)
      v = static_cast<double>(eng_() >> 11) * 0x1.0p-52 - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double f = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = v * f;
    have_ = true;
    return u * f;
  }
  double uniform() { return static_cast<double>(eng_() >> 11) * 0x1.0p-53; }

 private:
  std::mt19937_64 eng_;
  double spare_ = 0;
  bool have_ = false;
};

// Independent streams for the unit draw and the noise: the seed mixed with distinct constants
// through splitmix64 (a bijection, so distinct seeds stay distinct).
std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
constexpr std::uint64_t kUnitStream = 0x756E6974ull;    // "unit"
constexpr std::uint64_t kNoiseStream = 0x6E6F6973ull;   // "nois"
constexpr std::uint64_t kTimeStream = 0x74696D65ull;    // "time": jitter and dropped samples
constexpr std::uint64_t kTremorStream = 0x7472656Dull;  // "trem": tremor waveform

void quat_mul(const double a[4], const double b[4], double out[4]) {
  const double w = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
  const double x = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
  const double y = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
  const double z = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
  out[0] = w;
  out[1] = x;
  out[2] = y;
  out[3] = z;
}

void quat_axis_angle(const double n[3], double angle, double q[4]) {
  const double s = std::sin(0.5 * angle);
  q[0] = std::cos(0.5 * angle);
  q[1] = n[0] * s;
  q[2] = n[1] * s;
  q[3] = n[2] * s;
}

void quat_normalise(double q[4]) {
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  for (int i = 0; i < 4; ++i) q[i] /= n;
}

using detail::normalise3;

// Allan variance of a first-order Gauss-Markov process of unit variance and correlation time T at
// averaging time tau (from its autocorrelation exp(-|s|/T)):
//   AVAR = (T / tau^2) * (2 tau - T (3 - 4 e^(-tau/T) + e^(-2 tau/T)))
double gm_avar_unit(double T, double tau) {
  const double e = std::exp(-tau / T);
  return T / (tau * tau) * (2.0 * tau - T * (3.0 - 4.0 * e + e * e));
}

std::vector<double> gm_taus(const NoiseModel &nm) {
  std::vector<double> taus;
  if (!(nm.bi_tau_min_s > 0) || !(nm.bi_tau_max_s >= nm.bi_tau_min_s))
    throw Error("noise model: need 0 < bi_tau_min_s <= bi_tau_max_s");
  const double step = std::sqrt(10.0);  // half a decade
  for (double t = nm.bi_tau_min_s; t <= nm.bi_tau_max_s * 1.0001; t *= step) taus.push_back(t);
  return taus;
}

// sigma of each Gauss-Markov component per unit of bias instability B: the sum's Allan deviation
// peaks at 0.664 B (IEEE Std 952 flicker floor sqrt(2 ln 2 / pi) B).
double gm_sigma_per_b(const std::vector<double> &taus) {
  double best = 0;
  for (double lt = -3; lt <= 6; lt += 0.01) {
    const double tau = std::pow(10.0, lt);
    double s = 0;
    for (double T : taus) s += gm_avar_unit(T, tau);
    best = std::max(best, std::sqrt(s));
  }
  return std::sqrt(2.0 * std::log(2.0) / kPi) / best;
}

double draw_signed(Normal &rng, double lo, double hi) {
  const double mag = lo + (hi - lo) * rng.uniform();
  return rng.uniform() < 0.5 ? -mag : mag;
}

}  // namespace

void quat_from_rpy(const double rpy[3], double q[4]) {
  const double ex[3] = {1, 0, 0}, ey[3] = {0, 1, 0}, ez[3] = {0, 0, 1};
  double qx[4], qy[4], qz[4], t[4];
  quat_axis_angle(ex, rpy[0], qx);
  quat_axis_angle(ey, rpy[1], qy);
  quat_axis_angle(ez, rpy[2], qz);
  quat_mul(qz, qy, t);
  quat_mul(t, qx, q);
}

void quat_rotate(const double q[4], const double v[3], double out[3]) {
  // v' = v + 2 w (u x v) + 2 u x (u x v), u = (x, y, z)
  const double ux = q[1], uy = q[2], uz = q[3], w = q[0];
  const double cx = uy * v[2] - uz * v[1], cy = uz * v[0] - ux * v[2], cz = ux * v[1] - uy * v[0];
  const double dx = uy * cz - uz * cy, dy = uz * cx - ux * cz, dz = ux * cy - uy * cx;
  out[0] = v[0] + 2.0 * (w * cx + dx);
  out[1] = v[1] + 2.0 * (w * cy + dy);
  out[2] = v[2] + 2.0 * (w * cz + dz);
}

void quat_rotate_inv(const double q[4], const double v[3], double out[3]) {
  const double c[4] = {q[0], -q[1], -q[2], -q[3]};
  quat_rotate(c, v, out);
}

double nominal_acc_weight_mps2(const SensorSpec &s) {
  return 2.0 * s.acc_range_g * kStandardGravity_mps2 / std::ldexp(1.0, s.acc_bits);
}
double nominal_gyr_weight_rad_s(const SensorSpec &s) {
  return 2.0 * s.gyr_range_dps * kRadPerDeg / std::ldexp(1.0, s.gyr_bits);
}

NoiseModel default_noise() {
  NoiseModel n;
  for (int i = 0; i < 3; ++i) {
    n.acc.white[i] = 70e-6 * kStandardGravity_mps2;             // 70 ug/sqrt(Hz)
    n.acc.bias_instability[i] = 20e-6 * kStandardGravity_mps2;  // 20 ug
    n.acc.bias_random_walk[i] = 1e-5;                           // m/s^2/sqrt(s)
    n.gyr.white[i] = 0.004 * kRadPerDeg;                        // 0.004 deg/s/sqrt(Hz)
    n.gyr.bias_instability[i] = 3.0 * kRadPerDeg / 3600.0;      // 3 deg/h
    n.gyr.bias_random_walk[i] = 5e-7;                           // rad/s/sqrt(s)
  }
  return n;
}

NoiseModel no_noise() {
  NoiseModel n;
  n.temp_white_degc = 0;
  n.quantise = false;
  return n;
}

sc_params_t random_unit(std::uint64_t seed, const SensorSpec &spec) {
  Normal rng(splitmix64(seed ^ splitmix64(kUnitStream)));
  sc_params_t p;
  sc_params_identity(&p, nominal_acc_weight_mps2(spec), nominal_gyr_weight_rad_s(spec));
  // Magnitudes (drawn uniformly between the bounds, random sign): docs/formats.md.
  const double acc_c[4][2] = {{0.05, 0.5}, {1e-4, 2e-3}, {1e-6, 2e-5}, {1e-8, 2e-7}};
  const double gyr_c[4][2] = {{2e-3, 2e-2}, {2e-5, 2e-4}, {2e-7, 2e-6}, {2e-9, 2e-8}};
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 4; ++k) {
      p.acc.bias[i][k] = draw_signed(rng, acc_c[k][0], acc_c[k][1]);
      p.gyr.bias[i][k] = draw_signed(rng, gyr_c[k][0], gyr_c[k][1]);
    }
    for (int j = 0; j < 3; ++j) {
      if (i == j) {
        p.acc.m[i][j] = 1.0 + draw_signed(rng, 1e-3, 1e-2);
        p.gyr.m[i][j] = 1.0 + draw_signed(rng, 1e-3, 1e-2);
      } else {
        p.acc.m[i][j] = j < i ? draw_signed(rng, 5e-4, 5e-3) : 0.0;  // lower-triangular
        p.gyr.m[i][j] = draw_signed(rng, 5e-4, 5e-3);
      }
      p.g_sens_rad_s_per_mps2[i][j] = draw_signed(rng, 2e-5, 2e-4);
    }
    p.acc.scale_tc[i][0] = draw_signed(rng, 2e-5, 2e-4);
    p.acc.scale_tc[i][1] = draw_signed(rng, 1e-7, 1e-6);
    p.gyr.scale_tc[i][0] = draw_signed(rng, 2e-5, 2e-4);
    p.gyr.scale_tc[i][1] = draw_signed(rng, 1e-7, 1e-6);
  }
  char serial[32];
  std::snprintf(serial, sizeof serial, "SIM-%llu", static_cast<unsigned long long>(seed));
  if (std::strlen(serial) > SC_SERIAL_LEN)
    std::snprintf(serial, sizeof serial, "SIM-%012llx",
                  static_cast<unsigned long long>(seed & 0xFFFFFFFFFFFFull));
  std::memset(p.serial, 0, sizeof p.serial);
  std::memcpy(p.serial, serial, std::strlen(serial));
  p.cal_id = 0;
  // Snap to the firmware formats so the truth is exactly what an image can carry.
  sc_cal_t cal;
  check(sc_cal_from_params(&p, &cal), "random unit: quantise to the firmware formats");
  // The terms the image does not carry (K2, G2, overload settings) come back 0
  // (sc_cal_to_params zeroes the set): add_nonlinear_truth sets K2 and G2 after this.
  sc_params_t q{};
  sc_cal_to_params(&cal, &q);
  return q;
}

// ---- simulation ---------------------------------------------------------------------------------

namespace {

// Resolved segment: absolute times, start attitude, body-fixed rotation.
struct Leg {
  Segment::Kind kind;
  double t0, t1;
  double q0[4], q1[4];
  double n[3];            // unit axis (body)
  double angle;           // rad
  double f_b[3], w_b[3];  // at rest: specific force and Earth rate in the body frame
  double tremor;          // rest: tremor rms per axis, rad
  // spin: held rate (rad/s) and ramp time (s)
  double spin_rad_s = 0, ramp_s = 0;
};

// Piecewise-linear temperature with self-heating.
class TempProfile {
 public:
  explicit TempProfile(const Plan &p) : heat_(p.self_heat_degc), tau_(p.self_heat_tau_s) {
    t_.push_back(0.0);
    v_.push_back(p.initial_temp_degc);
    double t = 0;
    for (const Segment &s : p.segments) {
      t += s.duration_s;
      if (std::isfinite(s.temp_end_degc)) {
        t_.push_back(t);
        v_.push_back(s.temp_end_degc);
      }
    }
  }
  // Monotone queries (time never decreases between calls) are O(1) amortised.
  double at(double t) {
    while (k_ + 1 < t_.size() && t_[k_ + 1] <= t) ++k_;
    double T;
    if (k_ + 1 >= t_.size())
      T = v_.back();
    else {
      const double a = (t - t_[k_]) / (t_[k_ + 1] - t_[k_]);
      T = v_[k_] + a * (v_[k_ + 1] - v_[k_]);
    }
    if (heat_ != 0) T += heat_ * (1.0 - std::exp(-t / tau_));
    return T;
  }
  double eval(double t) const {
    TempProfile c = *this;
    c.k_ = 0;
    return c.at(t);
  }

 private:
  std::vector<double> t_, v_;
  double heat_, tau_;
  std::size_t k_ = 0;
};

// G2 q(f) of one gyro axis (sc/params.h: q = ax^2, ay^2, az^2, ax ay, ax az, ay az).
double gsens2_of(const double g2[SC_GSENS2_TERMS], const double f[3]) {
  const double q[SC_GSENS2_TERMS] = {f[0] * f[0], f[1] * f[1], f[2] * f[2],
                                     f[0] * f[1], f[0] * f[2], f[1] * f[2]};
  double s = 0;
  for (int k = 0; k < SC_GSENS2_TERMS; ++k) s += g2[k] * q[k];
  return s;
}

struct Triad {
  Eigen::Matrix3d minv;
  double bias[3][4];
  double s[3][2];
  double w;
};

Triad triad_of(const sc_triad_params_t &t, const char *what) {
  Triad r;
  Eigen::Matrix3d m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = t.m[i][j];
  Eigen::FullPivLU<Eigen::Matrix3d> lu(m);
  if (!lu.isInvertible() || !(std::fabs(m.determinant()) > 1e-6))
    throw Error(std::string("simulate: the truth's ") + what + " matrix M is singular");
  r.minv = lu.inverse();
  std::memcpy(r.bias, t.bias, sizeof r.bias);
  std::memcpy(r.s, t.scale_tc, sizeof r.s);
  r.w = t.lsb_weight;
  if (!(r.w > 0) || !std::isfinite(r.w))
    throw Error(std::string("simulate: the truth's ") + what + " lsb_weight must be > 0");
  return r;
}

// One axis' slow noise: Gauss-Markov components plus a random walk.
struct SlowNoise {
  std::vector<double> gm;  // state per component
  double rw = 0;
  double sum() const {
    double s = rw;
    for (double x : gm) s += x;
    return s;
  }
};

}  // namespace

SimResult simulate(const sc_params_t &truth, const Plan &plan, const Config &cfg) {
  if (plan.segments.empty()) throw Error("simulate: the plan has no segments");
  if (!(cfg.rate_hz > 0) || !std::isfinite(cfg.rate_hz)) throw Error("simulate: rate must be > 0");
  if (cfg.sensor.acc_bits < 2 || cfg.sensor.acc_bits > 32 || cfg.sensor.gyr_bits < 2 ||
      cfg.sensor.gyr_bits > 32)
    throw Error("simulate: sensor bit widths must be 2..32");
  const Triad ta = triad_of(truth.acc, "accelerometer");
  const Triad tg = triad_of(truth.gyr, "gyro");

  SimResult res;
  res.truth = truth;
  res.plan = plan;
  res.lat_deg = cfg.lat_deg;
  res.g_mps2 = cfg.g_mps2 > 0 ? cfg.g_mps2 : normal_gravity_mps2(cfg.lat_deg, cfg.alt_m);
  res.earth_rate_rad_s = kEarthRate_rad_s;
  const double g = res.g_mps2;
  const double f_world[3] = {0, 0, g};  // specific force at rest, ENU: up
  const double lat = cfg.lat_deg * kRadPerDeg;
  const double wie_world[3] = {0, kEarthRate_rad_s * std::cos(lat),
                               kEarthRate_rad_s * std::sin(lat)};

  // Resolve the plan into legs with exact attitudes.
  std::vector<Leg> legs;
  {
    double q[4];
    const double rpy[3] = {plan.initial_rpy_deg[0] * kRadPerDeg,
                           plan.initial_rpy_deg[1] * kRadPerDeg,
                           plan.initial_rpy_deg[2] * kRadPerDeg};
    quat_from_rpy(rpy, q);
    double t = 0;
    for (std::size_t i = 0; i < plan.segments.size(); ++i) {
      const Segment &s = plan.segments[i];
      if (!(s.duration_s > 0) || !std::isfinite(s.duration_s))
        throw Error("simulate: segment " + std::to_string(i) + " has a non-positive duration");
      Leg l;
      l.kind = s.kind;
      l.t0 = t;
      l.t1 = t + s.duration_s;
      std::memcpy(l.q0, q, sizeof q);
      l.n[0] = 1;
      l.n[1] = l.n[2] = 0;
      l.angle = 0;
      l.tremor = s.kind == Segment::Kind::Rest ? s.tremor_rms_rad : 0.0;
      if (!(l.tremor >= 0) || !std::isfinite(l.tremor))
        throw Error("simulate: segment " + std::to_string(i) + ": tremor must be >= 0");
      if (s.kind == Segment::Kind::Rotate) {
        if (!normalise3(s.axis, l.n))
          throw Error("simulate: segment " + std::to_string(i) + ": zero axis");
        l.angle = s.angle_deg * kRadPerDeg;
      } else if (s.kind == Segment::Kind::Spin) {
        // A world-fixed axis a_w is the body-fixed axis n = C0^T a_w: turning about n keeps
        // C n = a_w, so the body-axis machinery below is exact for a table's turn.
        double aw[3];
        if (!normalise3(s.axis, aw))
          throw Error("simulate: segment " + std::to_string(i) + ": zero table axis");
        if (!(s.ramp_s >= 0 && s.ramp_s <= 0.5 * s.duration_s) || !std::isfinite(s.rate_dps))
          throw Error("simulate: segment " + std::to_string(i) +
                      ": a spin needs a finite rate and 0 <= ramp_s <= duration / 2");
        quat_rotate_inv(q, aw, l.n);
        l.spin_rad_s = s.rate_dps * kRadPerDeg;
        l.ramp_s = s.ramp_s;
        l.angle = l.spin_rad_s * (s.duration_s - s.ramp_s);
      } else if (s.kind == Segment::Kind::FaceUp) {
        // Shortest arc in the body frame taking the target u to the current up direction z_b:
        // axis u x z_b, angle between them. Then C' = C R(axis, angle) has C' u = up.
        double u[3], zb[3];
        const double ez[3] = {0, 0, 1};
        if (!normalise3(s.up, u))
          throw Error("simulate: segment " + std::to_string(i) + ": zero up vector");
        quat_rotate_inv(q, ez, zb);
        const double c[3] = {u[1] * zb[2] - u[2] * zb[1], u[2] * zb[0] - u[0] * zb[2],
                             u[0] * zb[1] - u[1] * zb[0]};
        const double sn = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
        const double cs = u[0] * zb[0] + u[1] * zb[1] + u[2] * zb[2];
        l.angle = std::atan2(sn, cs);
        if (sn > 1e-9) {
          for (int k = 0; k < 3; ++k) l.n[k] = c[k] / sn;
        } else if (cs < 0) {
          // Antiparallel: any axis perpendicular to u; take the body axis least aligned with u.
          int k = 0;
          for (int a = 1; a < 3; ++a)
            if (std::fabs(u[a]) < std::fabs(u[k])) k = a;
          double e[3] = {0, 0, 0};
          e[k] = 1;
          const double p[3] = {u[1] * e[2] - u[2] * e[1], u[2] * e[0] - u[0] * e[2],
                               u[0] * e[1] - u[1] * e[0]};
          normalise3(p, l.n);
          l.angle = kPi;
        } else {
          l.angle = 0;
        }
      }
      double dq[4];
      quat_axis_angle(l.n, l.angle, dq);
      quat_mul(l.q0, dq, l.q1);
      quat_normalise(l.q1);
      std::memcpy(q, l.q1, sizeof q);
      quat_rotate_inv(l.q0, f_world, l.f_b);
      quat_rotate_inv(l.q0, wie_world, l.w_b);
      legs.push_back(l);
      t = l.t1;
    }
  }
  const double total_s = legs.back().t1;
  const double rate = cfg.rate_hz;
  // Samples at t_k = k / rate for t_k < total.
  auto first_at_or_after = [&](double t) -> std::size_t {
    double k = std::ceil(t * rate);
    while (k > 0 && (k - 1) / rate >= t) k -= 1;  // guard the rounding of t * rate
    while (k / rate < t) k += 1;
    return static_cast<std::size_t>(k);
  };
  const std::size_t n_nominal = first_at_or_after(total_s);
  if (n_nominal == 0) throw Error("simulate: the plan is shorter than one sample period");
  if (!(cfg.jitter_frac >= 0 && cfg.jitter_frac <= 0.5))
    throw Error("simulate: jitter must be 0..0.5 of the sample period");
  if (!(cfg.drop_rate >= 0 && cfg.drop_rate <= 0.5))
    throw Error("simulate: drop rate must be 0..0.5");
  // Sample times (jitter) and dropped samples, from their own stream.
  std::vector<double> times;
  std::vector<unsigned char> dropped(n_nominal, 0);
  times.reserve(n_nominal);
  {
    Normal trng(splitmix64(cfg.seed ^ splitmix64(kTimeStream)));
    int run = 0;
    for (std::size_t k = 0; k < n_nominal; ++k) {
      double t = double(k) / rate;
      if (cfg.jitter_frac > 0) {
        t = (double(k) + cfg.jitter_frac * (2 * trng.uniform() - 1)) / rate;
        t = std::min(std::max(t, 0.0), std::nextafter(total_s, 0.0));
      }
      if (cfg.drop_rate > 0 && k > 0 && run < kMaxDropRun && trng.uniform() < cfg.drop_rate) {
        dropped[k] = 1;
        ++run;
        ++res.dropped_samples;
        continue;
      }
      run = 0;
      times.push_back(t);
    }
  }
  const std::size_t n_samples = times.size();
  auto index_at_or_after = [&](double t) -> std::size_t {
    return static_cast<std::size_t>(std::lower_bound(times.begin(), times.end(), t) -
                                    times.begin());
  };
  const detail::Tremor tremor(splitmix64(cfg.seed ^ splitmix64(kTremorStream)));

  TempProfile temp(plan);
  ThermalState thermal(cfg.thermal);
  const TempProfile &temp_c = temp;
  for (const Leg &l : legs) {
    IntervalTruth it;
    it.kind = l.kind;
    it.begin = index_at_or_after(l.t0);
    it.end = index_at_or_after(l.t1);
    it.t_begin_s = l.t0;
    it.t_end_s = l.t1;
    std::memcpy(it.q_begin, l.q0, sizeof it.q_begin);
    std::memcpy(it.q_end, l.q1, sizeof it.q_end);
    std::memcpy(it.axis_body, l.n, sizeof it.axis_body);
    it.angle_rad = l.angle;
    if (l.kind == Segment::Kind::Rest) {
      quat_rotate_inv(l.q0, f_world, it.f_body_mps2);
      quat_rotate_inv(l.q0, wie_world, it.w_body_rad_s);
      res.rest_intervals.push_back(res.intervals.size());
    }
    it.temp_begin_degc = temp_c.eval(l.t0);
    it.temp_end_degc = temp_c.eval(l.t1);
    res.intervals.push_back(it);
  }

  // Noise set-up.
  const NoiseModel &nm = cfg.noise;
  Normal rng(splitmix64(cfg.seed ^ splitmix64(kNoiseStream)));
  const std::vector<double> taus = gm_taus(nm);
  const double gm_per_b = gm_sigma_per_b(taus);
  const std::size_t slow_every = std::max<std::size_t>(1, std::size_t(std::floor(rate / 100.0)));
  const double h_slow = double(slow_every) / rate;
  // Each Gauss-Markov component is stepped every gm_every[c] sub-grid ticks, at most 1/100 of
  // its correlation time (its own exact transition over that step), so the long ones cost little.
  std::vector<double> gm_phi(taus.size()), gm_q(taus.size());
  std::vector<std::size_t> gm_every(taus.size());
  for (std::size_t c = 0; c < taus.size(); ++c) {
    gm_every[c] = std::max<std::size_t>(1, std::size_t(std::floor(taus[c] / (100.0 * h_slow))));
    gm_phi[c] = std::exp(-double(gm_every[c]) * h_slow / taus[c]);
    gm_q[c] = std::sqrt(1.0 - gm_phi[c] * gm_phi[c]);
  }
  std::size_t tick = 0;
  SlowNoise slow[6];
  double white_sig[6], gm_sig[6], rw_sig[6];
  bool any_slow = false;
  for (int a = 0; a < 6; ++a) {
    const TriadNoise &tn = a < 3 ? nm.acc : nm.gyr;
    const int i = a % 3;
    white_sig[a] = tn.white[i] * std::sqrt(rate);
    gm_sig[a] = tn.bias_instability[i] * gm_per_b;
    rw_sig[a] = tn.bias_random_walk[i] * std::sqrt(h_slow);
    if (!(white_sig[a] >= 0) || !(gm_sig[a] >= 0) || !(rw_sig[a] >= 0))
      throw Error("simulate: noise terms must be finite and >= 0");
    slow[a].gm.assign(taus.size(), 0.0);
    if (gm_sig[a] > 0) {
      any_slow = true;
      for (double &x : slow[a].gm) x = gm_sig[a] * rng();  // stationary start
    }
    if (rw_sig[a] > 0) any_slow = true;
  }
  const double acc_hi = std::ldexp(1.0, cfg.sensor.acc_bits - 1) - 1.0;
  const double acc_lo = -std::ldexp(1.0, cfg.sensor.acc_bits - 1);
  const double gyr_hi = std::ldexp(1.0, cfg.sensor.gyr_bits - 1) - 1.0;
  const double gyr_lo = -std::ldexp(1.0, cfg.sensor.gyr_bits - 1);
  const double temp_lsb = cfg.sensor.temp_lsb_degc;

  Session &ses = res.session;
  ses.acc_unit = AccUnit::Lsb;
  ses.gyr_unit = GyrUnit::Lsb;
  ses.has_temp = true;
  ses.source = "simulated (plan " + plan.name + ", seed " + std::to_string(cfg.seed) + ")";
  ses.samples.resize(n_samples);
  if (cfg.record_truth) res.truth_samples.resize(n_samples);

  const std::size_t progress_every = std::max<std::size_t>(1, n_nominal / 100);
  std::size_t li = 0;
  std::size_t out = 0;  // index of the next kept sample
  double f_b[3], w_b[3];
  double slow_val[6] = {0, 0, 0, 0, 0, 0};
  for (int a = 0; a < 6; ++a) slow_val[a] = slow[a].sum();
  for (std::size_t k = 0; k < n_nominal; ++k) {
    // Slow noise on its sub-grid of the nominal sample clock (dropped samples included).
    if (any_slow && k % slow_every == 0 && k > 0) {
      ++tick;
      for (int a = 0; a < 6; ++a) {
        if (gm_sig[a] > 0)
          for (std::size_t c = 0; c < taus.size(); ++c)
            if (tick % gm_every[c] == 0)
              slow[a].gm[c] = gm_phi[c] * slow[a].gm[c] + gm_sig[a] * gm_q[c] * rng();
        if (rw_sig[a] > 0) slow[a].rw += rw_sig[a] * rng();
        slow_val[a] = slow[a].sum();
      }
    }
    if (dropped[k]) {
      // The draws of the missing sample, so that the kept samples have the same noise as with
      // no sample dropped (same count and order as below).
      for (int a = 0; a < 6; ++a)
        if (white_sig[a] > 0) rng();
      if (nm.temp_white_degc > 0) rng();
      continue;
    }
    const double t = times[out];
    while (li + 1 < legs.size() && t >= legs[li].t1) ++li;
    const Leg &l = legs[li];
    if (l.kind == Segment::Kind::Rest && l.tremor > 0) {
      double th[3], dth[3], dq[4], q[4], jr[3];
      tremor.at(t, l.t0, l.t1, l.tremor, th, dth);
      const double a = std::sqrt(th[0] * th[0] + th[1] * th[1] + th[2] * th[2]);
      double n[3] = {1, 0, 0};
      if (a > 0)
        for (int i = 0; i < 3; ++i) n[i] = th[i] / a;
      quat_axis_angle(n, a, dq);
      quat_mul(l.q0, dq, q);
      quat_rotate_inv(q, f_world, f_b);
      quat_rotate_inv(q, wie_world, w_b);
      detail::right_jacobian_times(th, dth, jr);
      for (int i = 0; i < 3; ++i) w_b[i] += jr[i];
    } else if (l.kind == Segment::Kind::Spin) {
      double phi, rate_rad_s, dq[4], q[4];
      detail::spin_profile(l.spin_rad_s, l.ramp_s, l.t1 - l.t0, t - l.t0, phi, rate_rad_s);
      quat_axis_angle(l.n, phi, dq);
      quat_mul(l.q0, dq, q);
      quat_rotate_inv(q, f_world, f_b);
      quat_rotate_inv(q, wie_world, w_b);
      for (int i = 0; i < 3; ++i) w_b[i] += l.n[i] * rate_rad_s;
    } else if (l.kind == Segment::Kind::Rest || l.angle == 0) {
      std::memcpy(f_b, l.f_b, sizeof f_b);
      std::memcpy(w_b, l.w_b, sizeof w_b);
    } else {
      // Rest-to-rest profile: phi(x) = angle (x - sin(2 pi x) / (2 pi)), x = (t - t0) / D;
      // rate = angle / D (1 - cos(2 pi x)): zero rate and zero angular acceleration at both ends.
      const double D = l.t1 - l.t0;
      const double x = (t - l.t0) / D;
      const double phi = l.angle * (x - std::sin(2 * kPi * x) / (2 * kPi));
      const double rate_rad_s = l.angle / D * (1.0 - std::cos(2 * kPi * x));
      double dq[4], q[4];
      quat_axis_angle(l.n, phi, dq);
      quat_mul(l.q0, dq, q);
      quat_rotate_inv(q, f_world, f_b);
      quat_rotate_inv(q, wie_world, w_b);
      for (int i = 0; i < 3; ++i) w_b[i] += l.n[i] * rate_rad_s;
    }
    const double T_true = temp.at(t);
    // The temperature the sensing structure is at: the true one, or lagging it
    // (sim/thermal_effects.hpp).
    const double T_sense = thermal.step(t, T_true);

    // Invert the model (sc/params.h) at that temperature, clamped to the truth's range.
    double Tc = T_sense;
    if (!(Tc >= truth.t_min_degc))
      Tc = truth.t_min_degc;
    else if (Tc > truth.t_max_degc)
      Tc = truth.t_max_degc;
    const double dTb = Tc - truth.t_ref_degc;
    Sample &smp = ses.samples[out];
    smp.t_s = t;
    bool sat = false;
    {
      Eigen::Vector3d v;
      for (int i = 0; i < 3; ++i) v[i] = f_b[i] / (1.0 + ta.s[i][0] * dTb + ta.s[i][1] * dTb * dTb);
      const Eigen::Vector3d u = ta.minv * v;
      for (int i = 0; i < 3; ++i) {
        const double *c = ta.bias[i];
        const double b =
            c[0] + dTb * (c[1] + dTb * (c[2] + dTb * c[3])) + thermal.acc_extra(i, dTb);
        double n = slow_val[i];
        if (white_sig[i] > 0) n += white_sig[i] * rng();
        double r = (acc_k2_inverse(u[i], truth.acc_k2_s2_per_m[i]) + b + n) / ta.w;
        if (nm.quantise) r = std::nearbyint(r);
        if (r > acc_hi) {
          r = acc_hi;
          sat = true;
        }
        if (r < acc_lo) {
          r = acc_lo;
          sat = true;
        }
        smp.acc[i] = r;
      }
    }
    {
      Eigen::Vector3d v;
      for (int i = 0; i < 3; ++i)
        v[i] = (w_b[i] + truth.field_bias_rad_s[i]) /
               (1.0 + tg.s[i][0] * dTb + tg.s[i][1] * dTb * dTb);
      const Eigen::Vector3d u = tg.minv * v;
      for (int i = 0; i < 3; ++i) {
        const double *c = tg.bias[i];
        const double *G = truth.g_sens_rad_s_per_mps2[i];
        const double b = c[0] + dTb * (c[1] + dTb * (c[2] + dTb * c[3])) +
                         thermal.gyr_extra(i, dTb) +
                         (G[0] * f_b[0] + G[1] * f_b[1] + G[2] * f_b[2]) +
                         gsens2_of(truth.g_sens2_rad_s_per_mps2sq[i], f_b);
        double n = slow_val[3 + i];
        if (white_sig[3 + i] > 0) n += white_sig[3 + i] * rng();
        double r = (u[i] + b + n) / tg.w;
        if (nm.quantise) r = std::nearbyint(r);
        if (r > gyr_hi) {
          r = gyr_hi;
          sat = true;
        }
        if (r < gyr_lo) {
          r = gyr_lo;
          sat = true;
        }
        smp.gyr[i] = r;
      }
    }
    if (sat) ++res.saturated_samples;
    double Trec = T_true;
    if (nm.temp_white_degc > 0) Trec += nm.temp_white_degc * rng();
    if (temp_lsb > 0) Trec = std::nearbyint(Trec / temp_lsb) * temp_lsb;
    smp.temp_degc = thermal.record(t, Trec);
    if (cfg.record_truth) {
      TruthSample &ts = res.truth_samples[out];
      std::memcpy(ts.f_body_mps2, f_b, sizeof f_b);
      std::memcpy(ts.w_body_rad_s, w_b, sizeof w_b);
      ts.temp_degc = T_true;
    }
    if (cfg.progress && k % progress_every == 0) cfg.progress(double(k) / double(n_nominal));
    ++out;
  }
  if (cfg.progress) cfg.progress(1.0);
  return res;
}

nlohmann::json simulation_info(const SimResult &r, const Config &cfg) {
  auto v3 = [](const double v[3]) { return json::array({v[0], v[1], v[2]}); };
  json noise = {{"acc",
                 {{"white_mps2_per_rthz", v3(cfg.noise.acc.white)},
                  {"bias_instability_mps2", v3(cfg.noise.acc.bias_instability)},
                  {"bias_random_walk_mps2_per_rts", v3(cfg.noise.acc.bias_random_walk)}}},
                {"gyr",
                 {{"white_rad_s_per_rthz", v3(cfg.noise.gyr.white)},
                  {"bias_instability_rad_s", v3(cfg.noise.gyr.bias_instability)},
                  {"bias_random_walk_rad_s_per_rts", v3(cfg.noise.gyr.bias_random_walk)}}},
                {"bi_tau_min_s", cfg.noise.bi_tau_min_s},
                {"bi_tau_max_s", cfg.noise.bi_tau_max_s},
                {"temp_white_degc", cfg.noise.temp_white_degc},
                {"quantise", cfg.noise.quantise}};
  json j = {{"seed", cfg.seed},
            {"plan", r.plan.name},
            {"rate_hz", cfg.rate_hz},
            {"lat_deg", cfg.lat_deg},
            {"alt_m", cfg.alt_m},
            {"g_mps2", r.g_mps2},
            {"earth_rate_rad_s", r.earth_rate_rad_s},
            {"samples", r.session.samples.size()},
            {"saturated_samples", r.saturated_samples},
            {"jitter_frac", cfg.jitter_frac},
            {"drop_rate", cfg.drop_rate},
            {"dropped_samples", r.dropped_samples},
            {"sensor",
             {{"acc_bits", cfg.sensor.acc_bits},
              {"acc_range_g", cfg.sensor.acc_range_g},
              {"gyr_bits", cfg.sensor.gyr_bits},
              {"gyr_range_dps", cfg.sensor.gyr_range_dps},
              {"temp_lsb_degc", cfg.sensor.temp_lsb_degc}}},
            {"noise", noise}};
  // The true rests (plan rest segments): samples [first, last) and their times.
  json rests = json::array();
  for (std::size_t k : r.rest_intervals) {
    const IntervalTruth &it = r.intervals[k];
    rests.push_back({{"first", it.begin},
                     {"last", it.end},
                     {"t_begin_s", it.t_begin_s},
                     {"t_end_s", it.t_end_s}});
  }
  j["rests"] = rests;
  return j;
}

}  // namespace sc::sim
