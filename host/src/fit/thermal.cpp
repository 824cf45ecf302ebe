// strapcal host — thermal ramps: preparation, observations and the fit (thermal.hpp). The
// per-axis estimation (noise model, weighted fit, cross-validation, legs) is in
// thermal_axis.cpp.
#include "fit/thermal.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "io/constants.hpp"
#include "fit/thermal_detail.hpp"
#include "fit/thermal_sensor.hpp"
#include "io/error.hpp"
#include "io/printf.hpp"

namespace sc::fit {

using namespace thermal_detail;

namespace {

constexpr double kMaxRunS = 60.0;         // an observation spans at most this
constexpr double kSlopeHalfWindowS = 30;  // smoothing of dT/dt for the legs
constexpr double kMinSlopeDegcPerS = 0.05 / 60.0;
constexpr double kTiltWarnDeg = 3.0, kTiltFailDeg = 10.0;
constexpr double kSpikeSigmas = 8.0;

double reading(const Sample &x, int c) { return (c < 3 ? x.acc : x.gyr)[c % 3]; }

// Samples whose reading jumps from its +-1 s moving mean by kSpikeSigmas (a bump, a touch).
std::size_t reject_spikes(const Session &s, double rate_hz, std::vector<unsigned char> &used) {
  const std::size_t n = s.samples.size();
  const std::size_t h = std::max<std::size_t>(2, static_cast<std::size_t>(rate_hz));
  std::size_t rejected = 0;
  for (int c = 0; c < 6; ++c) {
    std::vector<double> pre(n + 1, 0);
    double d2 = 0;
    for (std::size_t i = 0; i < n; ++i) {
      pre[i + 1] = pre[i] + reading(s.samples[i], c);
      if (i) d2 += std::pow(reading(s.samples[i], c) - reading(s.samples[i - 1], c), 2);
    }
    const double sig = std::sqrt(d2 / (2.0 * static_cast<double>(std::max<std::size_t>(n - 1, 1))));
    if (!(sig > 0)) continue;
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t lo = i > h ? i - h : 0, hi = std::min(n, i + h + 1);
      const double mm = (pre[hi] - pre[lo]) / static_cast<double>(hi - lo);
      if (std::abs(reading(s.samples[i], c) - mm) > kSpikeSigmas * sig && used[i]) {
        used[i] = 0;
        ++rejected;
      }
    }
  }
  return rejected;
}

}  // namespace

