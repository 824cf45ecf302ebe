// strapcal host — simulator internals: the plan resolved into legs with exact attitudes, the
// body's motion inside a leg, and the quaternion helpers they use (not part of sim.hpp).
#pragma once

#include <vector>

#include "sim/sim.hpp"
#include "sim/traits.hpp"

namespace sc::sim::detail {

// Resolved segment: absolute times, start attitude, body-fixed rotation.
struct Leg {
  Segment::Kind kind;
  double t0, t1;
  double q0[4], q1[4];
  double n[3];            // unit axis (body)
  double angle;           // rad
  double f_b[3], w_b[3];  // at rest: specific force and Earth rate in the body frame
  double tremor;          // rest: tremor rms per axis, rad
  // spin: held rate (rad/s) and ramp time (s)
  double spin_rad_s = 0, ramp_s = 0;
};

// The world quantities the body sees: specific force at rest and the Earth rate (ENU).
struct World {
  double f[3];
  double wie[3];
};

// Hamilton product out = a b (w, x, y, z).
void quat_mul(const double a[4], const double b[4], double out[4]);
// The rotation by angle (rad) about the unit axis n.
void quat_axis_angle(const double n[3], double angle, double q[4]);
void quat_normalise(double q[4]);

// The plan's segments as legs, each starting at the attitude the previous one ended in; an
// Error names the first bad segment.
std::vector<Leg> resolve_legs(const Plan &plan, const World &w);

// Specific force f_b and body rate w_b at time t inside leg l (tremor for the rests that have
// one).
void leg_motion_at(const Leg &l, double t, const Tremor &tremor, const World &w, double f_b[3],
                   double w_b[3]);

}  // namespace sc::sim::detail
