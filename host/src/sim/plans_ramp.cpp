// strapcal host — single-orientation thermal ramps as the autopilots' thermal calibrations
// record them (sim.hpp, ramp_plan): the sensor still in one (tilted) orientation while the
// temperature follows a profile.
#include <cmath>
#include <random>

#include "io/error.hpp"
#include "sim/sim.hpp"

namespace sc::sim {

namespace {

Segment hold_until(double duration_s, double temp_end_degc) {
  Segment s;
  s.kind = Segment::Kind::Rest;
  s.duration_s = duration_s;
  s.temp_end_degc = temp_end_degc;
  return s;
}

// Appends a linear change to temp_degc at rate_degc_per_min (from the plan's last temperature).
void ramp_to(Plan &p, double &T, double temp_degc, double rate_degc_per_min) {
  const double d = std::abs(temp_degc - T) / rate_degc_per_min * 60.0;
  if (d > 0) p.segments.push_back(hold_until(d, temp_degc));
  T = temp_degc;
}

}  // namespace

Plan ramp_plan(const RampOptions &o) {
  if (!(o.rate_degc_per_min > 0)) throw Error("ramp plan: the rate must be > 0 degC/min");
  if (!(o.t_high_degc > o.t_low_degc)) throw Error("ramp plan: high must be above low");
  Plan p;
  p.name = "ramp-" + o.kind;
  std::mt19937_64 rng(o.seed * 0x9E3779B97F4A7C15ull + 77);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  // A tilted, arbitrary orientation: gravity is not along an axis.
  p.initial_rpy_deg[0] = 25.0 * u(rng);
  p.initial_rpy_deg[1] = 25.0 * u(rng);
  p.initial_rpy_deg[2] = 180.0 * u(rng);
  const double lo = o.t_low_degc, hi = o.t_high_degc, r = o.rate_degc_per_min;
  double T = 0;
  if (o.kind == "heating") {
    p.initial_temp_degc = T = lo;
    p.segments.push_back(hold_until(o.soak_s, lo));
    ramp_to(p, T, hi, r);
  } else if (o.kind == "cooling") {
    p.initial_temp_degc = T = hi;
    p.segments.push_back(hold_until(o.soak_s, hi));
    ramp_to(p, T, lo, r);
  } else if (o.kind == "soak") {
    // Out of a freezer: held cold, then an exponential-like warm-up (fast first, slowing down
    // towards the room), approximated by pieces of decreasing rate.
    p.initial_temp_degc = T = lo;
    p.segments.push_back(hold_until(o.soak_s, lo));
    const double span = hi - lo;
    const double fr[5] = {0.4, 0.25, 0.15, 0.12, 0.08};
    const double rates[5] = {3.0 * r, 1.5 * r, r, 0.6 * r, 0.3 * r};
    for (int k = 0; k < 5; ++k) ramp_to(p, T, T + fr[k] * span, rates[k]);
  } else if (o.kind == "uneven") {
    // Heating at alternating slow and fast rates: the slow stretches hold most samples.
    p.initial_temp_degc = T = lo;
    p.segments.push_back(hold_until(o.soak_s, lo));
    const int pieces = 6;
    for (int k = 1; k <= pieces; ++k)
      ramp_to(p, T, lo + (hi - lo) * k / pieces, k % 2 ? 0.25 * r : 3.0 * r);
  } else if (o.kind == "cycle") {
    // Heating and cooling legs over the same range: mid -> high -> low -> high.
    p.initial_temp_degc = T = 0.5 * (lo + hi);
    p.segments.push_back(hold_until(o.soak_s, T));
    ramp_to(p, T, hi, r);
    ramp_to(p, T, lo, r);
    ramp_to(p, T, hi, r);
  } else {
    throw Error("ramp plan: unknown kind \"" + o.kind +
                "\" (heating, cooling, soak, uneven, cycle)");
  }
  p.segments.push_back(hold_until(o.soak_s, T));
  return p;
}

}  // namespace sc::sim
