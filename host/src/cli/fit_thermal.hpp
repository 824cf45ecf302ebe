// strapcal fit --thermal: single-orientation temperature ramps with a multi-position session
// (or alone) — loading, the ramp fit (fit/thermal.hpp), the merge of its temperature terms into
// the multi-position result, and the check of the result on the ramps (docs/fit.md, "Thermal
// ramps").
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/session_input.hpp"
#include "fit/fit.hpp"
#include "fit/thermal.hpp"

namespace sc::cli {

struct ThermalArgs {
  std::vector<std::string> files;
  std::string legs = "both";
  std::string lag = "auto";
  double bin_degc = 1.0;
};

void add_thermal_options(CLI::App *cmd, ThermalArgs &a);

struct ThermalRun {
  std::vector<Session> ramps;
  fit::ThermalFit fit;
};

// Loads the ramps (with the session input options) and fits them about t_ref (NaN: the first
// ramp's start). Prints the loading summaries unless quiet.
ThermalRun fit_thermal_ramps(const ThermalArgs &a, const SessionInput &in, double t_ref,
                             bool quiet);

// The reference temperature of a joint fit: t_ref_opt when finite, else the midpoint of the
// multi-position session's range (rounded to 0.1 degC, as the fit rounds it).
double joint_t_ref(const Session &poses, double t_ref_opt);

// Writes the ramps' bias temperature terms (in the set's physical units) into r: parameters,
// entries (fitted, with their sigmas), orders, the calibrated range; says what was held. Sets
// the thermal axes' physical weights from the set.
void merge_thermal(fit::FitResult &r, fit::ThermalFit &tf);

// Each ramp checked with the multi-position calibration alone (`before`) and with the ramps'
// terms (`after`); printed unless quiet; the JSON array of the figures.
nlohmann::json check_ramps(const ThermalRun &run, const sc_params_t &before,
                           const sc_params_t &after, double g_mps2, bool quiet);

// A ramp alone (no multi-position session): prints the fit and writes its JSON to out (and
// the HTML report with its plots when report is not empty).
void run_ramp_only(const ThermalArgs &a, const SessionInput &in, const std::string &out,
                   const std::string &report, double t_ref, double acc_lsb, double gyr_lsb,
                   bool quiet);

}  // namespace sc::cli
