// strapcal tests — a small simulator of compensated IMU samples for the in-field routines:
// attitude in an ENU frame, gravity, Earth rate at a latitude, a constant gyro bias plus a
// Gauss-Markov bias-instability process, white noise from the noise densities, small sinusoidal
// vibration, and scripted motion (world-frame rotation rates, acceleration bumps). Samples are
// quantised to the firmware's output formats (gyro Q10.22 rad/s, acc Q12.20 m/s^2).
// Header-only; shared by test_field.cpp and tests/bench/bench_field.cpp.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <random>

#include "sc/comp.h"
#include "sc/field.h"

namespace sc_test {

constexpr double kDeg = M_PI / 180.0;
constexpr double kDph = kDeg / 3600.0;  // 1 deg/h in rad/s
constexpr double kG = 9.80665;

struct SimNoise {
  double gyr_density = 0.003 * kDeg;  // (rad/s)/sqrt(Hz)
  double gyr_bi = 1.0 * kDph;         // rad/s, Gauss-Markov sigma
  double gyr_bi_tau_s = 100.0;        // correlation time
  double acc_density = 20e-6 * kG;    // (m/s^2)/sqrt(Hz)
  double gyr_vib = 0.002 * kDeg;      // rad/s amplitude of a sinusoid
  double acc_vib = 20e-6 * kG;        // m/s^2 amplitude
  double vib_hz = 37.3;
};

class ImuSim {
 public:
  ImuSim(uint32_t seed, double rate_hz, double lat_rad, const SimNoise &noise = SimNoise())
      : rng_(seed), fs_(rate_hz), lat_(lat_rad), nz_(noise) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    // random attitude: roll/pitch up to 20 deg, any heading
    double roll = 20 * kDeg * u(rng_), pitch = 20 * kDeg * u(rng_), yaw = M_PI * u(rng_);
    R_wb_ = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
            Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
            Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
    for (int i = 0; i < 3; ++i) {
      bias_[i] = 0.05 * kDeg * u(rng_);
      acc_bias_[i] = 1e-3 * kG * u(rng_) * 0.1;
      vib_phase_[i] = M_PI * u(rng_);
    }
    std::normal_distribution<double> n01(0, 1);
    for (int i = 0; i < 3; ++i) gm_[i] = nz_.gyr_bi * n01(rng_);
  }

  // World-frame rotation rate (rad/s) applied from now on, and an extra specific force in the
  // body frame (m/s^2) (a bump).
  void set_motion(const Eigen::Vector3d &w_world) {
    w_world_ = w_world;
    cache_valid_ = false;
  }
  void set_bump(const Eigen::Vector3d &f_body) { bump_ = f_body; }
  void set_noise_scale(double s) { noise_scale_ = s; }

  Eigen::Vector3d earth_world() const {
    return SC_EARTH_RATE_RAD_S * Eigen::Vector3d(0, std::cos(lat_), std::sin(lat_));
  }
  Eigen::Vector3d earth_body() const { return R_wb_.transpose() * earth_world(); }
  Eigen::Vector3d up_body() const { return R_wb_.transpose() * Eigen::Vector3d::UnitZ(); }
  // The bias the sensor has right now (constant + bias instability).
  Eigen::Vector3d bias_now() const { return bias_ + gm_; }
  const Eigen::Matrix3d &attitude() const { return R_wb_; }

  sc_comp_sample_t next() {
    const double dt = 1.0 / fs_;
    std::normal_distribution<double> n01(0, 1);
    if (!cache_valid_) {  // body-frame vectors change only while moving
      w_body_ = R_wb_.transpose() * (w_world_ + earth_world());
      f_body_ = R_wb_.transpose() * Eigen::Vector3d(0, 0, kG);
      gm_a_ = std::exp(-dt / nz_.gyr_bi_tau_s);
      gm_b_ = nz_.gyr_bi * std::sqrt(1 - gm_a_ * gm_a_);
      cache_valid_ = w_world_.squaredNorm() == 0;
    }
    // Gauss-Markov bias instability (exact discretisation)
    for (int i = 0; i < 3; ++i) gm_[i] = gm_a_ * gm_[i] + gm_b_ * n01(rng_);
    // vibration phase by rotation of a phasor (cheap; exact to rounding)
    if (k_ == 0) {
      vib_c_ = 1.0;
      vib_s_ = 0.0;
    }
    const double sq = std::sqrt(fs_);
    sc_comp_sample_t s{};
    for (int i = 0; i < 3; ++i) {
      // sin(ph + p_i) = sin(ph) cos(p_i) + cos(ph) sin(p_i)
      double vib = vib_s_ * std::cos(vib_phase_[i]) + vib_c_ * std::sin(vib_phase_[i]);
      double g = w_body_[i] + bias_[i] + gm_[i] +
                 noise_scale_ * (nz_.gyr_density * sq * n01(rng_) + nz_.gyr_vib * vib);
      double f = f_body_[i] + bump_[i] + acc_bias_[i] +
                 noise_scale_ * (nz_.acc_density * sq * n01(rng_) + nz_.acc_vib * vib);
      s.gyr_rad_s[i] = int32_t(std::lround(std::ldexp(g, 22)));
      s.acc_mps2[i] = int32_t(std::lround(std::ldexp(f, 20)));
    }
    const double dph = 2 * M_PI * nz_.vib_hz * dt;
    const double c = vib_c_ * std::cos(dph) - vib_s_ * std::sin(dph);
    vib_s_ = vib_s_ * std::cos(dph) + vib_c_ * std::sin(dph);
    vib_c_ = c;
    // attitude update with the world-frame motion rate
    if (w_world_.squaredNorm() > 0) {
      double ang = w_world_.norm() * dt;
      R_wb_ = Eigen::AngleAxisd(ang, w_world_.normalized()).toRotationMatrix() * R_wb_;
      cache_valid_ = false;
    }
    ++k_;
    return s;
  }

