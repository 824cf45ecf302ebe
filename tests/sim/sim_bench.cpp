// Benchmark of the simulator and the session CSV reader/writer on the session the fit's speed
// benchmark uses: the thermal plan (about 57 min) at 1 kHz, 3.4 M samples.
// Prints BENCH lines (cmake/ScHelpers.cmake: sc_add_bench); times are CPU seconds of one core.
#include <time.h>

#include <cstdio>
#include <string>

#include "io/session_csv.hpp"
#include "sim/sim.hpp"

namespace {
// CPU time of this process: the machines are shared, so wall time overstates the cost.
double cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}
double since(double t0) { return cpu_s() - t0; }
}  // namespace

int main(int argc, char **argv) {
  const std::string dir = argc > 1 ? argv[1] : ".";
  sc::sim::Config cfg;
  cfg.rate_hz = 1000;
  cfg.seed = 1;
  const sc_params_t truth = sc::sim::random_unit(1);
  double t0 = cpu_s();
  const sc::sim::SimResult r = sc::sim::simulate(truth, sc::sim::thermal_plan(), cfg);
  const double t_sim = since(t0);
  const std::size_t n = r.session.samples.size();
  std::printf("BENCH sim_thermal_1khz_seconds %.3f s\n", t_sim);
  std::printf("BENCH sim_samples %zu\n", n);
  std::printf("BENCH sim_msamples_per_s %.2f\n", double(n) / t_sim / 1e6);

  const std::string path = dir + "/sim_bench_thermal_1khz.csv";
  t0 = cpu_s();
  sc::write_session_csv(path, r.session);
  const double t_write = since(t0);
  t0 = cpu_s();
  const sc::Session back = sc::read_session_csv(path);
  const double t_read = since(t0);
  std::remove(path.c_str());
  std::printf("BENCH csv_write_seconds %.3f s\n", t_write);
  std::printf("BENCH csv_read_seconds %.3f s\n", t_read);
  std::printf("BENCH csv_read_mrows_per_s %.2f\n", double(back.samples.size()) / t_read / 1e6);
  if (back.samples.size() != n) {
    std::fprintf(stderr, "sim_bench: read back %zu of %zu rows\n", back.samples.size(), n);
    return 1;
  }
  return 0;
}
