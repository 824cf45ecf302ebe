// strapcal host — the simulator's motion plans: the built-in ones and the plan JSON
// (strapcal-plan/1, docs/formats.md "Simulator").
#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "io/error.hpp"
#include "io/files.hpp"
#include "io/params_json.hpp"
#include "sim/detail.hpp"
#include "sim/plans_table.hpp"
#include "sim/sim.hpp"

namespace sc::sim {

using nlohmann::json;

// ---- plans --------------------------------------------------------------------------------------

double Plan::duration_s() const {
  double t = 0;
  for (const Segment &s : segments) t += s.duration_s;
  return t;
}

namespace {

using detail::normalise3;

Segment rest(double d, double temp_end = std::numeric_limits<double>::quiet_NaN()) {
  Segment s;
  s.kind = Segment::Kind::Rest;
  s.duration_s = d;
  s.temp_end_degc = temp_end;
  return s;
}

Segment face_up(double x, double y, double z, double d) {
  Segment s;
  s.kind = Segment::Kind::FaceUp;
  s.duration_s = d;
  s.up[0] = x;
  s.up[1] = y;
  s.up[2] = z;
  return s;
}

// The pose sequence of the hand procedure, from +z up: faces and corners alternate (54.7 deg
// steps), then edges (35-90 deg steps). 18 distinct up-directions, every rotation <= 90 deg,
// rotation axes in all directions. Ends with the (0, 1, 1) edge up, 35 deg from the first pose.
void append_poses(std::vector<Segment> &seg, double temp) {
  static const double kUp[18][3] = {{1, 1, 1},  {1, 0, 0},    {1, -1, 1},  {0, -1, 0},  {1, -1, -1},
                                    {0, 0, -1}, {-1, -1, -1}, {-1, 0, 0},  {-1, 1, -1}, {0, 1, 0},
                                    {-1, 1, 1}, {0, 0, 1},    {-1, -1, 1}, {0, -1, -1}, {1, 0, -1},
                                    {1, 1, -1}, {1, 1, 0},    {0, 1, 1}};
  static const double kRest[3] = {2.5, 3.0, 3.5};
  for (int i = 0; i < 18; ++i) {
    seg.push_back(face_up(kUp[i][0], kUp[i][1], kUp[i][2], 1.5));
    seg.push_back(rest(kRest[i % 3], temp));
  }
}

}  // namespace

Plan default_plan() {
  Plan p;
  p.name = "default";
  p.initial_temp_degc = 25.0;
  p.segments.push_back(rest(50.0, 25.0));
  append_poses(p.segments, 25.0);
  return p;
}

Plan thermal_plan(const std::vector<double> &plateaus, double ramp_degc_per_min, double soak_s) {
  if (plateaus.empty()) throw Error("thermal plan: no temperature plateaus");
  if (!(ramp_degc_per_min > 0) || !(soak_s >= 0)) throw Error("thermal plan: bad ramp or soak");
  Plan p;
  p.name = "thermal";
  p.initial_temp_degc = plateaus.front();
  for (std::size_t i = 0; i < plateaus.size(); ++i) {
    const double T = plateaus[i];
    if (i > 0) {
      const double ramp_s = std::fabs(T - plateaus[i - 1]) / ramp_degc_per_min * 60.0;
      if (ramp_s > 0) p.segments.push_back(rest(ramp_s, T));
    }
    p.segments.push_back(rest(i == 0 ? std::max(soak_s, 50.0) : std::max(soak_s, 1.0), T));
    append_poses(p.segments, T);
  }
  return p;
}

Plan static_plan(double duration_s) {
  if (!(duration_s > 0)) throw Error("static plan: duration must be > 0");
  Plan p;
  p.name = "static";
  p.segments.push_back(rest(duration_s, 25.0));
  return p;
}

Plan named_plan(const std::string &name) {
  if (name == "default") return default_plan();
  if (name == "thermal") return thermal_plan();
  if (name == "static") return static_plan();
  if (name == "handheld") return handheld_plan();
  if (name == "faces") return faces_plan();
  if (name == "rate-table") return rate_table_plan();
  if (name.rfind("ramp-", 0) == 0) {
    RampOptions o;
    o.kind = name.substr(5);
    return ramp_plan(o);
  }
  throw Error("unknown plan \"" + name +
              "\" (default, thermal, static, handheld, faces, ramp-heating, ramp-cooling, "
              "ramp-soak, ramp-uneven, ramp-cycle, rate-table, or a JSON file)");
}

namespace {

double jnum(const json &j, const std::string &where) {
  if (!j.is_number()) throw Error(where + ": expected a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) throw Error(where + ": not finite");
  return v;
}
void jvec3(const json &j, double out[3], const std::string &where) {
  if (!j.is_array() || j.size() != 3) throw Error(where + ": expected an array of 3 numbers");
  for (std::size_t i = 0; i < 3; ++i) out[i] = jnum(j[i], where + "[" + std::to_string(i) + "]");
}
void only(const json &j, const std::set<std::string> &keys, const std::string &where) {
  for (auto it = j.begin(); it != j.end(); ++it)
    if (!keys.count(it.key())) throw Error(where + ": unknown key \"" + it.key() + "\"");
}

}  // namespace

Plan plan_from_json(const json &j, const std::string &where) {
  if (!j.is_object()) throw Error(where + ": expected a JSON object");
  only(j,
       {"schema", "name", "initial_rpy_deg", "initial_temp_degc", "self_heat_degc",
        "self_heat_tau_s", "segments"},
       where);
  if (!j.contains("schema") || j["schema"] != "strapcal-plan/1")
    throw Error(where + ": \"schema\" must be \"strapcal-plan/1\"");
  Plan p;
  if (j.contains("name")) {
    if (!j["name"].is_string()) throw Error(where + ".name: expected a string");
    p.name = j["name"].get<std::string>();
  }
  if (j.contains("initial_rpy_deg"))
    jvec3(j["initial_rpy_deg"], p.initial_rpy_deg, where + ".initial_rpy_deg");
  if (j.contains("initial_temp_degc"))
    p.initial_temp_degc = jnum(j["initial_temp_degc"], where + ".initial_temp_degc");
  if (j.contains("self_heat_degc"))
    p.self_heat_degc = jnum(j["self_heat_degc"], where + ".self_heat_degc");
  if (j.contains("self_heat_tau_s")) {
    p.self_heat_tau_s = jnum(j["self_heat_tau_s"], where + ".self_heat_tau_s");
    if (!(p.self_heat_tau_s > 0)) throw Error(where + ".self_heat_tau_s: must be > 0");
  }
  if (!j.contains("segments") || !j["segments"].is_array() || j["segments"].empty())
    throw Error(where + ": \"segments\" must be a non-empty array");
  const json &segs = j["segments"];
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const std::string w = where + ".segments[" + std::to_string(i) + "]";
    const json &s = segs[i];
    if (!s.is_object()) throw Error(w + ": expected an object");
    only(s,
         {"rest_s", "rotate", "face_up", "spin", "duration_s", "temp_end_degc", "tremor_rms_mrad"},
         w);
    const int kinds = int(s.contains("rest_s")) + int(s.contains("rotate")) +
                      int(s.contains("face_up")) + int(s.contains("spin"));
    if (kinds != 1)
      throw Error(w + ": needs exactly one of \"rest_s\", \"rotate\", \"face_up\", \"spin\"");
    Segment seg;
    if (s.contains("rest_s")) {
      if (s.contains("duration_s")) throw Error(w + ": a rest takes its duration from \"rest_s\"");
      seg.kind = Segment::Kind::Rest;
      seg.duration_s = jnum(s["rest_s"], w + ".rest_s");
    } else {
      if (!s.contains("duration_s")) throw Error(w + ": missing \"duration_s\"");
      seg.duration_s = jnum(s["duration_s"], w + ".duration_s");
      if (s.contains("rotate")) {
        seg.kind = Segment::Kind::Rotate;
        const json &r = s["rotate"];
        if (!r.is_object()) throw Error(w + ".rotate: expected an object");
        only(r, {"axis", "angle_deg"}, w + ".rotate");
        if (!r.contains("axis") || !r.contains("angle_deg"))
          throw Error(w + ".rotate: needs \"axis\" and \"angle_deg\"");
        jvec3(r["axis"], seg.axis, w + ".rotate.axis");
        seg.angle_deg = jnum(r["angle_deg"], w + ".rotate.angle_deg");
        double n[3];
        if (!normalise3(seg.axis, n)) throw Error(w + ".rotate.axis: zero axis");
      } else if (s.contains("spin")) {
        seg.kind = Segment::Kind::Spin;
        const json &r = s["spin"];
        if (!r.is_object()) throw Error(w + ".spin: expected an object");
        only(r, {"axis_world", "rate_dps", "ramp_s"}, w + ".spin");
        if (!r.contains("axis_world") || !r.contains("rate_dps"))
          throw Error(w + ".spin: needs \"axis_world\" and \"rate_dps\"");
        jvec3(r["axis_world"], seg.axis, w + ".spin.axis_world");
        seg.rate_dps = jnum(r["rate_dps"], w + ".spin.rate_dps");
        if (r.contains("ramp_s")) seg.ramp_s = jnum(r["ramp_s"], w + ".spin.ramp_s");
        double n[3];
        if (!normalise3(seg.axis, n)) throw Error(w + ".spin.axis_world: zero axis");
        if (!(seg.ramp_s >= 0) || seg.ramp_s > 0.5 * seg.duration_s)
          throw Error(w + ".spin.ramp_s: must be 0..duration_s / 2");
      } else {
        seg.kind = Segment::Kind::FaceUp;
        jvec3(s["face_up"], seg.up, w + ".face_up");
        double n[3];
        if (!normalise3(seg.up, n)) throw Error(w + ".face_up: zero vector");
      }
    }
    if (!(seg.duration_s > 0)) throw Error(w + ": duration must be > 0");
    if (s.contains("temp_end_degc"))
      seg.temp_end_degc = jnum(s["temp_end_degc"], w + ".temp_end_degc");
    if (s.contains("tremor_rms_mrad")) {
      if (seg.kind != Segment::Kind::Rest) throw Error(w + ": only a rest can have a tremor");
      seg.tremor_rms_rad = 1e-3 * jnum(s["tremor_rms_mrad"], w + ".tremor_rms_mrad");
      if (!(seg.tremor_rms_rad >= 0) || seg.tremor_rms_rad > 0.1)
        throw Error(w + ".tremor_rms_mrad: must be 0..100");
    }
    p.segments.push_back(seg);
  }
  return p;
}

json plan_to_json(const Plan &p) {
  json j;
  j["schema"] = "strapcal-plan/1";
  j["name"] = p.name;
  j["initial_rpy_deg"] = {p.initial_rpy_deg[0], p.initial_rpy_deg[1], p.initial_rpy_deg[2]};
  j["initial_temp_degc"] = p.initial_temp_degc;
  j["self_heat_degc"] = p.self_heat_degc;
  j["self_heat_tau_s"] = p.self_heat_tau_s;
  json segs = json::array();
  for (const Segment &s : p.segments) {
    json o;
    switch (s.kind) {
      case Segment::Kind::Rest: o["rest_s"] = s.duration_s; break;
      case Segment::Kind::Rotate:
        o["rotate"] = {{"axis", {s.axis[0], s.axis[1], s.axis[2]}}, {"angle_deg", s.angle_deg}};
        o["duration_s"] = s.duration_s;
        break;
      case Segment::Kind::FaceUp:
        o["face_up"] = {s.up[0], s.up[1], s.up[2]};
        o["duration_s"] = s.duration_s;
        break;
      case Segment::Kind::Spin:
        o["spin"] = {{"axis_world", {s.axis[0], s.axis[1], s.axis[2]}},
                     {"rate_dps", s.rate_dps},
                     {"ramp_s", s.ramp_s}};
        o["duration_s"] = s.duration_s;
        break;
    }
    if (std::isfinite(s.temp_end_degc)) o["temp_end_degc"] = s.temp_end_degc;
    if (s.tremor_rms_rad > 0) o["tremor_rms_mrad"] = 1e3 * s.tremor_rms_rad;
    segs.push_back(o);
  }
  j["segments"] = segs;
  return j;
}

Plan load_plan_file(const std::string &path) {
  json j;
  try {
    const std::string text = read_file_text(path);
    check_json_depth(text, path);
    j = json::parse(text);
  } catch (const json::parse_error &e) {
    throw Error(path + ": not valid JSON: " + e.what());
  }
  return plan_from_json(j, path);
}

}  // namespace sc::sim
