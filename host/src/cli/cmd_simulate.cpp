// strapcal simulate — a raw session of a simulated sensor (sim/sim.hpp, docs/formats.md).
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include "io/constants.hpp"
#include "cli/args.hpp"
#include "cli/command.hpp"
#include "io/error.hpp"
#include "io/files.hpp"
#include "io/params_json.hpp"
#include "io/session_csv.hpp"
#include "sc/host_version.hpp"
#include "sim/plans_table.hpp"
#include "sim/sim.hpp"

namespace {

struct Opts {
  std::string out, truth, plan = "default", save_truth, save_plan, imutk_acc, imutk_gyr;
  std::string seed_text = "1";
  std::uint64_t seed = 1;
  double rate_hz = 100, lat_deg = 45, alt_m = 0, g_mps2 = 0;
  double duration_s = 600;  // static plan
  std::vector<double> plateaus{-20, 0, 25, 50, 70};
  double ramp_degc_per_min = 2.0, soak_s = 60.0;
  double noise_scale = 1.0;
  double self_heat_degc = std::numeric_limits<double>::quiet_NaN(), self_heat_tau_s = 300;
  int acc_bits = 16, gyr_bits = 16;
  double acc_range_g = 16, gyr_range_dps = 2000;
  bool quiet = false;
  // handheld / faces plans, logger traits (docs/formats.md, "Hand tremor and logger traits"). NaN:
  // the plan's default.
  bool offset_binary = false, no_initial_rest = false;
  double jitter = std::numeric_limits<double>::quiet_NaN();
  double drop_rate = std::numeric_limits<double>::quiet_NaN();
  // ramp-* plans and the thermal effects beyond the model (sim/thermal_effects.hpp).
  double ramp_low_degc = -20, ramp_high_degc = 70;
  double hyst_acc_mps2 = 0, hyst_gyr_dph = 0, bias_lag_s = 0, temp_update_s = 0;
  double temp_lsb_degc = 1.0 / 256.0, acc_t5 = 0, gyr_t5 = 0;
  // Nonlinear truth terms (sim.hpp, NonlinearTruth): K2 "random" or mg/g^2, G2 (deg/h)/g^2.
  std::string acc_k2;
  double gyr_g2_dph = 0;
};

// Logger traits on by default for the handheld plan, off for the others.
constexpr double kHandheldJitter = 0.3, kHandheldDropRate = 0.003;

void scale_noise(sc::sim::TriadNoise &t, double k) {
  for (int i = 0; i < 3; ++i) {
    t.white[i] *= k;
    t.bias_instability[i] *= k;
    t.bias_random_walk[i] *= k;
  }
}

// The largest session simulated in memory: 64 bytes per sample plus ~100 bytes of CSV text,
// about 3.4 GB at the limit (e.g. 5.5 h at 1 kHz).
constexpr double kMaxSamples = 2e7;
// The sample rates of MEMS IMUs (the device core accepts 1..8000 Hz).
constexpr double kMaxRateHz = 8000;

// Every physical argument checked before anything is simulated or written (cli/args.hpp).
void check_args(Opts &o) {
  namespace a = sc::cli;
  o.seed = a::parse_unsigned("--seed", o.seed_text, UINT64_MAX);
  a::check_latitude_deg("--lat", o.lat_deg);
  a::check_altitude_m("--alt", o.alt_m);
  if (o.g_mps2 != 0) a::check_gravity_mps2("--g", o.g_mps2);
  a::check_positive("--rate", o.rate_hz, kMaxRateHz, "Hz");
  a::check_positive("--duration", o.duration_s, kMaxSamples / o.rate_hz, "s");
  for (double t : o.plateaus) a::check_temperature_degc("--plateaus", t);
  a::check_positive("--ramp", o.ramp_degc_per_min, 1000, "degC/min");
  a::check_range("--soak", o.soak_s, 0, 1e6, "s");
  if (!std::isnan(o.self_heat_degc))  // NaN: not given
    a::check_range("--self-heat", o.self_heat_degc, -50, 50, "degC");
  a::check_positive("--self-heat-tau", o.self_heat_tau_s, 1e6, "s");
  a::check_range("--noise-scale", o.noise_scale, 0, 1e3, "");
  // 8 bits and more: the quantiser's weight; 24 bits at most: the firmware's int32 path takes
  // counts within +-2^23.
  a::check_range("--acc-bits", o.acc_bits, 8, 24, "bits");
  a::check_range("--gyr-bits", o.gyr_bits, 8, 24, "bits");
  a::check_positive("--acc-range", o.acc_range_g, 1000, "g");
  a::check_positive("--gyr-range", o.gyr_range_dps, 1e5, "deg/s");
  a::check_temperature_degc("--ramp-low", o.ramp_low_degc);
  a::check_temperature_degc("--ramp-high", o.ramp_high_degc);
  a::check_range("--hysteresis-acc", o.hyst_acc_mps2, 0, 10, "m/s^2");
  a::check_range("--hysteresis-gyr", o.hyst_gyr_dph, 0, 1e5, "deg/h");
  a::check_range("--bias-lag", o.bias_lag_s, 0, 1e5, "s");
  a::check_range("--temp-update", o.temp_update_s, 0, 1e3, "s");
  a::check_range("--temp-lsb", o.temp_lsb_degc, 0, 10, "degC");
  a::check_range("--acc-bias-t5", o.acc_t5, -1e-3, 1e-3, "m/s^2/degC^5");
  a::check_range("--gyr-bias-t5", o.gyr_t5, -1e-3, 1e-3, "rad/s/degC^5");
}

// The simulator's configuration: rate, place, seed, sensor, noise and the thermal effects.
sc::sim::Config sim_config(const Opts &o) {
  sc::sim::Config cfg;
  cfg.rate_hz = o.rate_hz;
  cfg.lat_deg = o.lat_deg;
  cfg.alt_m = o.alt_m;
  cfg.g_mps2 = o.g_mps2;
  cfg.seed = o.seed;
  cfg.sensor.acc_bits = o.acc_bits;
  cfg.sensor.gyr_bits = o.gyr_bits;
  cfg.sensor.acc_range_g = o.acc_range_g;
  cfg.sensor.gyr_range_dps = o.gyr_range_dps;
  if (!(o.noise_scale >= 0)) throw sc::Error("--noise-scale must be >= 0");
  scale_noise(cfg.noise.acc, o.noise_scale);
  scale_noise(cfg.noise.gyr, o.noise_scale);
  cfg.noise.temp_white_degc *= o.noise_scale;
  cfg.sensor.temp_lsb_degc = o.temp_lsb_degc;
  // Signs alternate by axis (+, -, +) so that the axes differ.
  const double sg[3] = {1, -1, 1};
  sc::sim::ThermalEffects &fx = cfg.thermal;
  for (int i = 0; i < 3; ++i) {
    fx.acc_hysteresis_mps2[i] = o.hyst_acc_mps2 * sg[i];
    fx.gyr_hysteresis_rad_s[i] = o.hyst_gyr_dph * sc::kPi / 180.0 / 3600.0 * sg[i];
    fx.acc_bias_t5[i] = o.acc_t5 * sg[i];
    fx.gyr_bias_t5[i] = o.gyr_t5 * sg[i];
  }
  fx.bias_lag_s = o.bias_lag_s;
  fx.temp_update_s = o.temp_update_s;
  return cfg;
}

// The plan named by --plan (or read from a plan file), with the self-heating options;
// table_plan: the rate-table plan with what the table logs.
sc::sim::Plan make_plan(const Opts &o, sc::sim::RateTablePlan &table_plan) {
  sc::sim::Plan plan;
  if (o.plan == "rate-table") {
    sc::sim::RateTableOptions t;
    t.seed = o.seed;
    table_plan = sc::sim::make_rate_table_plan(t);
    plan = table_plan.plan;
  } else if (o.plan == "default")
    plan = sc::sim::default_plan();
  else if (o.plan == "thermal")
    plan = sc::sim::thermal_plan(o.plateaus, o.ramp_degc_per_min, o.soak_s);
  else if (o.plan == "static")
    plan = sc::sim::static_plan(o.duration_s);
  else if (o.plan == "handheld") {
    sc::sim::HandheldOptions h;
    h.seed = o.seed;
    h.initial_rest = !o.no_initial_rest;
    plan = sc::sim::handheld_plan(h);
  } else if (o.plan == "faces") {
    sc::sim::FacesOptions f;
    f.seed = o.seed;
    plan = sc::sim::faces_plan(f);
  } else if (o.plan.rfind("ramp-", 0) == 0) {
    sc::sim::RampOptions r;
    r.kind = o.plan.substr(5);
    r.seed = o.seed;
    r.t_low_degc = o.ramp_low_degc;
    r.t_high_degc = o.ramp_high_degc;
    r.rate_degc_per_min = o.ramp_degc_per_min;
    r.soak_s = o.soak_s;
    plan = sc::sim::ramp_plan(r);
  } else
    plan = sc::sim::load_plan_file(o.plan);
  if (std::isfinite(o.self_heat_degc)) {
    plan.self_heat_degc = o.self_heat_degc;
    if (!(o.self_heat_tau_s > 0)) throw sc::Error("--self-heat-tau must be > 0");
    plan.self_heat_tau_s = o.self_heat_tau_s;
  }
  return plan;
}

// The truth: --truth, or a random unit of the seed; with the nonlinear terms asked for.
sc_params_t make_truth(const Opts &o, const sc::sim::Config &cfg) {
  sc_params_t truth;
  if (!o.truth.empty())
    truth = sc::load_params_file(o.truth).params;
  else
    truth = sc::sim::random_unit(o.seed, cfg.sensor);
  if (o.acc_k2.empty() && o.gyr_g2_dph == 0) return truth;
  sc::sim::NonlinearTruth nt;
  if (o.acc_k2 != "random") {
    std::size_t used = 0;
    double v = 0;
    try {
      v = o.acc_k2.empty() ? 0.0 : std::stod(o.acc_k2, &used);
    } catch (const std::exception &) {
      used = 0;
    }
    if (!o.acc_k2.empty() && (used != o.acc_k2.size() || !std::isfinite(v) || std::fabs(v) > 50))
      throw sc::Error("--acc-k2 must be `random` or a K2 in mg/g^2 within +-50, not `" + o.acc_k2 +
                      "`");
    nt.acc_k2_mg_per_g2 = v;
  }
  if (!std::isfinite(o.gyr_g2_dph) || !(o.gyr_g2_dph >= 0))
    throw sc::Error("--gyr-g2 must be >= 0 (deg/h)/g^2");
  nt.gyr_g2_dph_per_g2 = o.gyr_g2_dph;
  sc::sim::add_nonlinear_truth(truth, o.seed, nt);
  return truth;
}

// The session CSV's comment: what was simulated, the count weights, the logger traits.
std::string session_comment(const Opts &o, const sc::sim::Plan &plan, const sc_params_t &truth,
                            const sc::sim::Config &cfg, const sc::sim::SimResult &r) {
  std::ostringstream comment;
  comment << "strapcal " << sc::kToolVersion << " simulate: plan " << plan.name << ", seed "
          << o.seed << ", rate " << o.rate_hz << " Hz, g " << r.g_mps2 << " m/s^2, lat "
          << o.lat_deg << " deg, serial " << sc::serial_string(truth) << "\n"
          << "raw counts: acc weight " << truth.acc.lsb_weight << " m/s^2, gyr weight "
          << truth.gyr.lsb_weight << " rad/s per count (nominal)";
  if (cfg.jitter_frac > 0 || cfg.drop_rate > 0)
    comment << "\nsampling: jitter " << cfg.jitter_frac << " of the period, drop rate "
            << cfg.drop_rate << " (" << r.dropped_samples << " samples dropped)";
  if (o.offset_binary)
    comment << "\nencoding: offset binary (unsigned counts = two's complement + 2^(bits-1)), acc "
            << o.acc_bits << " bits, gyr " << o.gyr_bits << " bits";
  return comment.str();
}

// The session, the imu_tk pair, the truth and the plan, as asked for.
void write_outputs(const Opts &o, const sc::sim::Plan &plan, const sc_params_t &truth,
                   const sc::sim::Config &cfg, const sc::sim::SimResult &r) {
  sc::write_session_csv(o.out, r.session, session_comment(o, plan, truth, cfg, r));
  if (!o.imutk_acc.empty() || !o.imutk_gyr.empty()) {
    if (o.imutk_acc.empty() || o.imutk_gyr.empty())
      throw sc::Error("--imutk-acc and --imutk-gyr go together");
    sc::write_imutk(o.imutk_acc, o.imutk_gyr, r.session);
  }
  if (!o.save_truth.empty()) {
    sc::ParamsFile f;
    f.params = truth;
    f.extra["provenance"] = {{"generator", "strapcal simulate"},
                             {"simulation", sc::sim::simulation_info(r, cfg)}};
    sc::save_params_file(o.save_truth, f);
  }
  if (!o.save_plan.empty()) {
    const std::string text = sc::sim::plan_to_json(plan).dump(2) + "\n";
    sc::write_file_atomic(o.save_plan, text);
  }
}

void run(Opts &o) {
  check_args(o);
  sc::OutputTransaction outputs;  // all outputs or none (files.hpp)
  sc::sim::Config cfg = sim_config(o);
  sc::sim::RateTablePlan table_plan;  // rate-table: the plan and what the table logs
  const bool table = o.plan == "rate-table";
  const sc::sim::Plan plan = make_plan(o, table_plan);

  if (o.no_initial_rest && o.plan != "handheld")
    throw sc::Error("--no-initial-rest is an option of the handheld plan");
  const bool hand = o.plan == "handheld";
  cfg.jitter_frac = std::isnan(o.jitter) ? (hand ? kHandheldJitter : 0.0) : o.jitter;
  cfg.drop_rate = std::isnan(o.drop_rate) ? (hand ? kHandheldDropRate : 0.0) : o.drop_rate;
  const sc_params_t truth = make_truth(o, cfg);

  const bool tty = !o.quiet && ::isatty(STDERR_FILENO);
  const double samples_est = plan.duration_s() * o.rate_hz;
  if (!(samples_est <= kMaxSamples))
    throw sc::Error("the plan (" + std::to_string(plan.duration_s()) + " s at " +
                    std::to_string(o.rate_hz) + " Hz) needs " + std::to_string(samples_est) +
                    " samples, more than the limit of " + std::to_string(kMaxSamples) +
                    " samples held in memory: lower --rate or the duration");
  if (tty && samples_est > 2e5) {
    cfg.progress = [](double f) {
      std::fprintf(stderr, "\rsimulating %3d%%", static_cast<int>(std::lround(100 * f)));
      std::fflush(stderr);
    };
  }
  const auto t0 = std::chrono::steady_clock::now();
  sc::sim::SimResult r = sc::sim::simulate(truth, plan, cfg);
  if (table) sc::sim::add_table_log(r, table_plan, o.lat_deg);
  if (o.offset_binary) sc::sim::to_offset_binary(r.session, o.acc_bits, o.gyr_bits);
  if (cfg.progress)
    std::fprintf(stderr, "\rsimulated %zu samples, writing...\n", r.session.samples.size());
  write_outputs(o, plan, truth, cfg, r);
  outputs.commit();
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!o.quiet) {
    std::printf("wrote %s: %zu samples, %.1f s at %g Hz, plan %s (%zu rests), seed %llu, serial %s",
                o.out.c_str(), r.session.samples.size(), plan.duration_s(), o.rate_hz,
                plan.name.c_str(), r.rest_intervals.size(), static_cast<unsigned long long>(o.seed),
                sc::serial_string(truth).c_str());
    if (r.saturated_samples > 0) std::printf(", %zu SATURATED samples", r.saturated_samples);
    std::printf(" (%.2f s)\n", secs);
  }
}

