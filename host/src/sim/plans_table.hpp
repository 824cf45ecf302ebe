// strapcal host — rate-table sessions in the simulator (plans_table.cpp; docs/formats.md,
// "Rate-table sessions"): a single-axis table turning at known rates, the unit remounted on a
// cube fixture so that each body axis points along the table axis in both directions.
//
// Sequence: for each mounting (fixture axis +z, -z, +x, -x, +y, -y along the table axis, up)
// a remount (the unit moved by hand, no mounting declared in the log), a rest, then for each
// rate r of rates_dps a spin at +r, a rest, a spin at -r, a rest. A spin holds its rate for at
// least min_hold_s, rounded up to whole table turns (at least one), plus settle_margin_s,
// between ramps of
// |r| / accel_dps2 (at least 0.5 s).
//
// The table's imperfections, simulated as a real table has them: its true rate is the commanded
// one times (1 + rate_error_ppm 1e-6); the fixture's axes are misaligned from the body axes by a
// fixed rotation (each rotation-vector component uniform in +-mount_misalign_mrad) and every
// remount seats the unit again within +-reseat_mrad per axis; the table axis is off the vertical
// by tilt_mrad (levelling error; 0: levelled). The log (Session::table) carries the COMMANDED
// rate profile and the declared (nominal) axis; the geometry written states the table levelled
// (elevation 90), the latitude of the simulation and the rate accuracy stated_accuracy_ppm.
#pragma once

#include <cstdint>
#include <vector>

#include "sim/sim.hpp"

namespace sc::sim {

struct RateTableOptions {
  std::uint64_t seed = 1;  // fixture misalignment, reseats, initial heading
  std::vector<double> rates_dps = {10, 30, 100, 300};
  double rest_s = 5.0;
  double remount_s = 4.0;
  double min_hold_s = 10.0;
  double settle_margin_s = 1.5;  // added to the hold: the fit trims 0.5 s at both ends
  double accel_dps2 = 100.0;
  double rate_error_ppm = 5.0;
  double stated_accuracy_ppm = 10.0;
  double mount_misalign_mrad = 8.0;
  double reseat_mrad = 0.2;
  double tilt_mrad = 0.0;
  bool state_geometry = true;  // false: the log states nothing of the table's geometry
};

// A rate-table plan and what its log records per segment.
struct RateTablePlan {
  Plan plan;
  struct Log {
    double cmd_rate_dps = 0;             // spins: the commanded held rate (0 for the others)
    double axis_nominal[3] = {0, 0, 0};  // declared mounting (0,0,0 while remounting)
  };
  std::vector<Log> log;   // one per plan segment
  double rate_scale = 1;  // true rate / commanded rate
  bool state_geometry = true;
  double stated_accuracy_ppm = 0;
};

RateTablePlan make_rate_table_plan(const RateTableOptions &o = RateTableOptions{});
// The plan alone (named_plan("rate-table")).
Plan rate_table_plan(const RateTableOptions &o = RateTableOptions{});

// Fills r.session.table (commanded rate profile and declared axis per sample) and
// r.session.table_geom (levelled, latitude lat_deg, accuracy) from the plan's log. r must be the
// simulation of tp.plan.
void add_table_log(SimResult &r, const RateTablePlan &tp, double lat_deg);

// Simulates a rate-table session: simulate() and add_table_log().
SimResult simulate_rate_table(const sc_params_t &truth, const RateTablePlan &tp, const Config &cfg);

}  // namespace sc::sim
