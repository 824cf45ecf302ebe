// strapcal host — the simulator's plan resolved into legs, and the body's motion in a leg
// (legs.hpp; docs/formats.md "Simulator").
#include "sim/legs.hpp"

#include <cmath>
#include <cstring>
#include <string>

#include "io/constants.hpp"
#include "io/error.hpp"
#include "sim/detail.hpp"

namespace sc::sim {

namespace detail {

void quat_mul(const double a[4], const double b[4], double out[4]) {
  const double w = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
  const double x = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
  const double y = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
  const double z = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
  out[0] = w;
  out[1] = x;
  out[2] = y;
  out[3] = z;
}

void quat_axis_angle(const double n[3], double angle, double q[4]) {
  const double s = std::sin(0.5 * angle);
  q[0] = std::cos(0.5 * angle);
  q[1] = n[0] * s;
  q[2] = n[1] * s;
  q[3] = n[2] * s;
}

void quat_normalise(double q[4]) {
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  for (int i = 0; i < 4; ++i) q[i] /= n;
}

}  // namespace detail

using detail::quat_axis_angle;
using detail::quat_mul;

void quat_from_rpy(const double rpy[3], double q[4]) {
  const double ex[3] = {1, 0, 0}, ey[3] = {0, 1, 0}, ez[3] = {0, 0, 1};
  double qx[4], qy[4], qz[4], t[4];
  quat_axis_angle(ex, rpy[0], qx);
  quat_axis_angle(ey, rpy[1], qy);
  quat_axis_angle(ez, rpy[2], qz);
  quat_mul(qz, qy, t);
  quat_mul(t, qx, q);
}

void quat_rotate(const double q[4], const double v[3], double out[3]) {
  // v' = v + 2 w (u x v) + 2 u x (u x v), u = (x, y, z)
  const double ux = q[1], uy = q[2], uz = q[3], w = q[0];
  const double cx = uy * v[2] - uz * v[1], cy = uz * v[0] - ux * v[2], cz = ux * v[1] - uy * v[0];
  const double dx = uy * cz - uz * cy, dy = uz * cx - ux * cz, dz = ux * cy - uy * cx;
  out[0] = v[0] + 2.0 * (w * cx + dx);
  out[1] = v[1] + 2.0 * (w * cy + dy);
  out[2] = v[2] + 2.0 * (w * cz + dz);
}

void quat_rotate_inv(const double q[4], const double v[3], double out[3]) {
  const double c[4] = {q[0], -q[1], -q[2], -q[3]};
  quat_rotate(c, v, out);
}

namespace detail {
namespace {

std::string segment_error(std::size_t i, const char *what) {
  return "simulate: segment " + std::to_string(i) + what;
}

// A spin about a world-fixed axis a_w is the body-fixed axis n = C0^T a_w: turning about n keeps
// C n = a_w, so the body-axis machinery is exact for a table's turn.
void spin_leg(const Segment &s, std::size_t i, const double q[4], Leg &l) {
  double aw[3];
  if (!normalise3(s.axis, aw)) throw Error(segment_error(i, ": zero table axis"));
  if (!(s.ramp_s >= 0 && s.ramp_s <= 0.5 * s.duration_s) || !std::isfinite(s.rate_dps))
    throw Error(segment_error(i, ": a spin needs a finite rate and 0 <= ramp_s <= duration / 2"));
  quat_rotate_inv(q, aw, l.n);
  l.spin_rad_s = s.rate_dps * kRadPerDeg;
  l.ramp_s = s.ramp_s;
  l.angle = l.spin_rad_s * (s.duration_s - s.ramp_s);
}

// Shortest arc in the body frame taking the target u to the current up direction z_b: axis
// u x z_b, angle between them. Then C' = C R(axis, angle) has C' u = up.
void face_up_leg(const Segment &s, std::size_t i, const double q[4], Leg &l) {
  double u[3], zb[3];
  const double ez[3] = {0, 0, 1};
  if (!normalise3(s.up, u)) throw Error(segment_error(i, ": zero up vector"));
  quat_rotate_inv(q, ez, zb);
  const double c[3] = {u[1] * zb[2] - u[2] * zb[1], u[2] * zb[0] - u[0] * zb[2],
                       u[0] * zb[1] - u[1] * zb[0]};
  const double sn = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
  const double cs = u[0] * zb[0] + u[1] * zb[1] + u[2] * zb[2];
  l.angle = std::atan2(sn, cs);
  if (sn > 1e-9) {
    for (int k = 0; k < 3; ++k) l.n[k] = c[k] / sn;
  } else if (cs < 0) {
    // Antiparallel: any axis perpendicular to u; take the body axis least aligned with u.
    int k = 0;
    for (int a = 1; a < 3; ++a)
      if (std::fabs(u[a]) < std::fabs(u[k])) k = a;
    double e[3] = {0, 0, 0};
    e[k] = 1;
    const double p[3] = {u[1] * e[2] - u[2] * e[1], u[2] * e[0] - u[0] * e[2],
                         u[0] * e[1] - u[1] * e[0]};
    normalise3(p, l.n);
    l.angle = kPi;
  } else {
    l.angle = 0;
  }
}

// The body at q (specific force and Earth rate in the body frame).
void body_at(const double q[4], const World &w, double f_b[3], double w_b[3]) {
  quat_rotate_inv(q, w.f, f_b);
  quat_rotate_inv(q, w.wie, w_b);
}

}  // namespace

std::vector<Leg> resolve_legs(const Plan &plan, const World &w) {
  std::vector<Leg> legs;
  double q[4];
  const double rpy[3] = {plan.initial_rpy_deg[0] * kRadPerDeg, plan.initial_rpy_deg[1] * kRadPerDeg,
                         plan.initial_rpy_deg[2] * kRadPerDeg};
  quat_from_rpy(rpy, q);
  double t = 0;
  for (std::size_t i = 0; i < plan.segments.size(); ++i) {
    const Segment &s = plan.segments[i];
    if (!(s.duration_s > 0) || !std::isfinite(s.duration_s))
      throw Error(segment_error(i, " has a non-positive duration"));
    Leg l;
    l.kind = s.kind;
    l.t0 = t;
    l.t1 = t + s.duration_s;
    std::memcpy(l.q0, q, sizeof q);
    l.n[0] = 1;
    l.n[1] = l.n[2] = 0;
    l.angle = 0;
    l.tremor = s.kind == Segment::Kind::Rest ? s.tremor_rms_rad : 0.0;
    if (!(l.tremor >= 0) || !std::isfinite(l.tremor))
      throw Error(segment_error(i, ": tremor must be >= 0"));
    if (s.kind == Segment::Kind::Rotate) {
      if (!normalise3(s.axis, l.n)) throw Error(segment_error(i, ": zero axis"));
      l.angle = s.angle_deg * kRadPerDeg;
    } else if (s.kind == Segment::Kind::Spin) {
      spin_leg(s, i, q, l);
    } else if (s.kind == Segment::Kind::FaceUp) {
      face_up_leg(s, i, q, l);
    }
    double dq[4];
    quat_axis_angle(l.n, l.angle, dq);
    quat_mul(l.q0, dq, l.q1);
    quat_normalise(l.q1);
    std::memcpy(q, l.q1, sizeof q);
    body_at(l.q0, w, l.f_b, l.w_b);
    legs.push_back(l);
    t = l.t1;
  }
  return legs;
}

void leg_motion_at(const Leg &l, double t, const Tremor &tremor, const World &w, double f_b[3],
                   double w_b[3]) {
  if (l.kind == Segment::Kind::Rest && l.tremor > 0) {
    double th[3], dth[3], dq[4], q[4], jr[3];
    tremor.at(t, l.t0, l.t1, l.tremor, th, dth);
    const double a = std::sqrt(th[0] * th[0] + th[1] * th[1] + th[2] * th[2]);
    double n[3] = {1, 0, 0};
    if (a > 0)
      for (int i = 0; i < 3; ++i) n[i] = th[i] / a;
    quat_axis_angle(n, a, dq);
    quat_mul(l.q0, dq, q);
    body_at(q, w, f_b, w_b);
    right_jacobian_times(th, dth, jr);
    for (int i = 0; i < 3; ++i) w_b[i] += jr[i];
  } else if (l.kind == Segment::Kind::Spin) {
    double phi, rate_rad_s, dq[4], q[4];
    spin_profile(l.spin_rad_s, l.ramp_s, l.t1 - l.t0, t - l.t0, phi, rate_rad_s);
    quat_axis_angle(l.n, phi, dq);
    quat_mul(l.q0, dq, q);
    body_at(q, w, f_b, w_b);
    for (int i = 0; i < 3; ++i) w_b[i] += l.n[i] * rate_rad_s;
  } else if (l.kind == Segment::Kind::Rest || l.angle == 0) {
    std::memcpy(f_b, l.f_b, 3 * sizeof(double));
    std::memcpy(w_b, l.w_b, 3 * sizeof(double));
  } else {
    // Rest-to-rest profile: phi(x) = angle (x - sin(2 pi x) / (2 pi)), x = (t - t0) / D;
    // rate = angle / D (1 - cos(2 pi x)): zero rate and zero angular acceleration at both ends.
    const double D = l.t1 - l.t0;
    const double x = (t - l.t0) / D;
    const double phi = l.angle * (x - std::sin(2 * kPi * x) / (2 * kPi));
    const double rate_rad_s = l.angle / D * (1.0 - std::cos(2 * kPi * x));
    double dq[4], q[4];
    quat_axis_angle(l.n, phi, dq);
    quat_mul(l.q0, dq, q);
    body_at(q, w, f_b, w_b);
    for (int i = 0; i < 3; ++i) w_b[i] += l.n[i] * rate_rad_s;
  }
}

}  // namespace detail
}  // namespace sc::sim
