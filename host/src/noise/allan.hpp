// strapcal host — overlapping Allan deviation of rate data and the IEEE Std 952 noise terms.
//
// Input: a rate series y[i] (gyro rate or specific force) sampled at fs, "frequency data" in
// the time-and-frequency vocabulary. The overlapping Allan variance at tau = m/fs is
//   avar(m) = 1 / (2 m^2 tau^2 (N - 2m)) * sum_{i=0}^{N-2m-1} (x[i+2m] - 2 x[i+m] + x[i])^2
// with x the phase (integral of y): x[0] = 0, x[k] = sum_{i<k} y[i] / fs, N = len(y) + 1.
// (NIST SP 1065 eq. 14). The mean of y is removed before integrating; it cancels in the
// second difference anyway but keeps the cumulative sum small, which keeps it accurate. With
// the cumulative sum every tau costs O(N), whatever m is.
//
// Units: the curve is in the unit of the series (docs/allan.md): SI (rad/s, m/s^2) when the
// session is in physical units or a nominal lsb weight is given, otherwise "lsb".
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "io/session.hpp"

namespace sc::noise {

struct AllanPoint {
  double tau_s = 0;
  std::size_t m = 0;        // averaging factor: tau = m / fs
  std::size_t n_terms = 0;  // second differences summed (N - 2m with N phase points)
  double adev = 0;          // overlapping Allan deviation, in the series unit
  double edf = 0;           // equivalent degrees of freedom of avar(tau)
  double lo = 0, hi = 0;    // confidence interval of adev (AllanOptions::confidence)
};

// One IEEE Std 952 / 1293 noise term read off the curve. `found` is false when the slope that
// carries it is not visible in the data (the reason is in `note`).
struct NoiseTerm {
  bool found = false;
  double value = 0;       // in `unit`
  double lo = 0, hi = 0;  // confidence interval, same level as the curve
  double tau_s = 0;       // where it was read
  std::string unit;
  std::string note;
};

// Terms of one axis. With u the series unit (rad/s or m/s^2):
//   quantization Q [u*s]    adev = sqrt(3) Q / tau          (slope -1)
//   random walk  N [u/sqrt(Hz)] = [u*sqrt(s)]  adev = N / sqrt(tau), read at tau = 1 s (ARW/VRW)
//   bias instability B [u]  flat minimum / sqrt(2 ln2 / pi) = minimum / 0.664   (slope 0)
//   rate random walk K [u/sqrt(s)]  adev = K sqrt(tau / 3), read at tau = 3 s (RRW/AccRW)
//   rate ramp R [u/s]       adev = R tau / sqrt(2)                                (slope +1)
struct NoiseTerms {
  NoiseTerm quantization, random_walk, bias_instability, rate_random_walk, rate_ramp;
};

struct AllanCurve {
  std::string name;  // "acc_x" .. "gyr_z"
  std::string unit;  // unit of adev: "rad/s", "m/s^2" or "lsb"
  std::vector<AllanPoint> points;
  NoiseTerms terms;
};

enum class TauSpacing { Octave, Dense };

struct AllanOptions {
  TauSpacing spacing = TauSpacing::Octave;
  int dense_per_octave = 8;  // taus per octave with TauSpacing::Dense
  // Stop rule: the largest tau keeps at least this many non-overlapping clusters (N/m).
  std::size_t min_clusters = 9;
  double confidence = 0.683;  // two-sided level of the intervals (1 sigma)
};

struct AllanResult {
  double rate_hz = 0;
  std::size_t n_samples = 0;
  std::string source;
  std::string edf_method;  // how the confidence intervals were computed (docs/allan.md)
  // Empty when the session was at rest (or not checked); else what showed motion, e.g. "7
  // rests in 3 orientations with 12.5 s of motion between them (static detector)".
  std::string motion;
  std::vector<AllanCurve> curves;  // 6 for a session: acc_x, acc_y, acc_z, gyr_x, gyr_y, gyr_z
};

// Averaging factors for N samples per the options (octave: 1, 2, 4, ...; dense: geometric,
// rounded, unique), all obeying the stop rule.
std::vector<std::size_t> tau_factors(std::size_t n_samples, const AllanOptions &opt);

// Overlapping Allan deviation of y (rate samples at rate_hz) at the given averaging factors.
// Throws sc::Error on fewer than 3 samples, a non-finite sample, or m outside 1..(N-1)/2.
std::vector<AllanPoint> overlapping_adev(const std::vector<double> &y, double rate_hz,
                                         const std::vector<std::size_t> &factors,
                                         double confidence = 0.683);

// Allan analysis of a whole session: six curves (acc_x..gyr_z) with their terms. Columns in
// physical units are converted to SI (g -> m/s^2, dps -> rad/s); lsb columns are multiplied by
// the nominal weight when it is > 0, else analysed as they are (unit "lsb"). The rate is
// 1 / median time step. Throws sc::Error for fewer than 3 samples.
AllanResult analyse_session(const sc::Session &s, const AllanOptions &opt,
                            double acc_lsb_weight_mps2 = 0, double gyr_lsb_weight_rad_s = 0);

// The noise terms of one curve (fills curve.terms from curve.points).
NoiseTerms fit_noise_terms(const std::vector<AllanPoint> &points, const std::string &unit);

// The noise model other modules consume (simulator, field-routine gates, Kalibr export):
// white-noise densities and random walks per axis, SI units; NaN where not found. The bias
// instability is the floor read off the curve even when no flat region was found (then an upper
// bound, see docs/allan.md), NaN when the curve has no interior minimum.
struct NoiseModel {
  double rate_hz = 0;
  // Per axis. Densities per sqrt(Hz), random walks per sqrt(s) (IEEE 952 N, K, B).
  std::array<double, 3> acc_density_mps2{};            // VRW N, (m/s^2)/sqrt(Hz)
  std::array<double, 3> acc_random_walk_mps2{};        // K, (m/s^2)/sqrt(s) = m/s^3/sqrt(Hz)
  std::array<double, 3> acc_bias_instability_mps2{};   // B, m/s^2
  std::array<double, 3> gyr_density_rad_s{};           // ARW N, (rad/s)/sqrt(Hz)
  std::array<double, 3> gyr_random_walk_rad_s{};       // RRW K, (rad/s)/sqrt(s)
  std::array<double, 3> gyr_bias_instability_rad_s{};  // B, rad/s
  // Standard deviation of the mean of a window of `window_s` seconds of still data (white
  // noise + bias instability floor): what a stationarity gate of a field routine expects.
  double gyr_mean_sigma_rad_s(int axis, double window_s) const;
  double acc_mean_sigma_mps2(int axis, double window_s) const;
};
NoiseModel noise_model(const AllanResult &r);

// CSV of docs/allan.md (one row per curve and tau, then the terms as comment lines) and back.
std::string allan_to_csv(const AllanResult &r);
AllanResult allan_from_csv(const std::string &text, const std::string &source);

}  // namespace sc::noise
