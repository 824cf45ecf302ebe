// Sweep of the fit across the option paths users take (fit_cases.hpp: plans x options x seeds,
// each result checked on a second session of the same unit). Prints:
//   BENCH fit_sweep_cases <N>                      cases run
//   BENCH fit_worse_than_uncalibrated_cases <N>    cases whose written result is worse than no
//                                                  calibration on the second session (target 0)
//   BENCH fit_refused_cases <N>                    cases refused (nothing written)
//   BENCH fit_false_refusals <N>                   refused cases whose forced result is better
//                                                  than no calibration on the second session
//                                                  (every figure; target 0)
//   BENCH fit_rest_rate_lat_dph <x>                default plan, --lat: mean rest rate after
//   BENCH fit_rest_rate_nolat_dph <x>              default plan, no --lat: the same (target <=
//                                                  1.5 x the former + 15.04)
// and one '#' line per case.
#include <cstdio>
#include <vector>

#include "fit_cases.hpp"

int main() {
  using sc::test::FitCase;
  std::vector<FitCase> cases;
  const int kSeeds = 10;
  // The default plan cut to its first 8, 9, 10 and 12 poses (the initial rest is the first);
  // first, so that a partial run reports them.
  for (int s = 1; s <= 25; ++s)
    for (int cut : {8, 9, 10, 12}) {
      FitCase c;
      c.seed = static_cast<std::uint64_t>(1000 + s);
      c.cut_poses = cut;
      cases.push_back(c);
    }
  for (int s = 1; s <= kSeeds; ++s) {
    const auto seed = static_cast<std::uint64_t>(s);
    FitCase c;
    c.seed = seed;
    cases.push_back(c);  // default, --lat
    c.has_lat = false;
    cases.push_back(c);  // default, no --lat
    c.has_lat = true;
    c.lat_error_deg = 30;
    cases.push_back(c);
    c.lat_error_deg = 0;
    for (double h : {1.0, 2.0, 4.0, 6.0, 10.0}) {
      c.self_heat_degc = h;
      cases.push_back(c);
    }
    c.self_heat_degc = 0;
    c.plan = "thermal";
    for (const auto &p : std::vector<std::vector<double>>{
             {15, 35}, {0, 25, 50}, {-20, 25, 70}, {-10, 10, 30, 50}, {}}) {
      c.plateaus = p;
      cases.push_back(c);
    }
    c.plateaus = {};
    for (int o : {0, 1, 2}) {
      c.temp_order = o;
      cases.push_back(c);
    }
    c = FitCase{};
    c.seed = seed;
    c.temp_order = 0;
    c.self_heat_degc = 6;
    cases.push_back(c);
  }
  int worse = 0, refused = 0, false_refused = 0, n_lat = 0, n_nolat = 0;
  double rest_lat = 0, rest_nolat = 0;
  for (const auto &c : cases) {
    const auto r = sc::test::run_case(c);
    if (r.refused) {
      ++refused;
      const auto forced = sc::test::run_case(c, true);
      const bool better = !forced.refused && !forced.worse();
      false_refused += better ? 1 : 0;
      std::printf("# %-52s refused%s: %.160s\n", c.label().c_str(),
                  better ? " FALSELY (forced: better than uncalibrated)" : "", r.error.c_str());
      continue;
    }
    if (r.worse()) ++worse;
    std::printf("# %-52s |a|-g %.3g -> %.3g, dir %.3g -> %.3g deg, rest %.4g -> %.4g deg/h%s\n",
                c.label().c_str(), r.before.g_rms_mps2, r.after.g_rms_mps2, r.before.dir_rms_deg,
                r.after.dir_rms_deg, r.before.rest_rms_dph, r.after.rest_rms_dph,
                r.worse() ? "  WORSE" : "");
    if (c.plan == "default" && c.self_heat_degc == 0 && c.temp_order < 0 && c.lat_error_deg == 0) {
      if (c.has_lat) {
        rest_lat += r.after.rest_rms_dph;
        ++n_lat;
      } else {
        rest_nolat += r.after.rest_rms_dph;
        ++n_nolat;
      }
    }
  }
  std::printf("BENCH fit_sweep_cases %zu\n", cases.size());
  std::printf("BENCH fit_worse_than_uncalibrated_cases %d\n", worse);
  std::printf("BENCH fit_refused_cases %d\n", refused);
  std::printf("BENCH fit_false_refusals %d\n", false_refused);
  std::printf("BENCH fit_rest_rate_lat_dph %.3f deg/h\n", n_lat ? rest_lat / n_lat : 0.0);
  std::printf("BENCH fit_rest_rate_nolat_dph %.3f deg/h\n", n_nolat ? rest_nolat / n_nolat : 0.0);
  return 0;
}
