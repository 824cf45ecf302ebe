// strapcal host — fit engine: setup, weights, static statistics, pose diversity (see engine.hpp,
// docs/fit.md).
#include "io/constants.hpp"
#include "fit/engine.hpp"
#include "fit/overload.hpp"
#include "io/session_csv.hpp"

namespace sc::fit::detail {

void Engine::setup() {
  if (s.samples.empty()) throw Error(s.source + ": the session has no samples");
  progress(0.0, "detecting static intervals");
  check_outliers();
  // Gravity, latitude, T_ref and the ranges, the given count weights (fit/context.hpp); after
  // the outlier check, so that a wild temperature row is named as the outlier it is.
  ctx = resolve_context(s, opt, FitMethod::Scalar);
  record_context(ctx, res);
  g = ctx.g_mps2;
  if (ctx.has_lat) {
    lat_s = std::sin(ctx.lat_deg * kPi / 180.0);
    lat_c = std::cos(ctx.lat_deg * kPi / 180.0);
  }
  // The gyro bias comes from all the rests; a session without an initial rest is accepted.
  DetectOptions dopt;
  dopt.require_initial_rest = false;
  det = detect_static(s, dopt);
  res.has_initial_rest = det.has_initial_rest;
  res.initial_rest_s = det.initial_rest_s;
  res.noise_from = det.noise_from;
  drop_saturated_rests();
  trim_overload_rests();
  if (det.statics.empty())
    throw Error(sc::ErrorCode::NotObservable,
                s.source + ": no rest found: the sensor is never still for " +
                    text::printf_line("%.3g s", kMinPoseS) +
                    " (or every still stretch holds a step); a calibration session holds it "
                    "still in each orientation (`strapcal inspect` shows what the detector saw)");
  res.threshold_factor = det.threshold_factor;
  res.window_s = det.window_s;
  res.rate_hz = det.rate_hz;
  res.n_samples = s.samples.size();

  setup_temperature();
  setup_weights();
}

// Rests with a saturated accelerometer sample are not poses (the reading is clipped).
void Engine::drop_saturated_rests() {
  if (det.n_acc_saturated > 0) {
    std::size_t dropped = 0;
    for (std::size_t k = det.statics.size(); k-- > 0;) {
      const auto &iv = det.statics[k];
      bool sat = false;
      for (std::size_t i = iv.first; i < iv.last && !sat; ++i) sat = det.acc_saturated[i] != 0;
      if (sat) {
        det.statics.erase(det.statics.begin() + static_cast<std::ptrdiff_t>(k));
        if (k < det.interval_noise.size())
          det.interval_noise.erase(det.interval_noise.begin() + static_cast<std::ptrdiff_t>(k));
        ++dropped;
      }
    }
    if (dropped > 0)
      res.warnings.push_back(std::to_string(dropped) +
                             " rests excluded: the accelerometer saturated in them (beyond its "
                             "range)");
    if (det.statics.empty())
      throw Error(sc::ErrorCode::NotObservable,
                  s.source + ": every rest has a saturated accelerometer (beyond its range)");
  }
}

// Rests that begin within the overload hold after a saturated input: the samples inside the
// hold are left out; a rest with less than a pose's length left is dropped.
void Engine::trim_overload_rests() {
  const auto ov = rests_in_overload_hold(s, det, opt.overload_hold_s);
  std::size_t trimmed = 0, dropped = 0;
  double worst = 0;
  for (std::size_t k = ov.size(); k-- > 0;) {
    auto &iv = det.statics[ov[k].index];
    worst = std::max(worst,
                     s.samples[std::min(ov[k].clear, iv.last - 1)].t_s - s.samples[iv.first].t_s);
    if (ov[k].clear < iv.last &&
        s.samples[iv.last - 1].t_s - s.samples[ov[k].clear].t_s >= kMinPoseS) {
      iv.first = ov[k].clear;
      ++trimmed;
    } else {
      det.statics.erase(det.statics.begin() + static_cast<std::ptrdiff_t>(ov[k].index));
      if (ov[k].index < det.interval_noise.size())
        det.interval_noise.erase(det.interval_noise.begin() +
                                 static_cast<std::ptrdiff_t>(ov[k].index));
      ++dropped;
    }
  }
  if (!ov.empty())
    res.warnings.push_back(
        "overload: " + std::to_string(ov.size()) + " rests begin within the overload hold (" +
        text::printf_line("%.3g s", opt.overload_hold_s) +
        ") after a saturated input, where the bias shifts and relaxes: " + std::to_string(trimmed) +
        " trimmed (up to " + text::printf_line("%.3g s", worst) + " left out), " +
        std::to_string(dropped) + " excluded (too short after the hold)");
  if (det.statics.empty() && !ov.empty())
    throw Error(sc::ErrorCode::NotObservable,
                s.source + ": every rest lies within the overload hold after a saturation");
}

// The calibration's temperatures from the context: T_ref, the calibrated range, and whether the
// session spans temperature.
void Engine::setup_temperature() {
  temp_span = s.has_temp && (ctx.session_t_max_degc - ctx.session_t_min_degc) >= kMinTempSpanDegc;
  t_ref = ctx.t_ref_degc;
  t_min = ctx.t_min_degc;
  t_max = ctx.t_max_degc;
}

// The count weights of both sensors and the accelerometer's white variance.
void Engine::setup_weights() {
  const auto &rest = det.statics[0];
  wa = ctx.acc_weight_mps2;
  if (!(wa > 0)) {  // an `lsb` column without --acc-lsb
    Vector3d m = Vector3d::Zero();
    for (std::size_t i = rest.first; i < rest.last; ++i)
      m += Vector3d(s.samples[i].acc[0], s.samples[i].acc[1], s.samples[i].acc[2]);
    m /= static_cast<double>(rest.last - rest.first);
    // From the detector's coarse ellipsoid (|m (r - b)| = 1 over all the rests: robust to an
    // offset, offset-binary counts and a first rest that is a handled pose), else from the
    // first rest.
    const bool ell = det.ellipsoid.ok;
    wa = ell ? g * std::cbrt(det.ellipsoid.m.determinant()) : g / m.norm();
    res.warnings.push_back(std::string("accelerometer count weight not given (--acc-lsb): ") +
                           (ell ? "taken from the ellipsoid of the rests as g det(m)^(1/3) = "
                                : "taken from the first rest as g/|r| = ") +
                           text::printf_line("%.6g m/s^2 per count", wa) +
                           "; M_a is relative to it");
  }
  wg = ctx.gyr_weight_rad_s;  // 0: estimated after stage B
  for (int k = 0; k < 3; ++k) {
    res.acc_noise_mps2[k] = std::sqrt(det.acc_var[k]) * wa;
    var_a += det.acc_var[k] * wa * wa / 3.0;
  }
}

void Engine::build_statics() {
  progress(0.1, "static statistics");
  const std::size_t chunk_len =
      std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(kChunkS * det.rate_hz)));
  for (std::size_t k = 0; k < det.statics.size(); ++k) {
    const auto &iv = det.statics[k];
    StaticInt si;
    si.first = iv.first;
    si.last = iv.last;
    si.c_begin = static_cast<int>(chunks.size());
    const std::size_t len = iv.last - iv.first;
    const std::size_t nch = (len + chunk_len - 1) / chunk_len;
    for (std::size_t c = 0; c < nch; ++c) {
      Chunk ch;
      ch.first = iv.first + c * len / nch;
      ch.last = iv.first + (c + 1) * len / nch;
      ch.interval = static_cast<int>(k);
      Vector3d sa = Vector3d::Zero(), sg = Vector3d::Zero();
      double st = 0, p1 = 0, p2 = 0, p3 = 0, sw = 0, sw2 = 0;
      const double m_len = static_cast<double>(ch.last - ch.first);
      for (std::size_t i = ch.first; i < ch.last; ++i) {
        const Sample &x = s.samples[i];
        const double j = static_cast<double>(i - ch.first);
        const double w = (j + 1) * (m_len - j);  // Welch window (see Chunk::xg)
        sa += Vector3d(x.acc[0], x.acc[1], x.acc[2]);
        sg += w * Vector3d(x.gyr[0], x.gyr[1], x.gyr[2]);
        sw += w;
        sw2 += w * w;
        const double T = temp_of(s, x, t_ref);
        const double dt = std::clamp(T, t_min, t_max) - t_ref;
        st += T;
        p1 += dt;
        p2 += dt * dt;
        p3 += dt * dt * dt;
      }
      ch.n = static_cast<double>(ch.last - ch.first);
      ch.xa = sa * (wa / ch.n);
      ch.xg = sg / sw;  // in input units until the gyro weight is known
      ch.ng = sw * sw / sw2;
      ch.temp = st / ch.n;
      ch.P[1] = p1 / ch.n;
      ch.P[2] = p2 / ch.n;
      ch.P[3] = p3 / ch.n;
      chunks.push_back(ch);
    }
    si.c_end = static_cast<int>(chunks.size());
    ints.push_back(si);
  }
}