namespace thermal_detail {

PreparedRamp prepare_ramp(const Session &s, int index) {
  PreparedRamp p;
  p.s = &s;
  const std::string name = s.source.empty() ? "ramp " + std::to_string(index + 1) : s.source;
  if (!s.has_temp) throw Error(name + ": a thermal ramp needs a temperature column");
  const std::size_t n = s.samples.size();
  if (n < 20) throw Error(name + ": a thermal ramp needs at least 20 samples");
  p.t.resize(n);
  std::vector<double> T(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Sample &x = s.samples[i];
    for (int c = 0; c < 6; ++c)
      if (!std::isfinite(reading(x, c)))
        throw Error(name + ": sample " + std::to_string(i) + " is not finite");
    if (!std::isfinite(x.temp_degc))
      throw Error(name + ": temperature of sample " + std::to_string(i) + " is not finite");
    p.t[i] = x.t_s;
    T[i] = x.temp_degc;
  }
  ThermalRamp &r = p.info;
  r.source = name;
  r.n_samples = n;
  r.duration_s = p.t.back() - p.t.front();
  r.rate_hz = r.duration_s > 0 ? static_cast<double>(n - 1) / r.duration_s : 0;
  r.temp_first_degc = T.front();
  r.temp_min_degc = *std::min_element(T.begin(), T.end());
  r.temp_max_degc = *std::max_element(T.begin(), T.end());
  p.sensor = analyse_temp(p.t, T);
  p.T_read = reconstruct_temp(p.t, T, p.sensor);
  p.used.assign(n, 1);
  r.n_rejected = reject_spikes(s, r.rate_hz, p.used);

  // Orientation: the mean specific-force direction (file units), and how far 1-minute means
  // stray from it. A ramp is one orientation; a session with poses is not a ramp.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i)
    if (p.used[i])
      mean += Eigen::Vector3d(s.samples[i].acc[0], s.samples[i].acc[1], s.samples[i].acc[2]);
  if (!(mean.norm() > 0)) throw Error(name + ": the accelerometer reads zero throughout");
  const Eigen::Vector3d dir = mean.normalized();
  for (int k = 0; k < 3; ++k) r.gravity_dir[k] = dir[k];
  std::size_t i0 = 0;
  while (i0 < n) {
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    std::size_t i = i0;
    for (; i < n && p.t[i] - p.t[i0] < 60.0; ++i)
      if (p.used[i])
        m += Eigen::Vector3d(s.samples[i].acc[0], s.samples[i].acc[1], s.samples[i].acc[2]);
    if (m.norm() > 0) {
      const double c = std::clamp(m.normalized().dot(dir), -1.0, 1.0);
      r.tilt_spread_deg = std::max(r.tilt_spread_deg, std::acos(c) * 180.0 / kPi);
    }
    i0 = i;
  }
  if (r.tilt_spread_deg > kTiltFailDeg)
    throw Error(ErrorCode::NotObservable,
                name + ": not a single-orientation ramp (the gravity direction moves by " +
                    text::printf_line("%.1f deg", r.tilt_spread_deg) +
                    "); give the multi-position session first and the ramp with --thermal");
  if (r.temp_max_degc - r.temp_min_degc < kMinRampSpanDegc)
    throw Error(ErrorCode::NotObservable,
                name + ": the temperature spans " +
                    text::printf_line("%.2f degC", r.temp_max_degc - r.temp_min_degc) +
                    "; a thermal ramp needs at least " +
                    text::printf_line("%.0f degC", kMinRampSpanDegc));

  // Legs from the smoothed slope; slower than kMinSlopeDegcPerS joins the leg before (the
  // first leg takes the sign of the first clear slope); a leg changing by less than 2 bins or
  // 1 degC is merged into the one before.
  const std::vector<double> sl = temp_slope(p.t, p.T_read, kSlopeHalfWindowS);
  p.heating.assign(n, 1);
  int sign = 0;
  for (double v : sl)
    if (std::abs(v) >= kMinSlopeDegcPerS) {
      sign = v > 0 ? 1 : -1;
      break;
    }
  if (sign == 0) sign = p.T_read.back() >= p.T_read.front() ? 1 : -1;
  for (std::size_t i = 0; i < n; ++i) {
    if (std::abs(sl[i]) >= kMinSlopeDegcPerS) sign = sl[i] > 0 ? 1 : -1;
    p.heating[i] = sign > 0;
  }
  for (int pass = 0; pass < 2; ++pass) {
    std::size_t a = 0;
    while (a < n) {
      std::size_t b = a;
      double lo = p.T_read[a], hi = p.T_read[a];
      while (b < n && p.heating[b] == p.heating[a]) {
        lo = std::min(lo, p.T_read[b]);
        hi = std::max(hi, p.T_read[b]);
        ++b;
      }
      if (a > 0 && hi - lo < 1.0)
        for (std::size_t i = a; i < b; ++i) p.heating[i] = p.heating[a - 1];
      a = b;
    }
  }
  return p;
}

std::vector<ThermalLeg> legs_of(const PreparedRamp &p, int ramp) {
  std::vector<ThermalLeg> out;
  const std::size_t n = p.t.size();
  std::size_t a = 0;
  while (a < n) {
    std::size_t b = a;
    while (b < n && p.heating[b] == p.heating[a]) ++b;
    ThermalLeg l;
    l.ramp = ramp;
    l.heating = p.heating[a] != 0;
    l.t_begin_s = p.t[a];
    l.t_end_s = p.t[b - 1];
    l.temp_from_degc = p.T_read[a];
    l.temp_to_degc = p.T_read[b - 1];
    out.push_back(l);
    a = b;
  }
  return out;
}

std::vector<Obs> build_obs(const std::vector<PreparedRamp> &rs, const Frame &fr) {
  std::vector<Obs> out;
  for (std::size_t r = 0; r < rs.size(); ++r) {
    const PreparedRamp &p = rs[r];
    const std::vector<double> &Te = p.T_eff.empty() ? p.T_read : p.T_eff;
    const std::size_t n = p.t.size();
    Obs cur;
    bool open = false;
    auto close = [&]() {
      if (open && cur.n > 0) {
        for (int c = 0; c < 6; ++c) cur.y[c] /= cur.n;
        for (int k = 0; k < 4; ++k) cur.P[k] /= cur.n;
        cur.t /= cur.n;
        cur.temp /= cur.n;
        out.push_back(cur);
      }
      open = false;
    };
    // The bin of a run follows the smoothed reading, with a margin of a tenth of a bin, so
    // that the noise of the reading at a bin edge does not cut a run into single samples.
    // The runs follow the reading, not the lagged temperature: every lag sees the same
    // observations (only their temperatures change), so that their likelihoods compare.
    std::vector<double> sm;
    temp_slope(p.t, p.T_read, kSlopeHalfWindowS, &sm);
    int bin_now =
        static_cast<int>(std::floor((std::clamp(sm[0], fr.t_min, fr.t_max) - fr.t_min) / fr.bin));
    for (std::size_t i = 0; i < n; ++i) {
      const double Ts = std::clamp(sm[i], fr.t_min, fr.t_max);
      const double lo = fr.t_min + bin_now * fr.bin, hi = lo + fr.bin;
      if (Ts < lo - 0.1 * fr.bin || Ts > hi + 0.1 * fr.bin)
        bin_now = static_cast<int>(std::floor((Ts - fr.t_min) / fr.bin));
      if (!p.used[i]) continue;
      const double T = std::clamp(Te[i], fr.t_min, fr.t_max);
      const int bin = bin_now;
      const bool heat = p.heating[i] != 0;
      if (!open || bin != cur.bin || heat != cur.heating || p.t[i] - cur.t_first > kMaxRunS) {
        close();
        cur = Obs{};
        cur.ramp = static_cast<int>(r);
        cur.bin = bin;
        cur.fold = ((bin % kFolds) + kFolds) % kFolds;
        cur.heating = heat;
        cur.t_first = p.t[i];
        open = true;
      }
      const double dT = T - fr.t_ref;
      double pk = 1;
      for (int k = 0; k < 4; ++k, pk *= dT) cur.P[k] += pk;
      for (int c = 0; c < 6; ++c) cur.y[c] += reading(p.s->samples[i], c);
      cur.t += p.t[i] - p.t.front();
      cur.temp += T;
      cur.n += 1;
    }
    close();
  }
  // Weights: every temperature bin counts equally; its observations share it by samples.
  std::vector<double> per_bin;
  for (const Obs &o : out) {
    if (o.bin >= static_cast<int>(per_bin.size()))
      per_bin.resize(static_cast<std::size_t>(o.bin) + 1, 0);
    per_bin[static_cast<std::size_t>(o.bin)] += o.n;
  }
  for (Obs &o : out) o.w = o.n / per_bin[static_cast<std::size_t>(o.bin)];
  return out;
}

}  // namespace thermal_detail

