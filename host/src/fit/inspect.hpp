// strapcal host — `strapcal inspect`: what the detector sees in a session and what the fit would
// do with it (docs/inspect.md). Text, JSON and an SVG plot (inspect_plot.cpp).
#pragma once

#include <Eigen/Dense>
#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "fit/detect.hpp"
#include "fit/fit.hpp"
#include "fit/verdict.hpp"
#include "io/session.hpp"

namespace sc::fit {

// Time steps of a session, from its timestamps.
struct TimeQuality {
  double median_dt_s = 0;
  double rate_hz = 0;        // 1 / median_dt_s
  double jitter_rms_s = 0;   // rms of (dt - median) over the steps that are not gaps
  double jitter_max_s = 0;   // largest |dt - median| over those steps
  std::size_t n_gaps = 0;    // steps longer than kGapPeriods periods
  double gap_total_s = 0;    // time lost in them (sum of dt - median)
  double longest_gap_s = 0;  // longest such step
  struct Gap {
    double t_s = 0;  // time of the sample before the gap
    double dt_s = 0;
  };
  std::vector<Gap> gaps;  // the first kMaxGapsListed
};
constexpr double kGapPeriods = 1.5;
constexpr std::size_t kMaxGapsListed = 20;
TimeQuality time_quality(const Session &s);

struct InspectRest {
  std::size_t first = 0, last = 0;
  double t_start_s = 0, length_s = 0;
  double acc_sd[3] = {0, 0, 0};  // per-sample standard deviation in the rest, input units
  double gyr_sd[3] = {0, 0, 0};
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();  // unit, bias-removed (coarse ellipsoid)
};

struct CubeDirection {
  std::string name;  // "+x", "+x-y", "+x+y+z", ...
  std::string kind;  // "face", "edge", "corner"
  Eigen::Vector3d dir = Eigen::Vector3d::Zero();
  double nearest_deg = 180;  // angle to the nearest rest's gravity direction
  bool covered = false;      // nearest_deg <= kCoverDeg
};
constexpr double kCoverDeg = 20.0;

struct Inspection {
  std::string source;
  std::string acc_unit, gyr_unit;  // of the input columns ("lsb", "m/s^2", "rad/s", ...)
  std::size_t n_samples = 0;
  double duration_s = 0;
  TimeQuality time;
  Detection det;
  bool directions_bias_removed = false;  // false: coarse ellipsoid failed, raw directions
  std::vector<InspectRest> rests;
  std::vector<CubeDirection> cube;  // the 26 directions
  std::size_t n_cube_covered = 0;
  std::size_t n_motions = 0;
  double motion_s = 0;
  bool has_temp = false;
  double temp_min_degc = 0, temp_max_degc = 0;
  std::vector<std::string> findings;  // what the session lacks or what to watch (verdict)
  bool fit_ok = false;
  std::string fit_error;                  // the refusal, when !fit_ok
  std::vector<std::string> fit_warnings;  // when fit_ok
  std::size_t fit_poses = 0, fit_motions = 0;
  std::string verdict;  // one line
  // The guided capture's verdict (fit/verdict.hpp, the same code as `record --guide`): terms
  // determined, predicted sigmas, next direction, target met or what is missing.
  Verdict target;
};

// Detects, summarises and runs fit_session(s, opt). Throws sc::Error only when the detector
// itself cannot run (too few samples, time not increasing).
Inspection inspect_session(const Session &s, const FitOptions &opt);

nlohmann::json inspection_to_json(const Inspection &in);
std::string inspection_text(const Inspection &in);

// SVG (gnuplot): gyro and accelerometer norms over time with the rests shaded, and the gravity
// directions on two equal-area hemispheres with the 26 cube directions marked.
void write_inspect_svg(const std::string &path, const Session &s, const Inspection &in);

}  // namespace sc::fit
