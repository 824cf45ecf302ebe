// strapcal host — rate-table plans and their log (plans_table.hpp; docs/formats.md,
// "Rate-table sessions").
#include "io/constants.hpp"
#include "sim/plans_table.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>

#include "io/error.hpp"
#include "sim/detail.hpp"

namespace sc::sim {

namespace {

constexpr std::uint64_t kTableStream = 0x7461626Cull;  // "tabl"

class Uniform {
 public:
  explicit Uniform(std::uint64_t seed) : eng_(seed ^ kTableStream) {}
  double operator()() { return static_cast<double>(eng_() >> 11) * 0x1.0p-53; }
  double in(double a, double b) { return a + (b - a) * (*this)(); }

 private:
  std::mt19937_64 eng_;
};

Eigen::Matrix3d exp_so3(const Eigen::Vector3d &r) {
  const double a = r.norm();
  if (a < 1e-15) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(a, r / a).toRotationMatrix();
}

}  // namespace

RateTablePlan make_rate_table_plan(const RateTableOptions &o) {
  if (o.rates_dps.empty()) throw Error("rate-table plan: no rates");
  for (double r : o.rates_dps)
    if (!(r > 0) || !std::isfinite(r)) throw Error("rate-table plan: rates must be > 0");
  if (!(o.accel_dps2 > 0) || !(o.rest_s > 0) || !(o.remount_s > 0) || !(o.min_hold_s > 0))
    throw Error("rate-table plan: durations and the acceleration must be > 0");
  Uniform u(o.seed);
  RateTablePlan tp;
  tp.rate_scale = 1.0 + 1e-6 * o.rate_error_ppm;
  tp.state_geometry = o.state_geometry;
  tp.stated_accuracy_ppm = o.stated_accuracy_ppm;
  Plan &p = tp.plan;
  p.name = "rate-table";
  p.initial_rpy_deg[2] = u.in(-180, 180);
  // The fixture (box) -> body rotation: box axis k in body axes is column k.
  Eigen::Vector3d mis;
  for (int i = 0; i < 3; ++i) mis[i] = 1e-3 * u.in(-o.mount_misalign_mrad, o.mount_misalign_mrad);
  const Eigen::Matrix3d box = exp_so3(mis);
  const double tilt = 1e-3 * o.tilt_mrad, az = u.in(0, 2 * kPi);
  const double axis_w[3] = {std::sin(tilt) * std::cos(az), std::sin(tilt) * std::sin(az),
                            std::cos(tilt)};
  auto add = [&](const Segment &s, double cmd, const double ax[3]) {
    p.segments.push_back(s);
    RateTablePlan::Log l;
    l.cmd_rate_dps = cmd;
    for (int i = 0; i < 3; ++i) l.axis_nominal[i] = ax[i];
    tp.log.push_back(l);
  };
  const double none[3] = {0, 0, 0};
  const int order[6][2] = {{2, 1}, {2, -1}, {0, 1}, {0, -1}, {1, 1}, {1, -1}};
  for (const auto &m : order) {
    double nominal[3] = {0, 0, 0};
    nominal[m[0]] = m[1];
    Eigen::Vector3d reseat;
    for (int i = 0; i < 3; ++i) reseat[i] = 1e-3 * u.in(-o.reseat_mrad, o.reseat_mrad);
    const Eigen::Vector3d up = exp_so3(reseat) * (double(m[1]) * box.col(m[0]));
    Segment mount;
    mount.kind = Segment::Kind::FaceUp;
    mount.duration_s = o.remount_s;
    for (int i = 0; i < 3; ++i) mount.up[i] = up[i];
    add(mount, 0, none);
    Segment rest;
    rest.kind = Segment::Kind::Rest;
    rest.duration_s = o.rest_s;
    add(rest, 0, nominal);
    for (double r : o.rates_dps)
      for (double sign : {1.0, -1.0}) {
        const double turn_s = 360.0 / r;
        const double hold =
            std::max(1.0, std::ceil(o.min_hold_s / turn_s)) * turn_s + o.settle_margin_s;
        const double ramp = std::max(0.5, r / o.accel_dps2);
        Segment sp;
        sp.kind = Segment::Kind::Spin;
        for (int i = 0; i < 3; ++i) sp.axis[i] = axis_w[i];
        sp.rate_dps = sign * r * tp.rate_scale;
        sp.ramp_s = ramp;
        sp.duration_s = hold + 2 * ramp;
        add(sp, sign * r, nominal);
        add(rest, 0, nominal);
      }
  }
  return tp;
}

Plan rate_table_plan(const RateTableOptions &o) { return make_rate_table_plan(o).plan; }

void add_table_log(SimResult &r, const RateTablePlan &tp, double lat_deg) {
  if (r.intervals.size() != tp.log.size())
    throw Error("rate-table log: the simulation is not of this plan");
  Session &s = r.session;
  s.table.assign(s.samples.size(), TableSample{});
  for (std::size_t k = 0; k < r.intervals.size(); ++k) {
    const IntervalTruth &it = r.intervals[k];
    const RateTablePlan::Log &l = tp.log[k];
    const Segment &seg = tp.plan.segments[k];
    for (std::size_t i = it.begin; i < it.end && i < s.samples.size(); ++i) {
      TableSample &t = s.table[i];
      for (int a = 0; a < 3; ++a) t.axis[a] = l.axis_nominal[a];
      if (seg.kind == Segment::Kind::Spin) {
        double phi = 0, rate = 0;
        detail::spin_profile(l.cmd_rate_dps, seg.ramp_s, it.t_end_s - it.t_begin_s,
                             s.samples[i].t_s - it.t_begin_s, phi, rate);
        t.rate_dps = rate;
      }
    }
  }
  s.table_geom = TableGeometry{};
  if (tp.state_geometry) {
    s.table_geom.axis_elevation_deg = 90.0;
    s.table_geom.lat_deg = lat_deg;
    s.table_geom.rate_accuracy_ppm = tp.stated_accuracy_ppm;
  }
}

SimResult simulate_rate_table(const sc_params_t &truth, const RateTablePlan &tp,
                              const Config &cfg) {
  SimResult r = simulate(truth, tp.plan, cfg);
  add_table_log(r, tp, cfg.lat_deg);
  return r;
}

}  // namespace sc::sim