ThermalFit fit_thermal(const std::vector<const Session *> &ramps, const ThermalOptions &opt) {
  if (ramps.empty()) throw Error("no thermal ramp given");
  if (!(opt.bin_degc > 0)) throw Error("thermal: the temperature bin must be > 0 degC");
  if (opt.order < -1 || opt.order > 3) throw Error("thermal: the order must be 0..3");
  ThermalFit f;
  f.legs = opt.legs;
  f.acc_unit = ramps[0]->acc_unit;
  f.gyr_unit = ramps[0]->gyr_unit;
  std::vector<PreparedRamp> rs;
  for (std::size_t r = 0; r < ramps.size(); ++r) {
    if (ramps[r]->acc_unit != f.acc_unit || ramps[r]->gyr_unit != f.gyr_unit)
      throw Error(ramps[r]->source + ": the thermal ramps must share their units");
    rs.push_back(prepare_ramp(*ramps[r], static_cast<int>(r)));
    f.ramps.push_back(rs.back().info);
    const auto l = legs_of(rs.back(), static_cast<int>(r));
    f.leg_list.insert(f.leg_list.end(), l.begin(), l.end());
  }
  f.temp = rs[0].sensor;
  Frame fr;
  fr.bin = opt.bin_degc;
  fr.t_min = std::numeric_limits<double>::infinity();
  fr.t_max = -fr.t_min;
  for (const auto &p : rs) {
    fr.t_min = std::min(fr.t_min, *std::min_element(p.T_read.begin(), p.T_read.end()));
    fr.t_max = std::max(fr.t_max, *std::max_element(p.T_read.begin(), p.T_read.end()));
  }
  fr.t_ref = std::isfinite(opt.t_ref_degc) ? opt.t_ref_degc
                                           : std::round(rs[0].T_read.front() * 10.0) / 10.0;
  if (fr.t_ref < fr.t_min - 0.5 || fr.t_ref > fr.t_max + 0.5)
    throw Error(ErrorCode::NotObservable,
                "thermal: the reference temperature " + text::printf_line("%.2f degC", fr.t_ref) +
                    " lies outside the ramps' range " + text::printf_line("%.2f", fr.t_min) + ".." +
                    text::printf_line("%.2f degC", fr.t_max));
  fr.t_min = std::min(fr.t_min, fr.t_ref);
  fr.t_max = std::max(fr.t_max, fr.t_ref);
  f.t_ref_degc = fr.t_ref;
  f.t_min_degc = fr.t_min;
  f.t_max_degc = fr.t_max;
  fr.nramps = static_cast<int>(rs.size());
  fr.legs = opt.legs;

  // Noise model at the reading as it is (no lag), then the lag, then the final fit.
  std::vector<Obs> obs = build_obs(rs, fr);
  AxisNoise noise[6];
  for (int c = 0; c < 6; ++c) noise[c] = estimate_noise(rs, obs, fr, c);
  if (opt.lag != 0) choose_lag(rs, fr, noise, f.temp);
  if (f.temp.lag_applied) {
    for (auto &p : rs) p.T_eff = lag_filter(p.t, p.T_read, f.temp.lag_s);
    obs = build_obs(rs, fr);
    for (int c = 0; c < 6; ++c) noise[c] = estimate_noise(rs, obs, fr, c);
  }
  f.n_obs = obs.size();
  double sw = 0, sw2 = 0;
  for (const Obs &o : obs)
    if (selected(fr, o)) {
      sw += o.w;
      sw2 += o.w * o.w / o.n;
    }
  f.effective_samples = sw2 > 0 ? sw * sw / sw2 : 0;
  if (f.n_obs < 8)
    throw Error(ErrorCode::NotObservable,
                "thermal: only " + std::to_string(f.n_obs) +
                    " temperature bins in the ramps; the fit needs at least 8");

  // Cross-validation of every order per axis; the order per triad.
  for (int c = 0; c < 6; ++c) {
    ThermalAxis &ax = f.axis[c];
    ax.name = std::string(c < 3 ? "acc." : "gyr.") + "xyz"[c % 3];
    ax.weight = c < 3 ? opt.acc_weight : opt.gyr_weight;
    ax.white_sigma = noise[c].white_sigma;
    ax.floor_sigma = std::sqrt(noise[c].f2);
    ax.rw_k = std::sqrt(noise[c].K2);
    for (int k = 0; k <= 3; ++k) {
      const CvScore cv = cross_validate(obs, fr, noise[c], c, k);
      ax.heldout_rms[k] = cv.rms;
      ax.heldout_floor[k] = cv.floor;
    }
  }
  for (int tri = 0; tri < 2; ++tri) {
    int best = opt.order;
    if (best < 0) {
      double sc[4], mn = std::numeric_limits<double>::infinity();
      for (int k = 0; k <= 3; ++k) {
        sc[k] = 0;
        for (int a = 0; a < 3; ++a) {
          const ThermalAxis &ax = f.axis[3 * tri + a];
          const double fl = ax.heldout_floor[3] > 0 ? ax.heldout_floor[3] : 1.0;
          sc[k] += std::pow(ax.heldout_rms[k] / fl, 2);
        }
        mn = std::min(mn, sc[k]);
      }
      best = 3;
      for (int k = 0; k <= 3; ++k)
        if (sc[k] <= 1.02 * mn) {
          best = k;
          break;
        }
    }
    (tri == 0 ? f.acc_order : f.gyr_order) = best;
  }
  for (int c = 0; c < 6; ++c) {
    ThermalAxis &ax = f.axis[c];
    ax.order = c < 3 ? f.acc_order : f.gyr_order;
    fit_axis(obs, fr, noise[c], c, ax);
    compare_legs(obs, fr, noise[c], c, ax);
    std::vector<double> resid;
    cross_validate(obs, fr, noise[c], c, ax.order, &resid);
    for (std::size_t i = 0; i < obs.size(); ++i) {
      const Obs &o = obs[i];
      ThermalPoint pt;
      pt.heldout = resid[i];
      pt.axis = c;
      pt.temp_degc = o.temp;
      pt.value = o.y[c] - ax.ramp_const[static_cast<std::size_t>(o.ramp)];
      pt.heating = o.heating;
      pt.fold = o.fold;
      f.points.push_back(pt);
    }
  }
  for (const ThermalRamp &r : f.ramps)
    if (r.tilt_spread_deg > kTiltWarnDeg)
      f.warnings.push_back(r.source + ": the gravity direction moves by " +
                           text::printf_line("%.1f deg", r.tilt_spread_deg) +
                           " during the ramp (a ramp should not move)");
  bool heat = false, cool = false;
  for (const ThermalLeg &l : f.leg_list) (l.heating ? heat : cool) = true;
  if (opt.legs == ThermalLegs::Heating && !heat)
    throw Error(ErrorCode::NotObservable,
                "thermal: --legs heating, but the ramps have no heating leg");
  if (opt.legs == ThermalLegs::Cooling && !cool)
    throw Error(ErrorCode::NotObservable,
                "thermal: --legs cooling, but the ramps have no cooling leg");
  f.cannot = {
      "the bias at the reference temperature: in one orientation it cannot be told from the "
      "gravity and Earth-rate projections (the multi-position session gives it)",
      "the scale factors and their temperature terms: on the axis along gravity the curve is "
      "bias(T) + s(T) g, the two not separable in one orientation",
      "the misalignment and the g-sensitivity (constant in one orientation)"};
  return f;
}

