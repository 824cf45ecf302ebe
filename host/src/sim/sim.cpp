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
#include "sim/legs.hpp"
#include "sim/random.hpp"
#include "sim/traits.hpp"

namespace sc::sim {

using nlohmann::json;

namespace {

using detail::kNoiseStream;
using detail::kTimeStream;
using detail::kTremorStream;
using detail::Leg;
using detail::Normal;
using detail::splitmix64;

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

}  // namespace

// ---- simulation ---------------------------------------------------------------------------------

namespace {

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

// The nominal sample clock: sample k at t_k = k / rate for t_k < total; jitter moves each
// sample and some are dropped, from their own stream.
struct SampleClock {
  std::size_t n_nominal = 0;
  std::vector<double> times;           // of the kept samples
  std::vector<unsigned char> dropped;  // per nominal sample
};

// The first k with k / rate >= t.
std::size_t first_at_or_after(double t, double rate) {
  double k = std::ceil(t * rate);
  while (k > 0 && (k - 1) / rate >= t) k -= 1;  // guard the rounding of t * rate
  while (k / rate < t) k += 1;
  return static_cast<std::size_t>(k);
}

SampleClock sample_clock(const Config &cfg, double total_s, std::size_t &n_dropped) {
  const double rate = cfg.rate_hz;
  SampleClock c;
  c.n_nominal = first_at_or_after(total_s, rate);
  if (c.n_nominal == 0) throw Error("simulate: the plan is shorter than one sample period");
  if (!(cfg.jitter_frac >= 0 && cfg.jitter_frac <= 0.5))
    throw Error("simulate: jitter must be 0..0.5 of the sample period");
  if (!(cfg.drop_rate >= 0 && cfg.drop_rate <= 0.5))
    throw Error("simulate: drop rate must be 0..0.5");
  c.dropped.assign(c.n_nominal, 0);
  c.times.reserve(c.n_nominal);
  Normal trng(splitmix64(cfg.seed ^ splitmix64(kTimeStream)));
  int run = 0;
  for (std::size_t k = 0; k < c.n_nominal; ++k) {
    double t = double(k) / rate;
    if (cfg.jitter_frac > 0) {
      t = (double(k) + cfg.jitter_frac * (2 * trng.uniform() - 1)) / rate;
      t = std::min(std::max(t, 0.0), std::nextafter(total_s, 0.0));
    }
    if (cfg.drop_rate > 0 && k > 0 && run < kMaxDropRun && trng.uniform() < cfg.drop_rate) {
      c.dropped[k] = 1;
      ++run;
      ++n_dropped;
      continue;
    }
    run = 0;
    c.times.push_back(t);
  }
  return c;
}

// The truth of each leg: its samples, attitudes, axis, temperatures; the rests' body vectors.
void record_intervals(const std::vector<Leg> &legs, const std::vector<double> &times,
                      const TempProfile &temp, const detail::World &w, SimResult &res) {
  auto index_at_or_after = [&](double t) -> std::size_t {
    return static_cast<std::size_t>(std::lower_bound(times.begin(), times.end(), t) -
                                    times.begin());
  };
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
      quat_rotate_inv(l.q0, w.f, it.f_body_mps2);
      quat_rotate_inv(l.q0, w.wie, it.w_body_rad_s);
      res.rest_intervals.push_back(res.intervals.size());
    }
    it.temp_begin_degc = temp.eval(l.t0);
    it.temp_end_degc = temp.eval(l.t1);
    res.intervals.push_back(it);
  }
}

