// strapcal host — the session verdict (verdict.hpp: the information model and its cost).
#include "io/constants.hpp"
#include "fit/verdict.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "fit/inspect.hpp"
#include "io/printf.hpp"

namespace sc::fit {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct RestStat {
  double t_start_s = 0, length_s = 0;
  double n = 0;                                   // samples
  Eigen::Vector3d u = Eigen::Vector3d::Zero();    // unit specific-force direction (bias-removed)
  Eigen::Vector3d gyr = Eigen::Vector3d::Zero();  // mean rate, input units
  double var_u = 0;                               // variance of one component of u's mean
};

struct MotionStat {
  std::size_t from = 0;                             // rest index; the motion ends at rest from+1
  Eigen::Vector3d theta = Eigen::Vector3d::Zero();  // integrated rate, input units * s
  double duration_s = 0;
};

// Inverse and rank of a symmetric information matrix: rank by eigenvalues above 1e-12 of the
// largest; the inverse only when the rank is full.
struct InfoInverse {
  int rank = 0;
  Eigen::MatrixXd cov;
};
InfoInverse invert_info(const Eigen::MatrixXd &f) {
  InfoInverse r;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(f);
  const auto &ev = es.eigenvalues();
  const double top = ev.maxCoeff();
  if (!(top > 0)) return r;
  for (int i = 0; i < ev.size(); ++i) r.rank += ev[i] > 1e-12 * top ? 1 : 0;
  if (r.rank == f.rows())
    r.cov = es.eigenvectors() * ev.cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
  return r;
}

// Accelerometer information, parameters [b0 b1 b2 M00 M10 M11 M20 M21 M22] (gravity units,
// relative).
void add_acc_rest(Eigen::Matrix<double, 9, 9> &f, const Eigen::Vector3d &u, double var) {
  Eigen::Matrix<double, 9, 1> j;
  j << -u[0], -u[1], -u[2], u[0] * u[0], u[1] * u[0], u[1] * u[1], u[2] * u[0], u[2] * u[1],
      u[2] * u[2];
  f += j * j.transpose() / var;
}

Eigen::Matrix3d rotation(const Eigen::Vector3d &rv) {
  const double a = rv.norm();
  if (a < 1e-12) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(a, rv / a).toRotationMatrix();
}

double weight_cost(double w, const std::vector<RestStat> &rs, const std::vector<MotionStat> &ms) {
  double c = 0;
  for (const auto &m : ms)
    c += (rotation(w * m.theta).transpose() * rs[m.from].u - rs[m.from + 1].u).squaredNorm();
  return c;
}

// The gyro count weight that best carries each rest's direction into the next one's: a log grid
// (several turns of 360 deg make the cost periodic in w), refined by golden-section search.
double estimate_gyr_weight(const std::vector<RestStat> &rs, const std::vector<MotionStat> &ms) {
  if (ms.size() < 3) return 0;
  const double lo = std::log(1e-8), hi = std::log(1e-1);
  const int n = 400;
  double best = kInf, best_x = lo;
  for (int i = 0; i <= n; ++i) {
    const double x = lo + (hi - lo) * i / n;
    const double c = weight_cost(std::exp(x), rs, ms);
    if (c < best) best = c, best_x = x;
  }
  const double step = (hi - lo) / n;
  double a = best_x - step, b = best_x + step;
  const double gr = 0.5 * (std::sqrt(5.0) - 1);
  for (int it = 0; it < 40; ++it) {
    const double x1 = b - gr * (b - a), x2 = a + gr * (b - a);
    if (weight_cost(std::exp(x1), rs, ms) < weight_cost(std::exp(x2), rs, ms))
      b = x2;
    else
      a = x1;
  }
  const double w = std::exp(0.5 * (a + b));
  // A weight that does not explain the motions (mean miss over 0.2 rad) is no estimate.
  return weight_cost(w, rs, ms) / static_cast<double>(ms.size()) < 0.04 ? w : 0.0;
}

TermSigma term(const char *name, const char *unit, bool det, double sigma, double target) {
  TermSigma t;
  t.name = name;
  t.unit = unit;
  t.determined = det && std::isfinite(sigma);
  t.sigma = t.determined ? sigma : 0;
  t.target = target;
  t.met = t.determined && (target <= 0 || sigma <= target);
  return t;
}

}  // namespace