Session remove_thermal_change(const Session &s, const ThermalFit &f) {
  if (s.acc_unit != f.acc_unit || s.gyr_unit != f.gyr_unit)
    throw Error(s.source + ": the session's units differ from the thermal ramps'");
  if (!s.has_temp) throw Error(s.source + ": a temperature column is needed with --thermal");
  Session out = s;
  for (Sample &x : out.samples) {
    for (int c = 0; c < 6; ++c) {
      const double T = std::clamp(x.temp_degc, f.t_min_degc, f.t_max_degc);
      const double d = f.axis[c].change(T, f.t_ref_degc);
      (c < 3 ? x.acc : x.gyr)[c % 3] -= d;
    }
  }
  return out;
}

double ThermalAxis::change(double temp_degc, double t_ref) const {
  const double dT = temp_degc - t_ref;
  double v = 0, p = dT;
  for (int k = 1; k <= order; ++k, p *= dT) v += coef[k] * p;
  return v;
}

double ThermalAxis::change_sigma(double temp_degc, double t_ref) const {
  const double dT = temp_degc - t_ref;
  double g[4] = {0, dT, dT * dT, dT * dT * dT};
  double v = 0;
  for (int i = 1; i <= order; ++i)
    for (int j = 1; j <= order; ++j) v += g[i] * cov[i][j] * g[j];
  return std::sqrt(std::max(0.0, v));
}

}  // namespace sc::fit