const sc::cli::Registrar reg{
    "simulate", [](CLI::App &app) {
      static Opts o;
      auto *cmd = app.add_subcommand(
          "simulate",
          "Simulate a raw session of a MEMS IMU (truth drawn from the seed unless --truth)");
      cmd->add_option("-o,--out", o.out, "session CSV to write (raw counts)")->required();
      cmd->add_option("--truth", o.truth, "truth parameter set (JSON, the fit's schema)")
          ->check(CLI::ExistingFile);
      cmd->add_option("--plan", o.plan,
                      "default | thermal | static | handheld | faces | ramp-heating | "
                      "ramp-cooling | ramp-soak | ramp-uneven | ramp-cycle | rate-table | "
                      "PLAN.json")
          ->capture_default_str();
      cmd->add_option("--seed", o.seed_text, "seed of the unit draw and of the noise (0..2^64-1)")
          ->capture_default_str();
      cmd->add_option("--save-truth", o.save_truth, "write the truth parameter set (JSON)");
      cmd->add_option("--save-plan", o.save_plan, "write the plan used (plan JSON)");
      cmd->add_option("--rate", o.rate_hz, "sample rate, Hz")->capture_default_str();
      cmd->add_option("--lat", o.lat_deg, "latitude, deg (Earth rate, normal gravity)")
          ->capture_default_str();
      cmd->add_option("--alt", o.alt_m, "height above the WGS-84 ellipsoid, m")
          ->capture_default_str();
      cmd->add_option("--g", o.g_mps2, "local gravity, m/s^2 (default: WGS-84 from lat/alt)");
      cmd->add_option("--duration", o.duration_s, "static plan: duration, s")
          ->capture_default_str();
      cmd->add_option("--plateaus", o.plateaus, "thermal plan: plateau temperatures, degC")
          ->delimiter(',')
          ->capture_default_str();
      cmd->add_option("--ramp", o.ramp_degc_per_min,
                      "thermal and ramp-* plans: ramp rate, degC/min")
          ->capture_default_str();
      cmd->add_option(
             "--soak", o.soak_s,
             "thermal plan: soak at each plateau; ramp-* plans: at the start and the end, s")
          ->capture_default_str();
      cmd->add_option("--self-heat", o.self_heat_degc,
                      "self-heating amplitude, degC (T += A (1 - exp(-t/tau)))");
      cmd->add_option("--self-heat-tau", o.self_heat_tau_s, "self-heating time constant, s")
          ->capture_default_str();
      cmd->add_option("--noise-scale", o.noise_scale,
                      "multiply every noise term of the default MEMS noise model")
          ->capture_default_str();
      cmd->add_option("--acc-bits", o.acc_bits, "accelerometer output width, bits")
          ->capture_default_str();
      cmd->add_option("--acc-range", o.acc_range_g, "accelerometer full scale, +- g")
          ->capture_default_str();
      cmd->add_option("--gyr-bits", o.gyr_bits, "gyro output width, bits")->capture_default_str();
      cmd->add_option("--gyr-range", o.gyr_range_dps, "gyro full scale, +- deg/s")
          ->capture_default_str();
      cmd->add_option("--ramp-low", o.ramp_low_degc, "ramp-* plans: lowest temperature, degC")
          ->capture_default_str();
      cmd->add_option("--ramp-high", o.ramp_high_degc, "ramp-* plans: highest temperature, degC")
          ->capture_default_str();
      cmd->add_option("--hysteresis-acc", o.hyst_acc_mps2,
                      "accelerometer bias hysteresis, m/s^2 (+h/2 heating, -h/2 cooling)");
      cmd->add_option("--hysteresis-gyr", o.hyst_gyr_dph, "gyro bias hysteresis, deg/h");
      cmd->add_option("--bias-lag", o.bias_lag_s,
                      "the biases follow the temperature through a first-order lag, s");
      cmd->add_option("--temp-update", o.temp_update_s,
                      "the recorded temperature is updated every this many s (held between)");
      cmd->add_option("--temp-lsb", o.temp_lsb_degc,
                      "quantisation of the recorded temperature, degC")
          ->capture_default_str();
      cmd->add_option("--acc-bias-t5", o.acc_t5,
                      "fifth-order term of the true accelerometer bias, m/s^2/degC^5 (beyond the "
                      "model's cubic)");
      cmd->add_option("--gyr-bias-t5", o.gyr_t5,
                      "fifth-order term of the true gyro bias, rad/s/degC^5");
      cmd->add_option("--imutk-acc", o.imutk_acc, "also write the imu_tk accelerometer file");
      cmd->add_option("--imutk-gyr", o.imutk_gyr, "also write the imu_tk gyro file");
      cmd->add_flag("--offset-binary", o.offset_binary,
                    "write the counts as offset binary (unsigned, + 2^(bits-1))");
      cmd->add_flag("--no-initial-rest", o.no_initial_rest,
                    "handheld plan: start with a turn, no initial rest");
      cmd->add_option("--jitter", o.jitter,
                      "sample-time jitter, fraction of the period 0..0.5 (handheld: 0.3, else 0)");
      cmd->add_option("--drop-rate", o.drop_rate,
                      "probability that a sample is missing, 0..0.5 (handheld: 0.003, else 0)");
      cmd->add_option("--acc-k2", o.acc_k2,
                      "true accelerometer K2: `random` (0.1..1 mg/g^2 per axis, random sign) or "
                      "mg/g^2 for every axis (default: none)");
      cmd->add_option("--gyr-g2", o.gyr_g2_dph,
                      "true quadratic gyro g-sensitivity: each term uniform in +-this, "
                      "(deg/h)/g^2 (default: 0)");
      cmd->add_flag("-q,--quiet", o.quiet, "no summary line, no progress");
      cmd->callback([] { run(o); });
    }};

}  // namespace
