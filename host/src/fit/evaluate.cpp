// strapcal host — evaluation of a calibration on a session (see evaluate.hpp).
#include "fit/evaluate.hpp"

#include <algorithm>
#include <cmath>

#include "fit/motion.hpp"
#include "io/session_csv.hpp"

namespace sc::fit {

sc_params_t params_for_session(const sc_params_t &p, const Session &s) {
  sc_params_t q = p;
  if (s.acc_unit != AccUnit::Lsb) q.acc.lsb_weight = acc_unit_to_mps2(s.acc_unit);
  if (s.gyr_unit != GyrUnit::Lsb) q.gyr.lsb_weight = gyr_unit_to_rad_s(s.gyr_unit);
  return q;
}

namespace {

unsigned comp(const Session &s, const sc_params_t &p, const Sample &x, Eigen::Vector3d &a,
              Eigen::Vector3d &w) {
  const double T = s.has_temp ? x.temp_degc : p.t_ref_degc;
  double aa[3], ww[3];
  const unsigned f = sc_ref_compensate(&p, x.acc, x.gyr, T, aa, ww);
  a = Eigen::Vector3d(aa[0], aa[1], aa[2]);
  w = Eigen::Vector3d(ww[0], ww[1], ww[2]);
  return s.has_temp ? f : 0u;
}

}  // namespace

Evaluation evaluate(const Session &s, const Detection &det, const sc_params_t &p, double g) {
  Evaluation ev;
  const auto &v = s.samples;
  std::vector<Eigen::Vector3d> mean_a;
  for (const auto &iv : det.statics) {
    Eigen::Vector3d sa = Eigen::Vector3d::Zero(), sw = Eigen::Vector3d::Zero(), a, w;
    double st = 0;
    for (std::size_t i = iv.first; i < iv.last; ++i) {
      if (comp(s, p, v[i], a, w) & SC_FLAG_TEMP_CLAMPED) ++ev.temp_clamped;
      sa += a;
      sw += w;
      st += s.has_temp ? v[i].temp_degc : p.t_ref_degc;
    }
    const double n = static_cast<double>(iv.last - iv.first);
    Pose ps;
    ps.first = iv.first;
    ps.last = iv.last;
    ps.t_start_s = v[iv.first].t_s;
    ps.t_end_s = v[iv.last - 1].t_s;
    ps.temp_degc = st / n;
    ps.g_err_after_mps2 = (sa / n).norm() - g;
    ev.poses.push_back(ps);
    ev.rest_rate_rad_s.push_back((sw / n).norm());
    mean_a.push_back(sa / n);
  }
  for (std::size_t k = 0; k + 1 < det.statics.size(); ++k) {
    const std::size_t first = det.statics[k].last - 1, last = det.statics[k + 1].first;
    Quat q;
    Eigen::Vector3d a, w0, w1;
    comp(s, p, v[first], a, w0);
    bool sat = false;
    for (std::size_t i = first; i < last; ++i) {
      if (i + 1 < det.gyr_saturated.size() && det.gyr_saturated[i + 1]) sat = true;
      comp(s, p, v[i + 1], a, w1);
      const Eigen::Vector3d wm = 0.5 * (w0 + w1);
      rk4_step(q, w0.data(), wm.data(), w1.data(), v[i + 1].t_s - v[i].t_s);
      w0 = w1;
    }
    const Eigen::Matrix3d R = quat_to_matrix(q);
    MotionResidual mr;
    mr.from_pose = static_cast<int>(k);
    mr.to_pose = static_cast<int>(k + 1);
    mr.duration_s = v[last].t_s - v[first].t_s;
    mr.used = !sat;
    mr.dir_err_after_deg = angle_deg(R.transpose() * mean_a[k], mean_a[k + 1]);
    ev.motions.push_back(mr);
  }
  double s2 = 0;
  for (const auto &ps : ev.poses) {
    s2 += ps.g_err_after_mps2 * ps.g_err_after_mps2;
    ev.g_max_mps2 = std::max(ev.g_max_mps2, std::abs(ps.g_err_after_mps2));
  }
  ev.g_rms_mps2 = ev.poses.empty() ? 0 : std::sqrt(s2 / static_cast<double>(ev.poses.size()));
  s2 = 0;
  std::size_t nm = 0;
  for (const auto &m : ev.motions) {
    if (!m.used) continue;
    s2 += m.dir_err_after_deg * m.dir_err_after_deg;
    ev.dir_max_deg = std::max(ev.dir_max_deg, m.dir_err_after_deg);
    ++nm;
  }
  ev.dir_rms_deg = nm ? std::sqrt(s2 / static_cast<double>(nm)) : 0;
  s2 = 0;
  for (double r : ev.rest_rate_rad_s) {
    s2 += r * r;
    ev.rest_rate_max_rad_s = std::max(ev.rest_rate_max_rad_s, r);
  }
  ev.rest_rate_rms_rad_s = ev.rest_rate_rad_s.empty()
                               ? 0
                               : std::sqrt(s2 / static_cast<double>(ev.rest_rate_rad_s.size()));
  return ev;
}

}  // namespace sc::fit
