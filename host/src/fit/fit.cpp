// strapcal host — the fitting engine (see fit.hpp; method and derivations in docs/fit.md):
// the order of the stages, residuals and the parameter set. The stages are in engine.hpp's units.
#include "fit/fit.hpp"

#include "io/constants.hpp"
#include "fit/engine.hpp"
#include "fit/faces.hpp"
#include "fit/table.hpp"
#include "io/params_json.hpp"

namespace sc::fit {

const char *method_name(FitMethod m) {
  switch (m) {
    case FitMethod::Auto: return "auto";
    case FitMethod::Scalar: return "scalar";
    case FitMethod::Faces: return "faces";
    case FitMethod::RateTable: return "rate-table";
  }
  return "scalar";
}

namespace detail {

Vector3d Engine::rest_rate(const StaticInt &si) const {
  Vector3d w = Vector3d::Zero();
  for (int c = si.c_begin; c < si.c_end; ++c) {
    const Chunk &ch = chunks[static_cast<std::size_t>(c)];
    const Vector3d b = gyr_c[0] + gyr_c[1] * ch.P[1] + gyr_c[2] * ch.P[2] + gyr_c[3] * ch.P[3];
    const Vector3d S = Vector3d::Ones() + gyr_s[1] * ch.P[1] + gyr_s[2] * ch.P[2];
    w += ch.n * S.cwiseProduct(Mg * (ch.xg - b - G * ch.a - g2_term(ch.a)));
  }
  return w / si.n;
}

void Engine::residuals() {
  const std::vector<int> use = used_motions();
  Vector3d zero[3] = {Vector3d::Zero(), Vector3d::Zero(), Vector3d::Zero()};
  for (std::size_t k = 0; k < ints.size(); ++k) {
    Pose p;
    p.first = ints[k].first;
    p.last = ints[k].last;
    p.t_start_s = s.samples[p.first].t_s;
    p.t_end_s = s.samples[p.last - 1].t_s;
    p.temp_degc = ints[k].temp;
    p.g_err_before_mps2 = ints[k].xa.norm() - g;
    p.g_err_after_mps2 = ints[k].a.norm() - g;
    p.rest_rate_after_rad_s = rest_rate(ints[k]).norm();
    res.poses.push_back(p);
  }
  // Gyro at rest after calibration (what `strapcal check` reports), against its allowance.
  double s2 = 0, mx = 0, v2 = 0;
  for (const auto &p : res.poses) {
    s2 += p.rest_rate_after_rad_s * p.rest_rate_after_rad_s;
    mx = std::max(mx, p.rest_rate_after_rad_s);
  }
  for (const auto &si : ints) v2 += 3.0 * var_g / si.ng + 3.0 * gyr_floor2;
  const double np = static_cast<double>(std::max<std::size_t>(1, res.poses.size()));
  res.rest_rate_rms_rad_s = std::sqrt(s2 / np);
  res.rest_rate_max_rad_s = mx;
  res.rest_rate_allowance_rad_s = kEarthRate_rad_s + 3.0 * std::sqrt(v2 / np);
  // Never worse than uncalibrated: the rest rate with the nominal weight only (bias included).
  double u2 = 0;
  for (const auto &si : ints) u2 += si.xg.squaredNorm();
  validation.rest_heldout = res.rest_rate_rms_rad_s;
  validation.rest_uncal = std::sqrt(u2 / np);
  if (validation.rest_heldout > validation.rest_uncal) {
    const std::string what =
        "the gyro at rest is worse after calibration than without it (" +
        text::printf_line("%.4g deg/h rms", validation.rest_heldout * 180 / kPi * 3600) +
        " against " + text::printf_line("%.4g deg/h", validation.rest_uncal * 180 / kPi * 3600) +
        ")";
    if (!opt.force)
      throw Error(sc::ErrorCode::Rejected,
                  s.source + ": " + what + "; nothing written (--force to write it)");
    res.warnings.push_back(what);
  }
  if (res.rest_rate_rms_rad_s > 1.5 * res.rest_rate_allowance_rad_s)
    res.warnings.push_back(
        "gyro rate at rest after calibration " +
        text::printf_line("%.4g deg/h rms", res.rest_rate_rms_rad_s * 180 / kPi * 3600) +
        " exceeds the Earth rate plus the rest noise (" +
        text::printf_line("%.4g deg/h", res.rest_rate_allowance_rad_s * 180 / kPi * 3600) +
        ") by more than 1.5x: the gyro bias or g-sensitivity is wrong for these poses");
  for (std::size_t k = 0; k < motions.size(); ++k) {
    const MotionData &md = motions[k];
    MotionResidual mr;
    mr.from_pose = md.from;
    mr.to_pose = md.to;
    mr.duration_s = md.duration;
    mr.used = !md.saturated;
    {
      // "before": nominal weights only: rate = w_g r_g, gravity = w_a r_a. One motion's copy at
      // a time (a copy of every motion's buffer raised the 1 kHz hour's peak; issue 30).
      MotionData raw = md;
      for (std::size_t i = raw.first; i <= raw.last; ++i) {
        double *o = &raw.buf[5 * (i - raw.first)];
        for (int c = 0; c < 3; ++c) o[c] = s.samples[i].gyr[c] * wg;
      }
      mr.dir_err_before_deg =
          angle_deg(integrate(raw, Matrix3d::Identity(), zero, 0, nullptr).transpose() *
                        ints[static_cast<std::size_t>(md.from)].xa,
                    ints[static_cast<std::size_t>(md.to)].xa);
    }
    const Matrix3d R2 = integrate(md, Mg, gyr_s, 2, nullptr);
    // At the rests' end attitudes, as the motion stage fits them: the rests' mean directions
    // alone would add a hand's tremor at the rests' ends to the calibration's figure.
    Vector3d g0, g1;
    end_directions(md, Mg, g0, g1);
    mr.dir_err_after_deg = angle_deg(R2.transpose() * g0, g1);
    res.motions.push_back(mr);
  }
  temperature_points();
  (void)use;
}

void Engine::fill_params() {
  sc_params_t &p = res.params;
  sc_params_identity(&p, wa, wg);
  p.t_ref_degc = t_ref;
  p.t_min_degc = t_min;
  p.t_max_degc = t_max;
  for (int i = 0; i < 3; ++i) {
    for (int q = 0; q < 4; ++q) {
      p.acc.bias[i][q] = acc_c[q][i];
      p.gyr.bias[i][q] = gyr_c[q][i];
    }
    for (int q = 0; q < 2; ++q) {
      p.acc.scale_tc[i][q] = acc_s[q + 1][i];
      p.gyr.scale_tc[i][q] = gyr_s[q + 1][i];
    }
    for (int j = 0; j < 3; ++j) {
      p.acc.m[i][j] = Ma(i, j);
      p.gyr.m[i][j] = Mg(i, j);
      p.g_sens_rad_s_per_mps2[i][j] = G(i, j);
    }
    p.acc_k2_s2_per_m[i] = acc_k2[i];
    for (int j = 0; j < SC_GSENS2_TERMS; ++j) p.g_sens2_rad_s_per_mps2sq[i][j] = G2(i, j);
  }
  // Entries: every parameter of the model, fitted or held, in this order.
  const char *pw[4] = {"", "/degC", "/degC^2", "/degC^3"};
  auto add = [&](const ParamId &id, const std::string &unit) {
    ParamEntry e;
    e.id = id;
    e.name = id.name();
    e.unit = unit;
    e.slot = &id.in(p);
    e.value = *e.slot;
    res.entries.push_back(e);
  };
  using T = ParamId::Triad;
  using K = ParamId::Kind;
  for (T t : {T::Acc, T::Gyr}) {
    const std::string unit = t == T::Acc ? "m/s^2" : "rad/s";
    for (int i = 0; i < 3; ++i)
      for (int q = 0; q < 4; ++q) add({t, K::Bias, i, q}, unit + pw[q]);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) add({t, K::Matrix, i, j}, "1");
    for (int i = 0; i < 3; ++i)
      for (int q = 1; q <= 2; ++q) add({t, K::ScaleTc, i, q}, std::string("1") + pw[q]);
  }
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) add({T::Gyr, K::GSens, i, j}, "(rad/s)/(m/s^2)");
  for (int i = 0; i < 3; ++i) add({T::Acc, K::AccK2, i, 0}, "1/(m/s^2)");
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < SC_GSENS2_TERMS; ++j) add({T::Gyr, K::GSens2, i, j}, "(rad/s)/(m/s^2)^2");
  auto mark = [&](const std::vector<std::string> &names, const MatrixXd &cov) {
    for (std::size_t k = 0; k < names.size(); ++k)
      for (auto &e : res.entries)
        if (e.name == names[k]) {
          e.fitted = true;
          e.sigma = std::sqrt(cov(static_cast<int>(k), static_cast<int>(k)));
        }
  };
  mark(acc_names, cov_acc);
  mark(gs_names, cov_gs);
  mark(gm_names, cov_gm);
  auto block = [&](FitStage kind, const char *stage, const std::vector<std::string> &names,
                   const MatrixXd &cov) {
    // The stage's named terms lead its covariance (nuisance terms such as the Earth rate's
    // horizontal part follow them).
    const auto n = static_cast<Eigen::Index>(names.size());
    if (names.empty() || cov.rows() < n || cov.cols() < n) return;
    CovarianceBlock b;
    b.kind = kind;
    b.stage = stage;
    b.names = names;
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j < n; ++j) b.cov.push_back(cov(i, j));
    res.covariance.push_back(std::move(b));
  };
  block(FitStage::Acc, "accelerometer", acc_names, cov_acc);
  block(FitStage::GyrStatic, "gyro static", gs_names, cov_gs);
  block(FitStage::GyrMotion, "gyro motion", gm_names, cov_gm);
  // Held terms: say so, per group.
  auto held = [&](const std::string &prefix, const std::string &what, const std::string &why) {
    std::size_t n = 0;
    for (const auto &e : res.entries)
      if (!e.fitted && e.name.rfind(prefix, 0) == 0) ++n;
    if (n > 0)
      res.warnings.push_back(what + ": " + std::to_string(n) + " terms held at 0 (nominal), " +
                             why);
  };
  std::string why_t;
  if (!temp_span)
    why_t = "the session does not span temperature (" +
            text::printf_line("%.2f degC", res.session_t_max_degc - res.session_t_min_degc) + ")";
  else if (opt.temp_order >= 0)
    why_t = "by --temp-order " + std::to_string(opt.temp_order) + " given";
  else if (temp_cap < 3)
    why_t =
        "the poses support at most order " + std::to_string(temp_cap) + " (" + tsup.summary + ")";
  else
    why_t = "not supported by the data (order chosen by held-out error and BIC)";
  held("acc.bias", "accelerometer bias temperature terms", why_t);
  held("acc.scale_tc", "accelerometer scale temperature terms", why_t);
  held("gyr.bias", "gyro bias temperature terms", why_t);
  held("gyr.scale_tc", "gyro scale temperature terms", why_t);
  held("gyr.g_sens2", "gyro quadratic g-sensitivity G2", g2_why);
  for (auto &e : res.entries) e.value = *e.slot;
  if (!s.has_temp)
    res.warnings.push_back(
        "the session has no temperature column: a temperature drift during it cannot be "
        "seen (it would hide in the biases and the pose floors); the calibration is valid at "
        "one temperature, taken as T_ref = 25 degC; range " +
        text::printf_line("%.2f..%.2f degC", t_min, t_max));
  set_serial(res.params, opt.serial);
}