// The six axes' noise (acc x y z, gyr x y z): white per sample, and the slow part (Gauss-Markov
// components and a random walk) on a sub-grid of the nominal sample clock.
class AxisNoise {
 public:
  AxisNoise(const NoiseModel &nm, double rate, Normal &rng) : taus_(gm_taus(nm)) {
    const double gm_per_b = gm_sigma_per_b(taus_);
    slow_every_ = std::max<std::size_t>(1, std::size_t(std::floor(rate / 100.0)));
    const double h_slow = double(slow_every_) / rate;
    // Each Gauss-Markov component is stepped every gm_every[c] sub-grid ticks, at most 1/100 of
    // its correlation time (its own exact transition over that step), so the long ones cost
    // little.
    gm_phi_.resize(taus_.size());
    gm_q_.resize(taus_.size());
    gm_every_.resize(taus_.size());
    for (std::size_t c = 0; c < taus_.size(); ++c) {
      gm_every_[c] = std::max<std::size_t>(1, std::size_t(std::floor(taus_[c] / (100.0 * h_slow))));
      gm_phi_[c] = std::exp(-double(gm_every_[c]) * h_slow / taus_[c]);
      gm_q_[c] = std::sqrt(1.0 - gm_phi_[c] * gm_phi_[c]);
    }
    for (int a = 0; a < 6; ++a) {
      const TriadNoise &tn = a < 3 ? nm.acc : nm.gyr;
      const int i = a % 3;
      white_sig_[a] = tn.white[i] * std::sqrt(rate);
      gm_sig_[a] = tn.bias_instability[i] * gm_per_b;
      rw_sig_[a] = tn.bias_random_walk[i] * std::sqrt(h_slow);
      if (!(white_sig_[a] >= 0) || !(gm_sig_[a] >= 0) || !(rw_sig_[a] >= 0))
        throw Error("simulate: noise terms must be finite and >= 0");
      slow_[a].gm.assign(taus_.size(), 0.0);
      if (gm_sig_[a] > 0) {
        any_slow_ = true;
        for (double &x : slow_[a].gm) x = gm_sig_[a] * rng();  // stationary start
      }
      if (rw_sig_[a] > 0) any_slow_ = true;
    }
    for (int a = 0; a < 6; ++a) slow_val_[a] = slow_[a].sum();
  }
  // The slow noise at nominal sample k (dropped samples included: k counts them).
  void advance(std::size_t k, Normal &rng) {
    if (!(any_slow_ && k % slow_every_ == 0 && k > 0)) return;
    ++tick_;
    for (int a = 0; a < 6; ++a) {
      if (gm_sig_[a] > 0)
        for (std::size_t c = 0; c < taus_.size(); ++c)
          if (tick_ % gm_every_[c] == 0)
            slow_[a].gm[c] = gm_phi_[c] * slow_[a].gm[c] + gm_sig_[a] * gm_q_[c] * rng();
      if (rw_sig_[a] > 0) slow_[a].rw += rw_sig_[a] * rng();
      slow_val_[a] = slow_[a].sum();
    }
  }
  // The draws of a dropped sample's white noise, so that the kept samples have the same noise as
  // with no sample dropped (same count and order as sample()).
  void skip(Normal &rng) const {
    for (int a = 0; a < 6; ++a)
      if (white_sig_[a] > 0) rng();
  }
  // Axis a's noise of the current sample (one white draw when it has white noise).
  double sample(int a, Normal &rng) const {
    double n = slow_val_[a];
    if (white_sig_[a] > 0) n += white_sig_[a] * rng();
    return n;
  }

 private:
  std::vector<double> taus_, gm_phi_, gm_q_;
  std::vector<std::size_t> gm_every_;
  std::size_t slow_every_ = 1, tick_ = 0;
  SlowNoise slow_[6];
  double white_sig_[6], gm_sig_[6], rw_sig_[6];
  double slow_val_[6] = {0, 0, 0, 0, 0, 0};
  bool any_slow_ = false;
};

// The sensor: the truth's model inverted (sc/params.h) and the counts' range.
struct Sensor {
  const sc_params_t &truth;
  Triad ta, tg;
  double acc_hi, acc_lo, gyr_hi, gyr_lo;
  bool quantise;

  Sensor(const sc_params_t &p, const Config &cfg)
      : truth(p),
        ta(triad_of(p.acc, "accelerometer")),
        tg(triad_of(p.gyr, "gyro")),
        acc_hi(std::ldexp(1.0, cfg.sensor.acc_bits - 1) - 1.0),
        acc_lo(-std::ldexp(1.0, cfg.sensor.acc_bits - 1)),
        gyr_hi(std::ldexp(1.0, cfg.sensor.gyr_bits - 1) - 1.0),
        gyr_lo(-std::ldexp(1.0, cfg.sensor.gyr_bits - 1)),
        quantise(cfg.noise.quantise) {}

  // x / w as counts: rounded when quantised, clamped to [lo, hi] (sat set when clamped).
  double counts(double x, double w, double lo, double hi, bool &sat) const {
    double r = x / w;
    if (quantise) r = std::nearbyint(r);
    if (r > hi) {
      r = hi;
      sat = true;
    }
    if (r < lo) {
      r = lo;
      sat = true;
    }
    return r;
  }

