// strapcal host — what `strapcal fit` prints and writes from a FitResult: the summary text, the
// residual figures, the comparison with a truth set, the JSON sections of the parameter file
// (docs/fit.md, "Outputs"; docs/params-json.md) and the HTML report's input (report/report.hpp).
// Pure functions of the result: the command (cli/cmd_fit.cpp) only wires options to them.
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>

#include "fit/fit.hpp"
#include "report/report.hpp"

namespace sc::fit {

// The figures of the fit's own session, before (nominal weights only) and after calibration.
struct ResidualFigures {
  double g_rms_before_mps2 = 0, g_rms_after_mps2 = 0, g_max_after_mps2 = 0;
  double dir_rms_before_deg = 0, dir_rms_after_deg = 0, dir_max_after_deg = 0;
  std::size_t motions_used = 0;
};
ResidualFigures residual_figures(const FitResult &r);

// The detailed summary: session, method, detection, stages, poses, motions, parameters,
// warnings (lines ending in '\n').
std::string summary_text(const FitResult &r, const std::string &source);
// The lines printed even with --quiet: the residual figures and the rest rate after calibration.
std::string figures_text(const FitResult &r);

// (fit - truth) / sigma per fitted entry: the printed table and {name: z}.
struct TruthComparison {
  std::string text;
  nlohmann::json z = nlohmann::json::object();
};
TruthComparison compare_with_truth(const FitResult &r, const sc_params_t &truth);

// The parameter file's "uncertainty" (the structure of the parameters, 1 sigma, null = held)
// and "fit" sections.
nlohmann::json uncertainty_json(const FitResult &r);
nlohmann::json fit_section_json(const FitResult &r, double fit_seconds);

// The HTML report's input (poses, motions, temperature curves, parameter table, warnings).
sc::report::ReportInput report_input(const FitResult &r, const std::string &serial,
                                     const std::string &source);

}  // namespace sc::fit