void Engine::run() {
  setup();
  build_statics();
  finish_intervals();
  check_poses();
  fit_acc();
  finish_intervals();
  build_motions();
  if (wg == 0) {
    // Unknown gyro count weight: bias and G in counts first, then the weight from motions.
    wg = 1.0;
    apply_gyro_weight();
    fit_gyr_static(false);
    fill_motion_buffers();
    const double k = estimate_gyro_weight();
    for (auto &c : chunks) c.xg *= k;
    wg = k;
    res.warnings.push_back(
        "gyro count weight not given (--gyr-lsb): estimated from the motions "
        "as " +
        text::printf_line("%.6g rad/s per count", wg) + "; M_g is relative to it");
    var_g = 0;
    for (int i = 0; i < 3; ++i) {
      res.gyr_noise_rad_s[i] = std::sqrt(det.gyr_var[i]) * wg;
      var_g += det.gyr_var[i] * wg * wg / 3.0;
    }
  } else {
    apply_gyro_weight();
  }
  finish_intervals();
  fit_gyr_static(false);
  fill_motion_buffers();
  motion_sigmas();
  fit_gyr_motion();
  // Second static pass with the fitted M_g and the Earth rate carried along the poses.
  build_chain();
  fit_gyr_static(true);
  fill_motion_buffers();
  progress(0.9, "residuals");
  residuals();
  fill_params();
  progress(1.0, "done");
}

}  // namespace detail