  // Accelerometer counts of specific force f_b at bias temperature offset dTb.
  void acc(const double f_b[3], double dTb, const ThermalState &thermal, const AxisNoise &noise,
           Normal &rng, double out[3], bool &sat) const {
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) v[i] = f_b[i] / (1.0 + ta.s[i][0] * dTb + ta.s[i][1] * dTb * dTb);
    const Eigen::Vector3d u = ta.minv * v;
    for (int i = 0; i < 3; ++i) {
      const double *c = ta.bias[i];
      const double b = c[0] + dTb * (c[1] + dTb * (c[2] + dTb * c[3])) + thermal.acc_extra(i, dTb);
      const double n = noise.sample(i, rng);
      out[i] =
          counts(acc_k2_inverse(u[i], truth.acc_k2_s2_per_m[i]) + b + n, ta.w, acc_lo, acc_hi, sat);
    }
  }

  // Gyro counts of body rate w_b with specific force f_b at bias temperature offset dTb.
  void gyr(const double w_b[3], const double f_b[3], double dTb, const ThermalState &thermal,
           const AxisNoise &noise, Normal &rng, double out[3], bool &sat) const {
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i)
      v[i] =
          (w_b[i] + truth.field_bias_rad_s[i]) / (1.0 + tg.s[i][0] * dTb + tg.s[i][1] * dTb * dTb);
    const Eigen::Vector3d u = tg.minv * v;
    for (int i = 0; i < 3; ++i) {
      const double *c = tg.bias[i];
      const double *G = truth.g_sens_rad_s_per_mps2[i];
      const double b = c[0] + dTb * (c[1] + dTb * (c[2] + dTb * c[3])) + thermal.gyr_extra(i, dTb) +
                       (G[0] * f_b[0] + G[1] * f_b[1] + G[2] * f_b[2]) +
                       gsens2_of(truth.g_sens2_rad_s_per_mps2sq[i], f_b);
      const double n = noise.sample(3 + i, rng);
      out[i] = counts(u[i] + b + n, tg.w, gyr_lo, gyr_hi, sat);
    }
  }
};

// Bias temperature offset from T_ref of the temperature the structure senses, clamped to the
// truth's range.
double bias_dt(const sc_params_t &truth, double T_sense) {
  double Tc = T_sense;
  if (!(Tc >= truth.t_min_degc))
    Tc = truth.t_min_degc;
  else if (Tc > truth.t_max_degc)
    Tc = truth.t_max_degc;
  return Tc - truth.t_ref_degc;
}

void check_config(const Plan &plan, const Config &cfg) {
  if (plan.segments.empty()) throw Error("simulate: the plan has no segments");
  if (!(cfg.rate_hz > 0) || !std::isfinite(cfg.rate_hz)) throw Error("simulate: rate must be > 0");
  if (cfg.sensor.acc_bits < 2 || cfg.sensor.acc_bits > 32 || cfg.sensor.gyr_bits < 2 ||
      cfg.sensor.gyr_bits > 32)
    throw Error("simulate: sensor bit widths must be 2..32");
}

}  // namespace

SimResult simulate(const sc_params_t &truth, const Plan &plan, const Config &cfg) {
  check_config(plan, cfg);
  const Sensor sensor(truth, cfg);

  SimResult res;
  res.truth = truth;
  res.plan = plan;
  res.lat_deg = cfg.lat_deg;
  res.g_mps2 = cfg.g_mps2 > 0 ? cfg.g_mps2 : normal_gravity_mps2(cfg.lat_deg, cfg.alt_m);
  res.earth_rate_rad_s = kEarthRate_rad_s;
  const double lat = cfg.lat_deg * kRadPerDeg;
  // Specific force at rest (ENU: up) and the Earth rate.
  const detail::World world{
      {0, 0, res.g_mps2}, {0, kEarthRate_rad_s * std::cos(lat), kEarthRate_rad_s * std::sin(lat)}};

  const std::vector<Leg> legs = detail::resolve_legs(plan, world);
  const SampleClock clock = sample_clock(cfg, legs.back().t1, res.dropped_samples);
  const std::size_t n_nominal = clock.n_nominal, n_samples = clock.times.size();
  const detail::Tremor tremor(splitmix64(cfg.seed ^ splitmix64(kTremorStream)));
  TempProfile temp(plan);
  ThermalState thermal(cfg.thermal);
  record_intervals(legs, clock.times, temp, world, res);

  const NoiseModel &nm = cfg.noise;
  Normal rng(splitmix64(cfg.seed ^ splitmix64(kNoiseStream)));
  AxisNoise noise(nm, cfg.rate_hz, rng);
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
  for (std::size_t k = 0; k < n_nominal; ++k) {
    noise.advance(k, rng);
    if (clock.dropped[k]) {
      noise.skip(rng);
      if (nm.temp_white_degc > 0) rng();
      continue;
    }
    const double t = clock.times[out];
    while (li + 1 < legs.size() && t >= legs[li].t1) ++li;
    detail::leg_motion_at(legs[li], t, tremor, world, f_b, w_b);
    const double T_true = temp.at(t);
    // The temperature the sensing structure is at: the true one, or lagging it
    // (sim/thermal_effects.hpp).
    const double dTb = bias_dt(truth, thermal.step(t, T_true));
    Sample &smp = ses.samples[out];
    smp.t_s = t;
    bool sat = false;
    sensor.acc(f_b, dTb, thermal, noise, rng, smp.acc, sat);
    sensor.gyr(w_b, f_b, dTb, thermal, noise, rng, smp.gyr, sat);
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
