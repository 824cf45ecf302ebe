// Rate table against hand turns on the same units (tests/unit/rate_table_cases.hpp): for seeds
// 1..kUnits one simulated unit (truth from the seed) calibrated by hand turns (default plan,
// scalar method) and by the rate table (plan rate-table, fitted from the known rates); the gyro
// scale and misalignment errors of each against the truth, RMS over the units and axes, and the
// stated sigmas beside them. Prints BENCH lines.
#include <cmath>
#include <cstdio>

#include "rate_table_cases.hpp"

int main() {
  constexpr int kUnits = 8;
  double ts = 0, tm = 0, hs = 0, hm = 0, tss = 0, hss = 0, tms = 0, hms = 0;
  for (int seed = 1; seed <= kUnits; ++seed) {
    const auto c = sc::test::run_rate_table_case(static_cast<std::uint64_t>(seed));
    const auto t = sc::test::gyro_errors(c.table_fit, c.truth);
    const auto h = sc::test::gyro_errors(c.hand_fit, c.truth);
    for (const auto &st : c.table_fit.stages)
      std::printf("  %s: chi2/dof %.3f, %s\n", st.name.c_str(), st.chi2_dof, st.optimiser.c_str());
    std::printf(
        "unit %d: table scale %.2f ppm (sigma %.2f), misalignment %.4f mrad (sigma %.4f); "
        "hand turns scale %.1f ppm (sigma %.1f), misalignment %.4f mrad (sigma %.4f)\n",
        seed, t.scale_rms_ppm, t.scale_sigma_rms_ppm, t.misalign_rms_mrad,
        t.misalign_sigma_rms_mrad, h.scale_rms_ppm, h.scale_sigma_rms_ppm, h.misalign_rms_mrad,
        h.misalign_sigma_rms_mrad);
    ts += t.scale_rms_ppm * t.scale_rms_ppm;
    tm += t.misalign_rms_mrad * t.misalign_rms_mrad;
    hs += h.scale_rms_ppm * h.scale_rms_ppm;
    hm += h.misalign_rms_mrad * h.misalign_rms_mrad;
    tss += t.scale_sigma_rms_ppm * t.scale_sigma_rms_ppm;
    hss += h.scale_sigma_rms_ppm * h.scale_sigma_rms_ppm;
    tms += t.misalign_sigma_rms_mrad * t.misalign_sigma_rms_mrad;
    hms += h.misalign_sigma_rms_mrad * h.misalign_sigma_rms_mrad;
  }
  const double n = kUnits;
  std::printf("BENCH rate_table_gyro_scale_err_ppm %.3f ppm\n", std::sqrt(ts / n));
  std::printf("BENCH hand_turn_gyro_scale_err_ppm %.3f ppm\n", std::sqrt(hs / n));
  std::printf("BENCH rate_table_gyro_misalign_err_mrad %.5f mrad\n", std::sqrt(tm / n));
  std::printf("BENCH hand_turn_gyro_misalign_err_mrad %.5f mrad\n", std::sqrt(hm / n));
  std::printf("BENCH rate_table_gyro_scale_sigma_ppm %.3f ppm\n", std::sqrt(tss / n));
  std::printf("BENCH hand_turn_gyro_scale_sigma_ppm %.3f ppm\n", std::sqrt(hss / n));
  std::printf("BENCH rate_table_gyro_misalign_sigma_mrad %.5f mrad\n", std::sqrt(tms / n));
  std::printf("BENCH hand_turn_gyro_misalign_sigma_mrad %.5f mrad\n", std::sqrt(hms / n));
  return 0;
}
