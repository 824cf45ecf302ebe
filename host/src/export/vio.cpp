// strapcal host — the noise terms of an Allan analysis for the visual-inertial estimators:
// the pick shared by Kalibr, OpenVINS and VINS-Fusion, and the OpenVINS and VINS-Fusion files
// (export.hpp; docs/export.md quotes each reader's source).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "export/export.hpp"
#include "io/error.hpp"
#include "io/printf.hpp"

namespace sc::exporter {

namespace {

// Largest axis value of a term; a term not found is bounded from above by the curve itself
// (every noise adds to the Allan variance): N <= min adev(tau) sqrt(tau), K <= adev sqrt(3 /
// tau) at the largest tau.
NoiseTerm pick_term(const sc::noise::AllanResult &a, const char *triad, bool walk,
                    const std::string &target) {
  NoiseTerm out;
  std::ostringstream how;
  const std::string si = triad[0] == 'a' ? "m/s^2" : "rad/s";
  for (const char *axn : {"_x", "_y", "_z"}) {
    const std::string name = std::string(triad) + axn;
    const sc::noise::AllanCurve *c = nullptr;
    for (const auto &cv : a.curves)
      if (cv.name == name) c = &cv;
    if (!c || c->points.empty()) throw Error("Allan result has no curve " + name);
    if (c->unit != si)
      throw Error("Allan curve " + name + " is in " + c->unit + ", " + target + " needs " + si +
                  " (run strapcal allan with --params or the lsb weights)");
    const auto &t = walk ? c->terms.rate_random_walk : c->terms.random_walk;
    double v;
    if (t.found) {
      v = t.value;
      how << " " << name << " " << text::g(v, 9);
    } else {
      if (walk) {
        v = c->points.back().adev * std::sqrt(3.0 / c->points.back().tau_s);
      } else {
        v = INFINITY;
        for (const auto &p : c->points) v = std::min(v, p.adev * std::sqrt(p.tau_s));
      }
      how << " " << name << " <= " << text::g(v, 9) << " (not visible: upper bound)";
    }
    out.value = std::max(out.value, v);
  }
  out.how = how.str();
  return out;
}

// The comment lines every noise file starts with (after a %YAML directive where one is needed).
std::string noise_header(const std::string &target, const std::string &file,
                         const sc::noise::AllanResult &a, const NoiseTerms &n,
                         const ExportOptions &opt) {
  std::ostringstream o;
  o << "# strapcal export for " << target << " (" << file << "), from the Allan analysis of "
    << a.source << "\n"
    << "# " << a.n_samples << " samples at " << text::g(a.rate_hz, 9)
    << " Hz; the largest axis value "
    << "of each term (IEEE Std 952: N read at tau = 1 s, K at tau = 3 s).\n"
    << "# One isotropic value per sensor: no per-axis noise, no bias instability (flicker) "
       "term.\n"
    << (a.motion.empty() ? std::string()
                         : "# WARNING: written with --force although the session had motions (" +
                               a.motion + ")\n")
    << "# Estimators are usually run with these inflated for a moving, vibrating platform; they "
       "are not inflated here.\n";
  if (opt.params)
    for (const auto &w : nonlinear_notes(*opt.params, target)) o << "# NOTE: " << w << "\n";
  o << "# accelerometer noise density per axis:" << n.acc_n.how << "\n"
    << "# accelerometer random walk per axis:" << n.acc_w.how << "\n"
    << "# gyroscope noise density per axis:" << n.gyr_n.how << "\n"
    << "# gyroscope random walk per axis:" << n.gyr_w.how << "\n";
  return o.str();
}

}  // namespace

NoiseTerms allan_noise_terms(const sc::noise::AllanResult &a, const ExportOptions &opt,
                             const std::string &target) {
  if (!a.motion.empty() && !opt.kalibr_force)
    throw Error(a.source + ": the session had motions (" + a.motion +
                "): its Allan curve holds the rests and turns, not only the sensor's noise "
                "(random walks come out orders of magnitude too large). Record the sensor at "
                "rest for the noise, or pass --force");
  NoiseTerms n;
  n.acc_n = pick_term(a, "acc", false, target);
  n.acc_w = pick_term(a, "acc", true, target);
  n.gyr_n = pick_term(a, "gyr", false, target);
  n.gyr_w = pick_term(a, "gyr", true, target);
  return n;
}

std::string export_kalibr(const sc::noise::AllanResult &a, const ExportOptions &opt) {
  const NoiseTerms n = allan_noise_terms(a, opt, "Kalibr");
  std::ostringstream o;
  o << noise_header("Kalibr", "imu.yaml", a, n, opt)
    << "# Kalibr's IMU models (calibrated, scale-misalignment, scale-misalignment-size-effect) "
       "have no accelerometer K2 and no quadratic gyro g-sensitivity G2.\n"
    << "accelerometer_noise_density: " << text::g(n.acc_n.value, 9)
    << "  # [ m / s^2 / sqrt(Hz) ]\n"
    << "accelerometer_random_walk: " << text::g(n.acc_w.value, 9) << "  # [ m / s^3 / sqrt(Hz) ]\n"
    << "gyroscope_noise_density: " << text::g(n.gyr_n.value, 9) << "  # [ rad / s / sqrt(Hz) ]\n"
    << "gyroscope_random_walk: " << text::g(n.gyr_w.value, 9) << "  # [ rad / s^2 / sqrt(Hz) ]\n"
    << "rostopic: " << opt.kalibr_topic << "\n"
    << "update_rate: " << text::g(a.rate_hz, 9) << "  # [ Hz ]\n";
  return o.str();
}

std::string export_openvins(const sc::noise::AllanResult &a, const ExportOptions &opt) {
  const NoiseTerms n = allan_noise_terms(a, opt, "OpenVINS");
  std::ostringstream o;
  // OpenVINS reads its YAML with OpenCV's cv::FileStorage, which wants the directive first.
  o << "%YAML:1.0\n"
    << noise_header("OpenVINS", "kalibr_imu_chain.yaml", a, n, opt)
    << "# OpenVINS reads the four noise terms under imu0 (ov_msckf/src/core/VioManagerOptions.h,\n"
    << "# print_and_load_noise: parse_external(\"relative_config_imu\", \"imu0\", ...)); a flat "
       "file leaves its defaults.\n"
    << "imu0:\n"
    << "  accelerometer_noise_density: " << text::g(n.acc_n.value, 9)
    << "  # [ m / s^2 / sqrt(Hz) ]\n"
    << "  accelerometer_random_walk: " << text::g(n.acc_w.value, 9)
    << "  # [ m / s^3 / sqrt(Hz) ]\n"
    << "  gyroscope_noise_density: " << text::g(n.gyr_n.value, 9) << "  # [ rad / s / sqrt(Hz) ]\n"
    << "  gyroscope_random_walk: " << text::g(n.gyr_w.value, 9) << "  # [ rad / s^2 / sqrt(Hz) ]\n"
    << "  rostopic: " << opt.kalibr_topic << "\n"
    << "  update_rate: " << text::g(a.rate_hz, 9) << "  # [ Hz ]\n";
  return o.str();
}

std::string export_vins_fusion(const sc::noise::AllanResult &a, const ExportOptions &opt) {
  const NoiseTerms n = allan_noise_terms(a, opt, "VINS-Fusion");
  if (!(opt.g_mps2 > 9.7 && opt.g_mps2 < 9.9))
    throw Error("VINS-Fusion's g_norm: local gravity " + text::g(opt.g_mps2, 9) +
                " m/s^2 is not within 9.7..9.9 (give --g)");
  std::ostringstream o;
  o << "%YAML:1.0\n"
    << noise_header("VINS-Fusion", "a fragment of its configuration", a, n, opt)
    << "# VINS-Fusion reads these keys at the top level of its configuration "
       "(vins_estimator/src/estimator/parameters.cpp,\n"
    << "# readParameters: imu, then imu_topic, acc_n, acc_w, gyr_n, gyr_w, g_norm when imu is "
       "1); merge them into your\n"
    << "# configuration file, which also holds the cameras. g_norm: " << opt.g_from << ".\n"
    << "imu: 1\n"
    << "imu_topic: \"" << opt.kalibr_topic << "\"\n"
    << "acc_n: " << text::g(n.acc_n.value, 9) << "  # [ m / s^2 / sqrt(Hz) ]\n"
    << "gyr_n: " << text::g(n.gyr_n.value, 9) << "  # [ rad / s / sqrt(Hz) ]\n"
    << "acc_w: " << text::g(n.acc_w.value, 9) << "  # [ m / s^3 / sqrt(Hz) ]\n"
    << "gyr_w: " << text::g(n.gyr_w.value, 9) << "  # [ rad / s^2 / sqrt(Hz) ]\n"
    << "g_norm: " << text::g(opt.g_mps2, 9) << "  # [ m / s^2 ]\n";
  return o.str();
}

}  // namespace sc::exporter