 private:
  std::mt19937_64 rng_;
  double fs_, lat_;
  SimNoise nz_;
  Eigen::Matrix3d R_wb_;
  Eigen::Vector3d bias_, acc_bias_, gm_, vib_phase_;
  Eigen::Vector3d w_world_ = Eigen::Vector3d::Zero(), bump_ = Eigen::Vector3d::Zero();
  double noise_scale_ = 1.0;
  uint64_t k_ = 0;
  bool cache_valid_ = false;
  Eigen::Vector3d w_body_, f_body_;
  double gm_a_ = 1, gm_b_ = 0, vib_c_ = 1, vib_s_ = 0;
};

// The firmware configuration that matches SimNoise (densities, instability, vibration rms).
inline sc_field_config_t sim_config(uint32_t rate_hz, double lat_rad, const SimNoise &n = {}) {
  sc_field_config_t c;
  sc_field_config_default(&c, rate_hz);
  c.gyr_density_rad_s = int32_t(std::lround(std::ldexp(n.gyr_density, 24)));
  c.gyr_bias_instability_rad_s = int32_t(std::lround(std::ldexp(n.gyr_bi, 24)));
  c.acc_density_mps2 = int32_t(std::lround(std::ldexp(n.acc_density, 22)));
  c.gyr_vibration_rad_s = int32_t(std::lround(std::ldexp(n.gyr_vib / std::sqrt(2.0), 24)));
  c.acc_vibration_mps2 = int32_t(std::lround(std::ldexp(n.acc_vib / std::sqrt(2.0), 22)));
  c.latitude_rad = int32_t(std::lround(std::ldexp(lat_rad, 29)));
  return c;
}

inline double q22(int32_t v) { return std::ldexp(double(v), -22); }
inline double q29(int32_t v) { return std::ldexp(double(v), -29); }

// Feed samples until the routine leaves `while_state` or n samples were fed; returns the state.
inline sc_field_state_t feed(sc_field_t *f, ImuSim &sim, uint64_t n) {
  sc_field_state_t st = sc_field_state(f);
  for (uint64_t i = 0; i < n; ++i) {
    sc_comp_sample_t s = sim.next();
    st = sc_field_feed(f, &s);
    if (st != SC_FIELD_MEASURE && st != SC_FIELD_ROTATE) break;
  }
  return st;
}

// A complete reversal: measure, turn by `turn_rad` about the world vertical (plus `tilt_rad`
// about a horizontal axis, to test the rejection) at 30 deg/s, rest, measure... Returns the
// final state. Also returns the mean true bias over the measurement windows in *truth.
inline sc_field_state_t run_reversal(sc_field_t *f, ImuSim &sim, const sc_field_config_t &cfg,
                                     double turn_rad, double tilt_rad, Eigen::Vector3d *truth) {
  const double fs = cfg.sample_rate_hz;
  Eigen::Vector3d bsum = Eigen::Vector3d::Zero();
  uint64_t bn = 0;
  sc_field_state_t st = SC_FIELD_MEASURE;
  for (uint32_t pose = 0; pose < cfg.rev_positions; ++pose) {
    // measure (the routine decides when the window is complete)
    while (st == SC_FIELD_MEASURE) {
      bsum += sim.bias_now();
      ++bn;
      sc_comp_sample_t s = sim.next();
      st = sc_field_feed(f, &s);
    }
    if (st != SC_FIELD_ROTATE) break;
    // rest 1 s, turn, rest until the routine starts measuring again
    st = feed(f, sim, uint64_t(fs));
    const double rate = 30 * kDeg;
    const uint64_t n_turn = uint64_t(std::lround(std::fabs(turn_rad) / rate * fs));
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ() * (turn_rad < 0 ? -1.0 : 1.0);
    Eigen::Vector3d tilt_axis = sim.attitude() * Eigen::Vector3d::UnitX();
    tilt_axis.z() = 0;
    tilt_axis.normalize();
    sim.set_motion(axis * rate + tilt_axis * (n_turn ? tilt_rad * fs / double(n_turn) : 0.0));
    for (uint64_t i = 0; i < n_turn && st == SC_FIELD_ROTATE; ++i) {
      sc_comp_sample_t s = sim.next();
      st = sc_field_feed(f, &s);
    }
    sim.set_motion(Eigen::Vector3d::Zero());
    while (st == SC_FIELD_ROTATE) {
      sc_comp_sample_t s = sim.next();
      st = sc_field_feed(f, &s);
    }
  }
  if (truth) *truth = bn ? Eigen::Vector3d(bsum / double(bn)) : Eigen::Vector3d::Zero();
  return st;
}

}  // namespace sc_test
