// strapcal host — the thermal-ramp fit's internal pieces (thermal.cpp, thermal_axis.cpp); not
// an API: use fit/thermal.hpp.
#pragma once

#include <vector>

#include <Eigen/Dense>

#include "fit/thermal.hpp"

namespace sc::fit::thermal_detail {

constexpr int kFolds = 5;

// One ramp, ready for the fit.
struct PreparedRamp {
  const Session *s = nullptr;
  std::vector<double> t;               // s
  std::vector<double> T_read;          // the reading (reconstructed when quantised or held)
  std::vector<double> T_eff;           // the reading after the lag filter (empty: none)
  std::vector<unsigned char> used;     // 0: rejected (a spike)
  std::vector<unsigned char> heating;  // leg of every sample
  TempSensorInfo sensor;
  ThermalRamp info;
};

// The frame every observation is expressed in.
struct Frame {
  double t_ref = 25, t_min = 0, t_max = 50, bin = 1;
  int nramps = 1;
  ThermalLegs legs = ThermalLegs::Both;
};

// One observation: a run of samples of one ramp within one temperature bin and one leg.
struct Obs {
  int ramp = 0, bin = 0, fold = 0;
  bool heating = true;
  double n = 0;                      // samples
  double w = 0;                      // weight (every temperature bin sums to 1)
  double t = 0;                      // mean time since the ramp's start, s
  double t_first = 0;                // time of its first sample (building only)
  double temp = 0;                   // mean (clamped) temperature
  double y[6] = {0, 0, 0, 0, 0, 0};  // mean readings, file units
  double P[4] = {0, 0, 0, 0};        // mean dT^k
};

inline bool selected(const Frame &fr, const Obs &o) {
  return fr.legs == ThermalLegs::Both || (fr.legs == ThermalLegs::Heating) == o.heating;
}

// Noise of one axis: white per sample, floor per observation, random walk within a ramp.
struct AxisNoise {
  double white_sigma = 0, f2 = 0, K2 = 0;
};

struct CvScore {
  double rms = 0, floor = 0;
};

PreparedRamp prepare_ramp(const Session &s, int index);
std::vector<ThermalLeg> legs_of(const PreparedRamp &p, int ramp);
std::vector<Obs> build_obs(const std::vector<PreparedRamp> &rs, const Frame &fr);

AxisNoise estimate_noise(const std::vector<PreparedRamp> &rs, const std::vector<Obs> &obs,
                         const Frame &fr, int c);
// resid (if given): every observation's held-out residual (0 for those not selected).
CvScore cross_validate(const std::vector<Obs> &obs, const Frame &fr, const AxisNoise &nz, int c,
                       int order, std::vector<double> *resid = nullptr);
void fit_axis(const std::vector<Obs> &obs, const Frame &fr, const AxisNoise &nz, int c,
              ThermalAxis &ax);
void compare_legs(const std::vector<Obs> &obs, const Frame &fr, const AxisNoise &nz, int c,
                  ThermalAxis &ax);
// Chooses the lag (fills temp.lag_*), re-building the observations for every candidate.
void choose_lag(std::vector<PreparedRamp> &rs, const Frame &fr, const AxisNoise noise[6],
                TempSensorInfo &temp);

}  // namespace sc::fit::thermal_detail