namespace {

DetectOptions fit_detect_options() {
  DetectOptions d;
  d.require_initial_rest = false;
  return d;
}

FitResult fit_scalar(const Session &s, const FitOptions &opt) {
  detail::Engine e(s, opt);
  e.run();
  FitResult r = std::move(e.res);
  for (auto &en : r.entries) en.slot = nullptr;
  r.method = FitMethod::Scalar;
  return r;
}

}  // namespace

FitResult fit_session(const Session &s, const FitOptions &opt) {
  // A session with a rate-table log is fitted from the known rates (fit/table.hpp).
  if (opt.method == FitMethod::Auto && has_table_log(s)) return fit_rate_table(s, opt);
  if (opt.method == FitMethod::Faces) {
    FitResult r = fit_faces(s, detect_static(s, fit_detect_options()), opt);
    r.method = FitMethod::Faces;
    return r;
  }
  try {
    return fit_scalar(s, opt);
  } catch (const Error &scalar_error) {
    if (opt.method == FitMethod::Scalar) throw;
    // Auto: a six-face session (six faces and three turns) cannot support the scalar method's
    // nine accelerometer terms; fit it with the method it was recorded for.
    Detection det;
    try {
      det = detect_static(s, fit_detect_options());
    } catch (const Error &) {
      throw scalar_error;
    }
    if (!faces_protocol_match(s, det, nullptr)) throw;
    FitResult r = fit_faces(s, det, opt);
    r.method = FitMethod::Faces;
    r.warnings.insert(r.warnings.begin(),
                      std::string("the scalar method cannot fit this session (") +
                          scalar_error.what() +
                          "); it follows the six-face protocol and was fitted with it "
                          "(--method faces)");
    return r;
  }
}

}  // namespace sc::fit