std::vector<CubeCell> cube_cells() {
  std::vector<CubeCell> out;
  for (int nz = 1; nz <= 3; ++nz)
    for (int x = -1; x <= 1; ++x)
      for (int y = -1; y <= 1; ++y)
        for (int z = -1; z <= 1; ++z) {
          if ((x != 0) + (y != 0) + (z != 0) != nz) continue;
          CubeCell c;
          c.dir = Eigen::Vector3d(x, y, z).normalized();
          c.kind = nz == 1 ? "face" : nz == 2 ? "edge" : "corner";
          const int v[3] = {x, y, z};
          for (int a = 0; a < 3; ++a)
            if (v[a] != 0) c.name += std::string(v[a] > 0 ? "+" : "-") + "xyz"[a];
          out.push_back(c);
        }
  return out;
}

namespace {

using Info9 = Eigen::Matrix<double, 9, 9>;

// Rests: means, directions, noise of the mean direction.
std::vector<RestStat> rest_stats(const Session &s, const Detection &d) {
  const auto &smp = s.samples;
  const double s_acc = d.ellipsoid.ok ? d.ellipsoid.m.trace() / 3.0 : 0.0;
  std::vector<RestStat> rs;
  for (const Interval &iv : d.statics) {
    if (iv.last <= iv.first || iv.last > smp.size()) continue;
    RestStat r;
    r.n = static_cast<double>(iv.last - iv.first);
    Eigen::Vector3d a = Eigen::Vector3d::Zero();
    for (std::size_t i = iv.first; i < iv.last; ++i) {
      a += Eigen::Vector3d(smp[i].acc[0], smp[i].acc[1], smp[i].acc[2]);
      r.gyr += Eigen::Vector3d(smp[i].gyr[0], smp[i].gyr[1], smp[i].gyr[2]);
    }
    a /= r.n;
    r.gyr /= r.n;
    r.t_start_s = smp[iv.first].t_s;
    r.length_s = smp[iv.last - 1].t_s - smp[iv.first].t_s;
    const double scale = d.ellipsoid.ok ? s_acc : 1.0 / std::max(a.norm(), 1e-30);
    r.u = d.ellipsoid.ok ? d.ellipsoid.direction(a) : a.normalized();
    const double var_acc = (d.acc_var[0] + d.acc_var[1] + d.acc_var[2]) / 3.0;
    r.var_u = scale * scale * var_acc / r.n;
    rs.push_back(r);
  }
  return rs;
}

// Motions: the rate integrated between consecutive rests, about the detector's rest rate.
std::vector<MotionStat> motion_stats(const Session &s, const Detection &d, std::size_t n_rests) {
  const auto &smp = s.samples;
  std::vector<MotionStat> ms;
  for (std::size_t k = 0; k + 1 < d.statics.size() && k + 1 < n_rests; ++k) {
    MotionStat m;
    m.from = k;
    const std::size_t a = d.statics[k].last, b = d.statics[k + 1].first;
    for (std::size_t i = std::max<std::size_t>(a, 1); i < b && i < smp.size(); ++i) {
      const double dt = smp[i].t_s - smp[i - 1].t_s;
      for (int j = 0; j < 3; ++j) m.theta[j] += (smp[i].gyr[j] - d.gyr_rest_rate[j]) * dt;
    }
    m.duration_s = b > a && b < smp.size() ? smp[b].t_s - smp[a].t_s : 0;
    ms.push_back(m);
  }
  return ms;
}

// The gyro count weight: of the unit, given, or estimated from the motions (0: unknown).
double gyro_weight(const Session &s, const VerdictOptions &opt, const std::vector<RestStat> &rs,
                   const std::vector<MotionStat> &ms, Verdict &v) {
  double wg = 0;
  if (s.gyr_unit == GyrUnit::RadS) wg = 1;
  if (s.gyr_unit == GyrUnit::Dps) wg = kPi / 180;
  if (s.gyr_unit == GyrUnit::Lsb) {
    wg = opt.gyr_lsb_rad_s;
    if (!(wg > 0)) {
      wg = estimate_gyr_weight(rs, ms);
      v.gyr_weight_estimated = wg > 0;
    }
  }
  return wg;
}

// Accelerometer terms; returns their information.
Info9 acc_terms(const std::vector<RestStat> &rs, const VerdictOptions &opt, Verdict &v) {
  const VerdictTargets &tg = opt.target;
  Info9 fa = Info9::Zero();
  for (const auto &r : rs) add_acc_rest(fa, r.u, r.var_u);
  const InfoInverse ia = invert_info(fa);
  v.acc_determined = ia.rank == 9 && v.n_poses >= kMinOrientations;
  double sb = kInf, ss = kInf, sn = kInf;
  if (v.acc_determined) {
    const auto &c = ia.cov;
    sb = opt.g_mps2 * std::sqrt(std::max({c(0, 0), c(1, 1), c(2, 2)}));
    ss = 1e6 * std::sqrt(std::max({c(3, 3), c(5, 5), c(8, 8)}));
    sn = 1e6 * std::sqrt(std::max({c(4, 4), c(6, 6), c(7, 7)}));
  }
  v.terms.push_back(term("acc bias", "m/s^2", v.acc_determined, sb, tg.acc_bias_mps2));
  v.terms.push_back(term("acc scale", "ppm", v.acc_determined, ss, tg.acc_matrix_ppm));
  v.terms.push_back(term("acc non-orthogonality", "ppm", v.acc_determined, sn, tg.acc_matrix_ppm));
  return fa;
}

// Gyro static: bias and G, per axis.
void gyro_static_terms(const std::vector<RestStat> &rs, const Detection &d,
                       const VerdictOptions &opt, double wg, Verdict &v) {
  double sgb = 0, sg = 0;
  bool g_ok = rs.size() >= 4;
  for (int i = 0; i < 3 && g_ok; ++i) {
    Eigen::Matrix4d f = Eigen::Matrix4d::Zero();
    for (const auto &r : rs) {
      Eigen::Vector4d j;
      j << 1, opt.g_mps2 * r.u;
      f += j * j.transpose() * r.n / std::max(d.gyr_var[i], 1e-30);
    }
    const InfoInverse ig = invert_info(f);
    if (ig.rank < 4) {
      g_ok = false;
      break;
    }
    sgb = std::max(sgb, std::sqrt(ig.cov(0, 0)));
    for (int j = 1; j < 4; ++j) sg = std::max(sg, std::sqrt(ig.cov(j, j)));
  }
  v.gsens_determined = g_ok;
  const bool have_w = wg > 0;
  v.terms.push_back(term("gyro bias", have_w ? "rad/s" : "lsb", g_ok, have_w ? sgb * wg : sgb, 0));
  v.terms.push_back(term("g-sensitivity", have_w ? "deg/s/g" : "lsb/(m/s^2)", g_ok,
                         have_w ? sg * wg * 180 / kPi * opt.g_mps2 : sg,
                         have_w ? opt.target.gsens_dps_per_g : 0));
}

// Gyro motions: M_g (9 terms, relative), parameters row-major dM_ij.
void gyro_motion_terms(const std::vector<RestStat> &rs, const std::vector<MotionStat> &ms,
                       const Detection &d, const VerdictTargets &tg, double wg, Verdict &v) {
  double sgs = kInf, sgm = kInf;
  if (wg > 0 && !ms.empty()) {
    Info9 fm = Info9::Zero();
    const double var_g = (d.gyr_var[0] + d.gyr_var[1] + d.gyr_var[2]) / 3.0;
    for (const auto &m : ms) {
      const Eigen::Vector3d th = wg * m.theta;
      const Eigen::Vector3d &u = rs[m.from + 1].u;
      const double var = rs[m.from].var_u + rs[m.from + 1].var_u +
                         wg * wg * var_g * d.dt_s * std::max(m.duration_s, d.dt_s);
      const Eigen::Vector3d a0 =
          std::fabs(u.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
      const Eigen::Vector3d e1 = u.cross(a0).normalized(), e2 = u.cross(e1);
      for (const Eigen::Vector3d &e : {e1, e2}) {
        const Eigen::Vector3d q = e.cross(u);
        Eigen::Matrix<double, 9, 1> j;
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) j[3 * r + c] = q[r] * th[c];
        fm += j * j.transpose() / var;
      }
    }
    const InfoInverse im = invert_info(fm);
    if (im.rank == 9) {
      v.gyr_determined = true;
      sgs = sgm = 0;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) {
          const double sd = 1e6 * std::sqrt(im.cov(3 * r + c, 3 * r + c));
          double &into = r == c ? sgs : sgm;
          into = std::max(into, sd);
        }
    }
  }
  v.terms.push_back(term("gyro scale", "ppm", v.gyr_determined, sgs, tg.gyr_matrix_ppm));
  v.terms.push_back(term("gyro misalignment", "ppm", v.gyr_determined, sgm, tg.gyr_matrix_ppm));
}