void Engine::apply_gyro_weight() {
  for (auto &c : chunks) c.xg *= wg;
  var_g = 0;
  for (int k = 0; k < 3; ++k) {
    res.gyr_noise_rad_s[k] = std::sqrt(det.gyr_var[k]) * wg;
    var_g += det.gyr_var[k] * wg * wg / 3.0;
  }
}

void Engine::finish_intervals() {
  for (auto &si : ints) {
    si.n = 0;
    si.xa = si.xg = si.a = Vector3d::Zero();
    double T = 0, P[4] = {0, 0, 0, 0}, vg = 0;
    for (int c = si.c_begin; c < si.c_end; ++c) {
      const Chunk &ch = chunks[static_cast<std::size_t>(c)];
      si.n += ch.n;
      si.xa += ch.n * ch.xa;
      si.xg += ch.n * ch.xg;
      vg += ch.n * ch.n / ch.ng;
      si.a += ch.n * ch.a;
      T += ch.n * ch.temp;
      for (int k = 1; k < 4; ++k) P[k] += ch.n * ch.P[k];
    }
    si.xa /= si.n;
    si.xg /= si.n;
    si.ng = si.n * si.n / vg;
    si.a /= si.n;
    si.temp = T / si.n;
    for (int k = 1; k < 4; ++k) si.P[k] = P[k] / si.n;
  }
}

