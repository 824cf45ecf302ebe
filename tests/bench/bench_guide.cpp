// BENCH guide_refresh_ms: one refresh of the `strapcal record --guide` view at 1 kHz input — the
// 200 samples of a 0.2 s refresh pushed, the snapshot (stillness gate over the detector window,
// the latest verdict) and the 120 x 40 ANSI frame — on a simulated handheld session at 1 kHz fed
// at 10 times real time, with the worker thread re-running the detector and the verdict once per
// second of stream meanwhile (as in the live view). Mean and largest refresh over the session.
// BENCH guide_update_ms: one worker update (detector + verdict) on the whole session at its end,
// the cost per second of stream that the worker must stay under (1000 ms).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>

#include "fit/detect_live.hpp"
#include "fit/verdict.hpp"
#include "guide/guide.hpp"
#include "guide/view.hpp"
#include "sim/sim.hpp"

int main() {
  using clk = std::chrono::steady_clock;
  sc::sim::Config cfg;
  cfg.rate_hz = 1000;
  cfg.seed = 9;
  cfg.lat_deg = 45;
  sc::sim::HandheldOptions h;
  h.seed = 9;
  const auto sim =
      sc::sim::simulate(sc::sim::random_unit(9, cfg.sensor), sc::sim::handheld_plan(h), cfg);
  const auto &v = sim.session.samples;
  sc::guide::GuideOptions go;
  go.verdict.target.initial_rest_s = 1.5;
  double sum_ms = 0, max_ms = 0;
  std::size_t n = 0;
  {
    sc::guide::Guide g(sim.session, go);
    const sc::guide::ViewInfo vi{"sim:bench", "bench.csv", 600};
    const std::size_t per = 200;  // 0.2 s at 1 kHz
    for (std::size_t i = 0; i + per <= v.size(); i += per) {
      const auto t0 = clk::now();
      for (std::size_t k = i; k < i + per; ++k) g.push(v[k]);
      const auto s = g.snapshot();
      const std::string frame =
          sc::guide::ansi_frame(sc::guide::render_lines(s, go, vi, 120, 39), false);
      const double ms = std::chrono::duration<double, std::milli>(clk::now() - t0).count();
      if (frame.empty()) return 1;
      sum_ms += ms;
      max_ms = std::max(max_ms, ms);
      ++n;
      std::this_thread::sleep_until(t0 + std::chrono::milliseconds(20));  // 10 x real time
    }
  }
  std::printf("BENCH guide_refresh_ms %.3f ms\n", sum_ms / static_cast<double>(n));
  std::printf("BENCH guide_refresh_max_ms %.3f ms\n", max_ms);
  sc::fit::LiveDetector ld(sim.session, 1.0);
  for (const auto &x : v) ld.push(x);
  const auto t0 = clk::now();
  if (!ld.update()) return 1;
  const auto verdict = sc::fit::session_verdict(ld.session(), ld.detection(), go.verdict);
  const double ms = std::chrono::duration<double, std::milli>(clk::now() - t0).count();
  std::printf("BENCH guide_update_ms %.1f ms (%zu samples, %zu rests)\n", ms, v.size(),
              verdict.n_rests);
  return 0;
}
