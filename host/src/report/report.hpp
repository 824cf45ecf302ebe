// strapcal host — the calibration report: one self-contained HTML file (inline SVG plots made by
// gnuplot's SVG terminal, no external resources) that opens offline. docs/report.md.
//
// The fit fills a ReportInput; write_report() renders it. Every vector may be empty: its
// section then says "not available" instead of a plot. Numbers are in the units the field
// names carry.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "noise/allan.hpp"

namespace sc::report {

// One static interval of the session: |a| - g before (raw * nominal weight) and after the fit.
struct StaticPose {
  int index = 0;
  double t_start_s = 0, t_end_s = 0;
  double temp_degc = 0;
  double g_err_before_mps2 = 0;
  double g_err_after_mps2 = 0;
};

// One motion between two static poses: the angle between the gravity direction of the next
// pose and the one propagated through the motion with the gyro, before and after the fit.
struct Motion {
  int index = 0;
  int from_pose = 0, to_pose = 0;
  double dir_err_before_deg = 0;
  double dir_err_after_deg = 0;
};

// One axis of a temperature dependence: measured points (e.g. per static plateau) and the
// fitted polynomial value(T) = sum_k coeffs[k] * (T - t_ref_degc)^k, in the same unit.
struct TempAxis {
  std::vector<double> temp_degc;
  std::vector<double> value;
  std::vector<double> coeffs;  // [c0, c1, c2, c3] (bias) or [0, s1, s2] (scale), may be empty
};

// A temperature plot: e.g. "accelerometer bias" in "m/s^2", or "gyroscope scale" in "ppm"
// (the fit chooses the unit and scales value and coeffs alike).
struct TempDependence {
  std::string title;
  std::string unit;
  double t_ref_degc = 25, t_min_degc = -40, t_max_degc = 85;
  std::array<TempAxis, 3> axes;  // x, y, z
  std::string points_note;       // what the measured points are (the caption says it)
};

// One axis of a thermal ramp fit (fit/thermal.hpp): the runs' readings by leg (minus their
// ramp's constant), the single curve the firmware gets, and each run's residual when its
// temperature bin was held out (right-hand axis), in the same unit.
struct ThermalRampAxis {
  std::string title;  // e.g. "gyr.y"
  std::string unit;
  double t_ref_degc = 25, t_min_degc = -40, t_max_degc = 85;
  std::vector<double> heat_temp_degc, heat_value, cool_temp_degc, cool_value;
  std::vector<double> coeffs;  // [0, c1, c2, c3]
  std::vector<double> heldout_temp_degc, heldout_resid;
  std::string caption;  // held-out ratio, leg difference
};

struct ParamRow {
  std::string name;  // e.g. "acc.bias.x.c0"
  double value = 0;
  double sigma = -1;  // 1-sigma uncertainty; < 0 or NaN = not available
  std::string unit;
};

// One gyro term of a rate-table calibration beside what hand turns give for the same unit
// (section "Rate table against hand turns"; docs/report.md).
struct GyroComparisonRow {
  std::string name;                       // e.g. "gyr.m.0.0"
  std::string unit;                       // of value and sigmas
  double value = 0, sigma = 0;            // the rate-table fit
  double hand_value = 0, hand_sigma = 0;  // hand turns (see ReportInput::comparison_note)
};

struct ReportInput {
  std::string title = "strapcal calibration report";
  std::string serial;
  std::string session_source;                                // session file name(s)
  std::string tool_version;                                  // empty: the running tool's version
  std::vector<std::pair<std::string, std::string>> summary;  // free "key: value" lines
  std::vector<StaticPose> poses;
  std::vector<Motion> motions;
  std::vector<TempDependence> temperature;  // bias / scale against temperature
  std::vector<ThermalRampAxis> thermal;     // thermal ramps (--thermal), one per axis
  std::vector<ParamRow> params;
  std::vector<std::string> warnings;
  std::optional<sc::noise::AllanResult> allan;  // plots ADEV with the fitted noise lines
  // Rate-table fits: the gyro terms beside hand turns, and where the hand-turn figures come
  // from. Empty: no such section.
  std::vector<GyroComparisonRow> gyro_comparison;
  std::string comparison_note;
};

// Writes the report to `path` (atomically). Runs `gnuplot` (the SVG terminal) as a subprocess
// on data files in a fresh temporary directory, removed afterwards. Throws sc::Error if gnuplot
// is missing or fails (the message says so and names the Debian package gnuplot-nox).
void write_report(const std::string &path, const ReportInput &in);

// The same document as a string (write_report() writes this).
std::string render_report(const ReportInput &in);

}  // namespace sc::report