// Cube coverage: rests held at least min_hold_s.
void cube_coverage(const std::vector<RestStat> &rs, const VerdictTargets &tg, Verdict &v) {
  for (auto &c : v.cube) {
    for (const auto &r : rs)
      if (r.length_s >= tg.min_hold_s && r.u.allFinite())
        c.nearest_deg =
            std::min(c.nearest_deg, std::acos(std::clamp(c.dir.dot(r.u), -1.0, 1.0)) * 180 / kPi);
    c.captured = c.nearest_deg <= kCoverDeg;
    v.n_captured += c.captured ? 1 : 0;
  }
}

// Next direction: the uncaptured one whose rest (min_hold_s long) most reduces the largest
// accelerometer sigma relative to its target; a unit prior keeps the information invertible
// before nine poses exist. Ties keep the cube order (faces first).
void next_direction(const std::vector<RestStat> &rs, const Detection &d, const Info9 &fa,
                    const VerdictOptions &opt, Verdict &v) {
  const VerdictTargets &tg = opt.target;
  const double rate = d.dt_s > 0 ? 1.0 / d.dt_s : 100.0;
  const double var_next =
      (rs.empty() ? 1e-6 : rs.front().var_u * rs.front().n) / std::max(1.0, tg.min_hold_s * rate);
  const Info9 base = fa + Info9::Identity();
  const double t_s[9] = {
      tg.acc_bias_mps2 / opt.g_mps2, tg.acc_bias_mps2 / opt.g_mps2, tg.acc_bias_mps2 / opt.g_mps2,
      1e-6 * tg.acc_matrix_ppm,      1e-6 * tg.acc_matrix_ppm,      1e-6 * tg.acc_matrix_ppm,
      1e-6 * tg.acc_matrix_ppm,      1e-6 * tg.acc_matrix_ppm,      1e-6 * tg.acc_matrix_ppm};
  double best = kInf;
  for (std::size_t k = 0; k < v.cube.size(); ++k) {
    if (v.cube[k].captured) continue;
    Info9 f = base;
    add_acc_rest(f, v.cube[k].dir, var_next);
    const Info9 c = f.inverse();
    double worst = 0;
    for (int i = 0; i < 9; ++i) worst = std::max(worst, std::sqrt(c(i, i)) / t_s[i]);
    if (worst < best * (1 - 1e-9)) best = worst, v.next = static_cast<int>(k);
  }
  if (v.next >= 0) {
    const CubeCell &c = v.cube[static_cast<std::size_t>(v.next)];
    v.next_text = (c.kind == "face"   ? "tilt "
                   : c.kind == "edge" ? "edge "
                                      : "corner ") +
                  c.name + " up";
  }
}

