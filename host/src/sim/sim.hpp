// strapcal host — the IMU simulator: ground truth for every test (docs/formats.md, "Simulator").
//
// Given a truth parameter set (sc_params_t), a motion plan and a noise model, simulate() produces
// the raw counts a sensor obeying the model of sc/params.h would output, by inverting the model:
//   specific force  f_b = C_world_to_body * (0, 0, g)            (world frame ENU, z up)
//   body rate       w_b = w_motion_b + C_world_to_body * w_ie     w_ie = W_E (0, cos lat, sin lat)
//   accelerometer   r_a = ( K2inv(M_a^-1 (f_b ./ sf_a(dT))) + b_a(dT) + n_a ) / w_a
//                   K2inv(n)_i = the u_i with u_i - K2_i u_i^2 = n_i (acc_k2_inverse)
//   gyroscope       r_g = ( M_g^-1 ((w_b + b_field) ./ sf_g(dT)) + b_g(dT) + G f_b + G2 q(f_b)
//                           + n_g ) / w_g
// then rounded to integer counts and saturated to the sensor's bit width. n_a, n_g are the noise
// processes, in the sensor's own axes and physical units. The sensor sits at the rotation centre:
// centripetal and tangential accelerations are zero. Attitude is propagated exactly (closed form:
// each motion is a rest-to-rest rotation about one body-fixed axis), not integrated.
//
// Noise per axis (Allan terms, IEEE Std 952 / 1293 naming):
//   white            density N: per sample sigma = N sqrt(rate). Allan: N / sqrt(tau).
//                    (gyro: angle random walk; accelerometer: velocity random walk)
//   bias instability B (IEEE flicker coefficient: Allan floor ~ 0.664 B), approximated by a sum
//                    of first-order Gauss-Markov processes with correlation times spaced 1/2 decade
//                    from bi_tau_min_s to bi_tau_max_s and equal variances, scaled so that the
//                    largest Allan deviation of the sum is 0.664 B.
//   bias random walk K: per-second increment sigma K (gyro: rate random walk; accelerometer:
//                    acceleration random walk). Allan: K sqrt(tau / 3).
// The slow processes (Gauss-Markov, random walk) are advanced exactly (discrete-time exact
// transition) on a sub-grid of at most 100 Hz (each Gauss-Markov component at most every 1/100 of
// its correlation time) and held between updates; at such short times the white noise dominates
// every realistic part by orders of magnitude.
//
// Determinism: the same seed, truth, plan and config give bit-identical output on one platform.
// PRNG std::mt19937_64 (bit-exact by the standard) with our own normal generator (Marsaglia's polar
// method) (std::normal_distribution is not specified bit-exactly); the results still depend on
// libm's log/sin/cos/exp, so two different C libraries may differ in the last bits. The noise
// stream and the stream that draws a random unit are derived from the seed independently, so a
// given truth sees the same noise whether it was drawn or loaded.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/constants.hpp"
#include "io/session.hpp"
#include "sc/geo.h"
#include "sc/params.h"
#include "sim/thermal_effects.hpp"

namespace sc::noise {
struct NoiseModel;
}  // namespace sc::noise