// A single wild row (a logger's glitch: 1e23 counts, a temperature of 1e6 degC) is named as an
// outlier with its time, before it can masquerade as a motion, a pose or a quantisation limit.
void Engine::check_outliers() const {
  const auto &v = s.samples;
  auto at = [&](std::size_t i) { return text::printf_line("t = %.6g s", v[i].t_s); };
  if (s.has_temp)
    for (std::size_t i = 0; i < v.size(); ++i)
      if (!(v[i].temp_degc >= -100.0 && v[i].temp_degc <= 250.0))
        throw Error(s.source + ": outlier at " + at(i) + ": temperature " +
                    text::printf_line("%.6g degC", v[i].temp_degc) +
                    " is not physical (-100..250 degC); remove the row");
  // Per channel: the 0.1 % and 99.9 % quantiles of a subsample give the session's spread; a
  // value farther than 100 spreads from the median is not a reading.
  const std::size_t stride = std::max<std::size_t>(1, v.size() / 20000);
  for (int ch = 0; ch < 6; ++ch) {
    std::vector<double> q;
    for (std::size_t i = 0; i < v.size(); i += stride)
      q.push_back(ch < 3 ? v[i].acc[ch] : v[i].gyr[ch - 3]);
    auto nth = [&q](std::size_t k) {  // the k-th smallest (selection, not a sort: issue 30)
      std::nth_element(q.begin(), q.begin() + static_cast<std::ptrdiff_t>(k), q.end());
      return q[k];
    };
    const double lo = nth(q.size() / 1000), hi = nth(q.size() - 1 - q.size() / 1000);
    const double med = nth(q.size() / 2), spread = std::max(hi - lo, 1e-9 * (1 + std::abs(med)));
    for (std::size_t i = 0; i < v.size(); ++i) {
      const double x = ch < 3 ? v[i].acc[ch] : v[i].gyr[ch - 3];
      if (std::abs(x - med) > 100.0 * spread)
        throw Error(s.source + ": outlier at " + at(i) + ": " + (ch < 3 ? "acc_" : "gyr_") +
                    kAxis[ch % 3] + " = " + text::printf_line("%.6g", x) +
                    " (the session's values span " + text::printf_line("%.6g..%.6g", lo, hi) +
                    "); remove the row");
    }
  }
}

void Engine::check_poses() {
  // Distinct orientations: gravity directions more than 10 degrees apart.
  std::vector<Vector3d> dirs;
  for (const auto &si : ints) {
    const Vector3d d = pose_direction(si.xa);
    bool dup = false;
    for (const auto &e : dirs)
      if (angle_deg(d, e) < 10.0) dup = true;
    if (!dup) dirs.push_back(d);
  }
  const std::string sat = det.n_acc_saturated > 0
                              ? "; the accelerometer saturated in " +
                                    std::to_string(det.n_acc_saturated) +
                                    " samples (beyond its range: those poses cannot be used)"
                              : "";
  // One orientation over a temperature span: a thermal ramp, which goes with --thermal.
  const std::string ramp =
      dirs.size() == 1 && temp_span
          ? "; one orientation over " + text::printf_line("%.1f degC", t_max - t_min) +
                ": a thermal ramp? give it with --thermal (alone, or with a multi-position "
                "session)"
          : "";
  if (dirs.size() < 9)
    throw Error(sc::ErrorCode::NotObservable,
                s.source + ": too few poses: " + std::to_string(dirs.size()) +
                    " distinct static orientations found (" + std::to_string(ints.size()) +
                    " static intervals); the 9 accelerometer terms need at least 9, 12 or more are "
                    "recommended" +
                    sat + ramp +
                    " (`strapcal inspect` shows the rests found and the directions missing)");
  // Diversity: the gravity directions must span 3-D (not all in one plane / cone).
  Matrix3d S = Matrix3d::Zero();
  for (const auto &d : dirs) S += d * d.transpose();
  Eigen::SelfAdjointEigenSolver<Matrix3d> es(S / static_cast<double>(dirs.size()));
  if (es.eigenvalues()[0] < 0.02)
    throw Error(sc::ErrorCode::NotObservable,
                s.source + ": poses not diverse: the gravity directions of the " +
                    std::to_string(dirs.size()) +
                    " poses lie close to one plane (smallest second moment " +
                    text::printf_line("%.3f", es.eigenvalues()[0]) +
                    "); turn the sensor so that every axis points up and down" + sat +
                    " (`strapcal inspect` shows the directions covered)");
}

}  // namespace sc::fit::detail