// Target: what is missing, whether the target is met, the summary line.
void judge_target(const Detection &d, const VerdictTargets &tg, bool have_w, Verdict &v) {
  auto &m = v.missing;
  if (v.n_poses < tg.min_poses)
    m.push_back("poses: " + std::to_string(v.n_poses) + " of " + std::to_string(tg.min_poses));
  if (!v.acc_determined)
    m.push_back(
        "accelerometer terms not determined (need 9 distinct orientations, not all in "
        "one plane)");
  if (!v.gsens_determined)
    m.push_back("g-sensitivity not determined (rests with each axis up and down)");
  if (!v.gyr_determined)
    m.push_back(have_w ? "gyro scale/misalignment not determined (turn about each axis between "
                         "poses)"
                       : "gyro scale/misalignment: gyro count weight unknown (give --gyr-lsb, or "
                         "more turns between poses)");
  for (const auto &t : v.terms)
    if (t.determined && !t.met)
      m.push_back(t.name + " 1-sigma " + text::printf_line("%.3g", t.sigma) + " " + t.unit +
                  " > target " + text::printf_line("%.3g", t.target));
  if (d.n_saturated > 0)
    m.push_back(std::to_string(d.n_saturated) +
                " gyro samples saturated (turn more slowly; those motions are excluded)");
  v.target_met = m.empty() || (m.size() == 1 && d.n_saturated > 0);
  if (v.target_met) {
    v.summary = "target met: " + std::to_string(v.n_poses) + " poses, acc bias " +
                text::printf_line("%.2g m/s^2", v.terms[0].sigma) + ", acc scale " +
                text::printf_line("%.0f ppm", v.terms[1].sigma) + ", gyro scale " +
                text::printf_line("%.0f ppm", v.terms[5].sigma);
  } else {
    v.summary = "not yet: " + m.front();
    for (std::size_t k = 1; k < m.size(); ++k) v.summary += "; " + m[k];
  }
}

}  // namespace