namespace sc::sim {

// The Earth's constants are defined once, in common/include/sc/geo.h (io/constants.hpp).
using sc::kEarthRate_rad_s;

// WGS-84 normal gravity (sc_geo_normal_gravity_mps2: TR8350.2 eqs. 4-1 and 4-3), m/s^2.
inline double normal_gravity_mps2(double lat_deg, double alt_m) {
  return sc_geo_normal_gravity_mps2(lat_deg, alt_m);
}

// ---- sensor and noise ---------------------------------------------------------------------------

// Raw output of the part: two's-complement counts of `bits` bits (saturated at the ends) and the
// full-scale range that defines the nominal weight: weight = 2 * range / 2^bits.
struct SensorSpec {
  int acc_bits = 16;
  double acc_range_g = 16.0;  // +- full scale, in standard g
  int gyr_bits = 16;
  double gyr_range_dps = 2000.0;
  double temp_lsb_degc = 1.0 / 256.0;  // recorded temperature is quantised to this (0: not)
};
// Nominal weights of one count (unquantised): m/s^2 and rad/s per count.
double nominal_acc_weight_mps2(const SensorSpec &s);
double nominal_gyr_weight_rad_s(const SensorSpec &s);

// Noise of one triad, per axis, in the triad's unit u (m/s^2 or rad/s).
struct TriadNoise {
  double white[3] = {0, 0, 0};             // u / sqrt(Hz)
  double bias_instability[3] = {0, 0, 0};  // u (IEEE B)
  double bias_random_walk[3] = {0, 0, 0};  // u / sqrt(s)
};
struct NoiseModel {
  TriadNoise acc, gyr;
  // Range of the Gauss-Markov correlation times of the bias-instability model.
  double bi_tau_min_s = 1.0;
  double bi_tau_max_s = 1000.0;
  double temp_white_degc = 0.01;  // white noise of the recorded temperature, per sample
  bool quantise = true;           // round to integer counts (off only for tests of the inversion)
};
// A good consumer/industrial MEMS part: acc 70 ug/sqrt(Hz), B 20 ug, K 1e-5 m/s^2/sqrt(s);
// gyro 0.004 deg/s/sqrt(Hz), B 3 deg/h, K 5e-7 rad/s/sqrt(s); temperature noise 0.01 degC.
NoiseModel default_noise();
// No noise at all (and quantise = false): for tests of the inversion.
NoiseModel no_noise();
// The noise model with the white densities, random walks and bias instabilities measured from
// Allan deviations (noise/allan.hpp; terms not found become 0); everything else (correlation
// times, temperature noise, quantisation) from `base`. Defined in sim/noise_from_allan.cpp.
NoiseModel noise_from_allan(const sc::noise::NoiseModel &m,
                            const NoiseModel &base = default_noise());

// ---- random unit --------------------------------------------------------------------------------

// A realistic MEMS unit drawn from `seed`: every linear model term non-zero (biases c0..c3, scales
// 1 +- 1 %, lower-triangular M_a with ~mrad non-orthogonality, full M_g with ~mrad misalignment,
// scale temperature terms s1, s2, g-sensitivity G; K2 and G2 are 0, see add_nonlinear_truth),
// field bias 0 (it is not a factory term),
// T_ref 25, T range -40..85 degC, serial "SIM-<seed>" (or "SIM-" + 12 hex digits of the seed
// when the decimal does not fit the 16-byte serial), cal_id 0. The set is passed through
// sc_cal_from_params / sc_cal_to_params, so every value (lsb_weight: the quantised nominal
// weight) is exactly representable in the firmware formats. Magnitudes in docs/formats.md.
sc_params_t random_unit(std::uint64_t seed, const SensorSpec &spec = SensorSpec{});

// ---- nonlinear truth terms (sim/nonlinear.cpp)
// ---------------------------------------------------

// The accelerometer's K2 and the gyro's quadratic g-sensitivity G2 of a simulated unit. Not part
// of random_unit (whose units keep K2 = G2 = 0, so every older session and test sees the same
// truth): add_nonlinear_truth sets them on a parameter set, after its image round trip (the
// image v1 cannot carry them). Drawn from a stream of the seed of their own.
struct NonlinearTruth {
  // K2 per axis, mg/g^2: NaN draws each axis uniformly in [min, max] with a random sign (a MEMS
  // part's typical 0.1..1 mg/g^2); a number sets every axis to it (0: none).
  double acc_k2_mg_per_g2 = std::numeric_limits<double>::quiet_NaN();
  double acc_k2_min_mg_per_g2 = 0.1, acc_k2_max_mg_per_g2 = 1.0;
  // G2: each of the 18 terms drawn uniformly in +-this, (deg/h)/g^2 (0: none, the default).
  double gyr_g2_dph_per_g2 = 0;
};
void add_nonlinear_truth(sc_params_t &p, std::uint64_t seed, const NonlinearTruth &o);
double acc_k2_s2_per_m_from_mg_per_g2(double mg_per_g2);
double g_sens2_from_dph_per_g2(double dph_per_g2);  // -> (rad/s)/(m/s^2)^2
// u with u - k2 u^2 = n (the root near n); throws sc::Error when there is none.
double acc_k2_inverse(double n, double k2);

// ---- motion plan --------------------------------------------------------------------------------

struct Segment {
  enum class Kind { Rest, Rotate, FaceUp, Spin };
  Kind kind = Kind::Rest;
  double duration_s = 0;
  double axis[3] = {0, 0, 1};  // Rotate: body-fixed axis (normalised on use)
  double angle_deg = 0;        // Rotate: right-handed angle about it
  double up[3] = {0, 0, 1};    // FaceUp: body direction to point up (shortest-arc rotation)
  // Temperature at the END of this segment (NaN: none). The profile is piecewise linear between
  // such breakpoints, starting at Plan::initial_temp_degc at t = 0, constant after the last.
  double temp_end_degc = std::numeric_limits<double>::quiet_NaN();
  // Rest only: hand tremor, rms rotation per body axis (rad). The attitude is the rest's times
  // Exp(theta(t)), theta a sum of 4 sinusoids per axis at kTremorMinHz..kTremorMaxHz (random
  // frequencies and phases drawn from the seed), faded in and out over kTremorFadeS at both ends
  // of the rest so that the rest starts and ends at its nominal attitude. The gyro sees the exact
  // body rate Jr(theta) theta', the accelerometer gravity in the perturbed attitude. 0: none.
  double tremor_rms_rad = 0;
  // Spin: a turn about a WORLD-fixed axis (a rate table's), `axis` in world (ENU) axes; the rate
  // rises from 0 to rate_dps over ramp_s ((1 - cos) profile), holds and falls back to 0 over the
  // last ramp_s (0 <= ramp_s <= duration_s / 2). Angle: rate_dps (duration_s - ramp_s).
  double rate_dps = 0;
  double ramp_s = 0;
};

constexpr double kTremorMinHz = 2.0;
constexpr double kTremorMaxHz = 7.0;
constexpr double kTremorFadeS = 0.25;

struct Plan {
  std::string name = "custom";
  double initial_rpy_deg[3] = {0, 0, 0};  // body->world (ENU) as roll, pitch, yaw (Z-Y-X)
  double initial_temp_degc = 25.0;
  // Self-heating on top of the profile: + self_heat_degc * (1 - exp(-t / self_heat_tau_s)).
  double self_heat_degc = 0.0;
  double self_heat_tau_s = 300.0;
  std::vector<Segment> segments;
  double duration_s() const;
};

// The usual hand procedure: 50 s at rest, then 18 poses (six faces, eight corners, four edges;
// distinct gravity directions) reached by 1.5 s rest-to-rest rotations (<= ~110 deg each), each
// held 2.5-3.5 s. Constant 25 degC.
Plan default_plan();
// The default pose sequence at temperature plateaus (default -20, 0, 25, 50, 70 degC) with ramps
// at ramp_degc_per_min between them (the sensor rests in one pose during a ramp) and a soak of
// soak_s at the start of every plateau. With the defaults about 57 minutes.
Plan thermal_plan(const std::vector<double> &plateaus_degc = {-20, 0, 25, 50, 70},
                  double ramp_degc_per_min = 2.0, double soak_s = 60.0);
// One pose, at rest, for duration_s (Allan deviation and noise tests).
Plan static_plan(double duration_s = 600.0);
// Hand-held multi-position session (plans_handheld.cpp): >= 12 distinct poses (all six faces,
// all eight corners, six edges, each tilted by up to kHandPoseTiltDeg from the cube direction as
// a hand places it), held 2-6 s with hand tremor, 1-2 s rest-to-rest turns between them, and an
// initial rest of 2-4 s whose first 0.8-1.5 s are in the hand (stronger tremor), or none.
struct HandheldOptions {
  std::uint64_t seed = 1;             // pose order, durations, tilts (the noise uses Config::seed)
  bool initial_rest = true;           // false: the session starts with a turn
  bool start_in_hand = true;          // the initial rest begins with the sensor still in the hand
  double tremor_rms_mrad = 0.5;       // held in the hand during the poses, rms per axis
  double hand_tremor_rms_mrad = 1.0;  // picked up, at the start of the initial rest
};
constexpr double kHandPoseTiltDeg = 6.0;
Plan handheld_plan(const HandheldOptions &o = HandheldOptions{});

// The six-face protocol (Ferraris et al. 1995; the imucal package): an initial rest of
// initial_rest_s with the box's +z face up, then the six faces (+x, -x, +y, -y, -z, +z up; each
// held face_s), then one full 360 deg turn about each box axis while that axis points up
// (z, then x, then y; turn_s each, rests of turn_rest_s before and after). The box's faces are
// misaligned from the sensor (body) axes by a fixed small rotation drawn from the seed (each
// rotation-vector component uniform in +-box_misalign_mrad): every face and turn axis is a box
// axis. The initial yaw is drawn from the seed.
struct FacesOptions {
  std::uint64_t seed = 1;
  double initial_rest_s = 2.5;
  double face_s = 4.0;
  double tip_s = 2.0;  // move between faces
  double turn_s = 4.0;
  double turn_rest_s = 3.0;
  double box_misalign_mrad = 8.0;
};
Plan faces_plan(const FacesOptions &o = FacesOptions{});
// The rotation box -> body of faces_plan(o): box axis i in body coordinates is column i.
void faces_box_axes(const FacesOptions &o, double axes_body[3][3]);

// A single-orientation thermal ramp (plans_ramp.cpp): the sensor held still in a tilted
// orientation drawn from the seed while the temperature follows a profile between t_low and
// t_high at rate_degc_per_min, with soak_s at the start and the end. Kinds: "heating",
// "cooling", "soak" (held cold, then a warm-up that slows down towards the top), "uneven"
// (heating at alternating slow and fast rates), "cycle" (mid -> high -> low -> high).
struct RampOptions {
  std::string kind = "heating";
  std::uint64_t seed = 1;
  double t_low_degc = -20, t_high_degc = 70;
  double rate_degc_per_min = 1.5;
  double soak_s = 300;
};
Plan ramp_plan(const RampOptions &o = RampOptions{});

// Rate-table sessions (plans_table.cpp): see sim/plans_table.hpp.

// "default", "thermal", "static", "handheld", "faces", "ramp-<kind>" or "rate-table" (default
// options);
// throws sc::Error for another name.
Plan named_plan(const std::string &name);

// Plan JSON, schema "strapcal-plan/1" (docs/formats.md):
//   {"schema": "strapcal-plan/1", "name": "...", "initial_rpy_deg": [r, p, y],
//    "initial_temp_degc": 25, "self_heat_degc": 0, "self_heat_tau_s": 300,
//    "segments": [ {"rest_s": 50, "temp_end_degc": 25},
//                  {"rotate": {"axis": [1,0,0], "angle_deg": 90}, "duration_s": 1.5},
//                  {"face_up": [0,0,-1], "duration_s": 1.5}, ... ]}
// Unknown keys, missing durations, non-positive durations, zero axes are errors (sc::Error naming
// the segment).
Plan plan_from_json(const nlohmann::json &j, const std::string &where = "plan");
nlohmann::json plan_to_json(const Plan &p);
Plan load_plan_file(const std::string &path);

// ---- simulation ---------------------------------------------------------------------------------

struct Config {
  double rate_hz = 100.0;
  double lat_deg = 45.0;
  double alt_m = 0.0;
  double g_mps2 = 0.0;  // > 0: use this local gravity; 0: normal_gravity_mps2(lat, alt)
  std::uint64_t seed = 1;
  SensorSpec sensor;
  NoiseModel noise = default_noise();
  ThermalEffects thermal;     // beyond the model (sim/thermal_effects.hpp); none by default
  bool record_truth = false;  // fill SimResult::truth_samples (memory: 56 bytes per sample)
  // Sampling as a real logger does it (draws from their own stream of the seed, so the noise is
  // the same with or without them). Sample k is taken at t_k = (k + u_k) / rate, u_k uniform in
  // [-jitter, +jitter] (a fraction of the period, 0..0.5; sample 0 at t >= 0): the timestamps are
  // the true sample times. Each sample is missing with probability drop_rate (0..0.5), never
  // more than kMaxDropRun in a row.
  double jitter_frac = 0;
  double drop_rate = 0;
  // Called now and then with the fraction done (0..1), e.g. for a progress bar.
  std::function<void(double)> progress;
};

// What happened during one plan segment, in samples [begin, end) of the session.
struct IntervalTruth {
  Segment::Kind kind = Segment::Kind::Rest;
  std::size_t begin = 0, end = 0;
  double t_begin_s = 0, t_end_s = 0;  // segment bounds in time (samples lie in [t_begin, t_end))
  double q_begin[4] = {1, 0, 0, 0};   // attitude body->world (w, x, y, z) at t_begin
  double q_end[4] = {1, 0, 0, 0};     // ... and at t_end (equal for a rest)
  double axis_body[3] = {0, 0, 0};    // motion: unit rotation axis (body), angle in rad
  double angle_rad = 0;
  double f_body_mps2[3] = {0, 0, 0};              // rest: true specific force in the body frame
  double w_body_rad_s[3] = {0, 0, 0};             // rest: true rate (Earth rate) in the body frame
  double temp_begin_degc = 0, temp_end_degc = 0;  // true temperature at the bounds
};

struct TruthSample {
  double f_body_mps2[3];
  double w_body_rad_s[3];
  double temp_degc;  // true (the session holds the recorded, noisy and quantised value)
};

struct SimResult {
  Session session;  // acc/gyr in Lsb (integer counts), has_temp = true
  sc_params_t truth{};
  Plan plan;
  double g_mps2 = 0;  // local gravity used
  double earth_rate_rad_s = kEarthRate_rad_s;
  double lat_deg = 0;
  std::vector<IntervalTruth> intervals;     // one per plan segment, in order
  std::vector<std::size_t> rest_intervals;  // indices into `intervals` of the rests
  std::size_t saturated_samples = 0;        // samples with at least one saturated axis
  std::size_t dropped_samples = 0;          // samples left out (Config::drop_rate)
  std::vector<TruthSample> truth_samples;   // only with Config::record_truth
};

// Runs the simulation. Throws sc::Error for an empty plan, a rate <= 0 or a truth set whose M
// matrices are singular. Cost: about 0.25 s per million samples on one core.
SimResult simulate(const sc_params_t &truth, const Plan &plan, const Config &cfg);

constexpr int kMaxDropRun = 3;

// Re-encodes the `lsb` columns as offset binary, as many loggers write them: unsigned counts,
// value = two's complement + 2^(bits-1) (0 .. 2^bits - 1). Throws sc::Error when a triad is not
// in counts or a value is outside the width.
void to_offset_binary(Session &s, int acc_bits, int gyr_bits);

// Provenance block saved next to the truth (ParamsFile::extra["simulation"]): seed, plan name,
// rate, latitude, altitude, gravity, sensor spec and noise model, and "rests": the true rest
// intervals (the plan's rest segments), each {first, last} samples [first, last) and
// {t_begin_s, t_end_s}.
nlohmann::json simulation_info(const SimResult &r, const Config &cfg);

// Quaternion helpers (w, x, y, z), body->world.
void quat_from_rpy(const double rpy_rad[3], double q[4]);
// v_world = C(q) v_body
void quat_rotate(const double q[4], const double v[3], double out[3]);
// v_body = C(q)^T v_world
void quat_rotate_inv(const double q[4], const double v[3], double out[3]);

}  // namespace sc::sim
