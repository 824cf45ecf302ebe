// Helper for the allantools comparison and the speed benchmark (tests/allan/stage.cmake).
//   allan_probe gen N SEED FILE      seeded rate series (little-endian doubles) to FILE
//   allan_probe adev FILE RATE OUT   overlapping ADEV of FILE at every octave and dense factor
//                                    up to N/2: "m,n_terms,tau_s,adev" rows (%.17g) to OUT
//   allan_probe bench N FILE TAUS    times overlapping_adev on N seeded samples (octave taus,
//                                    stop rule of the tool), prints BENCH allan_seconds, writes
//                                    the series to FILE and the taus (one per line) to TAUS
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "noise/allan.hpp"

namespace {

// White noise + random walk + a large constant (the mean removal must cope with it), from
// mt19937_64 with Box-Muller so that the series is the same on every platform's libstdc++.
std::vector<double> series(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 g(seed);
  auto u01 = [&] { return (static_cast<double>(g() >> 11) + 0.5) * (1.0 / 9007199254740992.0); };
  std::vector<double> y(n);
  double rw = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = std::sqrt(-2.0 * std::log(u01()));
    const double a = 2.0 * M_PI * u01();
    rw += 1e-5 * r * std::sin(a);
    y[i] = 0.02 + 3e-3 * r * std::cos(a) + rw;
  }
  return y;
}

void write_bin(const std::string &path, const std::vector<double> &y) {
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char *>(y.data()),
          static_cast<std::streamsize>(y.size() * sizeof(double)));
  if (!f) throw std::runtime_error("cannot write " + path);
}

std::vector<double> read_bin(const std::string &path) {
  std::ifstream f(path, std::ios::binary | std::ios::ate);
  if (!f) throw std::runtime_error("cannot read " + path);
  const auto size = static_cast<std::size_t>(f.tellg());
  std::vector<double> y(size / sizeof(double));
  f.seekg(0);
  f.read(reinterpret_cast<char *>(y.data()), static_cast<std::streamsize>(y.size() * 8));
  return y;
}

}  // namespace

int main(int argc, char **argv) {
  try {
    const std::string mode = argc > 1 ? argv[1] : "";
    if (mode == "gen" && argc == 5) {
      write_bin(argv[4], series(std::stoull(argv[2]), std::stoull(argv[3])));
      return 0;
    }
    if (mode == "adev" && argc == 5) {
      const auto y = read_bin(argv[2]);
      const double rate = std::stod(argv[3]);
      sc::noise::AllanOptions opt;
      opt.min_clusters = 3;  // to m = N/3; then (N-1)/2, allantools drops n = 1
      opt.spacing = sc::noise::TauSpacing::Dense;
      auto ms = sc::noise::tau_factors(y.size(), opt);
      // the largest allowed factor too, and the octaves
      opt.spacing = sc::noise::TauSpacing::Octave;
      for (auto m : sc::noise::tau_factors(y.size(), opt)) ms.push_back(m);
      ms.push_back((y.size() - 1) / 2);  // n_terms = 2 or 3: the far end
      std::sort(ms.begin(), ms.end());
      ms.erase(std::unique(ms.begin(), ms.end()), ms.end());
      const auto pts = sc::noise::overlapping_adev(y, rate, ms);
      FILE *out = std::fopen(argv[4], "w");
      if (!out) throw std::runtime_error("cannot write output");
      for (const auto &p : pts)
        std::fprintf(out, "%zu,%zu,%.17g,%.17g\n", p.m, p.n_terms, p.tau_s, p.adev);
      std::fclose(out);
      return 0;
    }
    if (mode == "bench" && argc == 5) {
      const std::size_t n = std::stoull(argv[2]);
      const auto y = series(n, 12345);
      const auto ms = sc::noise::tau_factors(n, sc::noise::AllanOptions{});
      const double rate = 100.0;
      double best = 1e30;
      double sink = 0;
      for (int rep = 0; rep < 3; ++rep) {
        const auto t0 = std::chrono::steady_clock::now();
        const auto pts = sc::noise::overlapping_adev(y, rate, ms);
        const auto t1 = std::chrono::steady_clock::now();
        sink += pts.back().adev;
        best = std::min(best, std::chrono::duration<double>(t1 - t0).count());
      }
      std::printf("BENCH allan_seconds %.4f s  (%zu samples, %zu taus, best of 3; check %.3g)\n",
                  best, n, ms.size(), sink);
      write_bin(argv[3], y);
      FILE *t = std::fopen(argv[4], "w");
      if (!t) throw std::runtime_error("cannot write taus");
      for (auto m : ms) std::fprintf(t, "%.17g\n", static_cast<double>(m) / rate);
      std::fclose(t);
      return 0;
    }
    std::fprintf(stderr,
                 "usage: allan_probe gen N SEED FILE | adev FILE RATE OUT | bench N FILE TAUS\n");
    return 2;
  } catch (const std::exception &e) {
    std::fprintf(stderr, "allan_probe: %s\n", e.what());
    return 1;
  }
}