Verdict session_verdict(const Session &s, const Detection &d, const VerdictOptions &opt) {
  Verdict v;
  v.has_initial_rest = d.has_initial_rest;
  v.initial_rest_s = d.initial_rest_s;
  v.cube = cube_cells();
  const std::vector<RestStat> rs = rest_stats(s, d);
  v.n_rests = rs.size();
  {
    std::vector<Eigen::Vector3d> dirs;
    dirs.reserve(rs.size());
    for (const auto &r : rs) dirs.push_back(r.u);
    v.n_poses = count_distinct_directions(dirs);
  }
  const std::vector<MotionStat> ms = motion_stats(s, d, rs.size());
  v.n_motions = ms.size();
  const double wg = gyro_weight(s, opt, rs, ms, v);
  v.gyr_lsb_rad_s = wg;
  const Info9 fa = acc_terms(rs, opt, v);
  gyro_static_terms(rs, d, opt, wg, v);
  gyro_motion_terms(rs, ms, d, opt.target, wg, v);
  cube_coverage(rs, opt.target, v);
  next_direction(rs, d, fa, opt, v);
  judge_target(d, opt.target, wg > 0, v);
  return v;
}

std::string verdict_text(const Verdict &v) {
  std::string o;
  char b[256];
  std::snprintf(b, sizeof b,
                "verdict: %zu rests, %zu poses, %zu motions, %zu of 26 cube directions captured\n",
                v.n_rests, v.n_poses, v.n_motions, v.n_captured);
  o += b;
  for (const auto &t : v.terms) {
    if (t.determined)
      std::snprintf(b, sizeof b, "  %-22s determined, predicted 1-sigma %.3g %s%s%s\n",
                    t.name.c_str(), t.sigma, t.unit.c_str(),
                    t.target > 0 ? (t.met ? " (target met: <= " : " (over the target ") : "",
                    t.target > 0 ? (text::printf_line("%.3g", t.target) + ")").c_str() : "");
    else
      std::snprintf(b, sizeof b, "  %-22s not determined\n", t.name.c_str());
    o += b;
  }
  if (v.gyr_weight_estimated) {
    std::snprintf(b, sizeof b, "  gyro count weight estimated from the motions: %.4g rad/s\n",
                  v.gyr_lsb_rad_s);
    o += b;
  }
  if (!v.next_text.empty()) o += "  next direction: " + v.next_text + "\n";
  o += std::string("  target: ") + (v.target_met ? "met" : "not met") + "\n";
  for (const auto &m : v.missing) o += "    missing: " + m + "\n";
  return o;
}

}  // namespace sc::fit
