// strapcal host — the hand-procedure plans "handheld" and "faces" (sim.hpp; docs/formats.md,
// "Plan JSON", built-in plans).
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "io/constants.hpp"
#include "io/error.hpp"
#include "sim/sim.hpp"

namespace sc::sim {

namespace {

// Uniform deviates on the standard-fixed std::mt19937_64 sequence (53-bit), so a plan does not
// depend on the standard library's distributions.
class Uniform {
 public:
  explicit Uniform(std::uint64_t seed) : eng_(seed) {}
  double operator()() { return static_cast<double>(eng_() >> 11) * 0x1.0p-53; }
  double in(double a, double b) { return a + (b - a) * (*this)(); }

 private:
  std::mt19937_64 eng_;
};

constexpr std::uint64_t kHandStream = 0x68616E64ull;   // "hand"
constexpr std::uint64_t kFacesStream = 0x66616365ull;  // "face"

Segment rest_seg(double d, double tremor_rad) {
  Segment s;
  s.kind = Segment::Kind::Rest;
  s.duration_s = d;
  s.tremor_rms_rad = tremor_rad;
  return s;
}

Segment face_up_seg(const Eigen::Vector3d &u, double d) {
  Segment s;
  s.kind = Segment::Kind::FaceUp;
  s.duration_s = d;
  for (int i = 0; i < 3; ++i) s.up[i] = u[i];
  return s;
}

Segment rotate_seg(const Eigen::Vector3d &axis, double angle_deg, double d) {
  Segment s;
  s.kind = Segment::Kind::Rotate;
  s.duration_s = d;
  for (int i = 0; i < 3; ++i) s.axis[i] = axis[i];
  s.angle_deg = angle_deg;
  return s;
}

// Roll, pitch, yaw (Z-Y-X, deg) of a body->world rotation matrix C = Rz(y) Ry(p) Rx(r).
void rpy_of(const Eigen::Matrix3d &C, double rpy_deg[3]) {
  rpy_deg[0] = std::atan2(C(2, 1), C(2, 2)) / kRadPerDeg;
  rpy_deg[1] = -std::asin(std::clamp(C(2, 0), -1.0, 1.0)) / kRadPerDeg;
  rpy_deg[2] = std::atan2(C(1, 0), C(0, 0)) / kRadPerDeg;
}

Eigen::Matrix3d rot_z(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

// A unit vector tilted from u by an angle uniform in [0, max_deg] towards a random direction.
Eigen::Vector3d tilt(const Eigen::Vector3d &u, double max_deg, Uniform &r) {
  const Eigen::Vector3d a =
      std::fabs(u.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d e1 = u.cross(a).normalized(), e2 = u.cross(e1);
  const double phi = r.in(0, 2 * kPi), th = r.in(0, max_deg) * kRadPerDeg;
  return (std::cos(th) * u + std::sin(th) * (std::cos(phi) * e1 + std::sin(phi) * e2)).normalized();
}

}  // namespace

Plan handheld_plan(const HandheldOptions &o) {
  if (!(o.tremor_rms_mrad >= 0 && o.tremor_rms_mrad <= 100) ||
      !(o.hand_tremor_rms_mrad >= 0 && o.hand_tremor_rms_mrad <= 100))
    throw Error("handheld plan: tremor must be 0..100 mrad");
  Uniform r(o.seed ^ kHandStream);
  Plan p;
  p.name = "handheld";
  p.initial_temp_degc = 25.0;
  // Start: roughly level (+z up within 3 deg), any heading.
  p.initial_rpy_deg[0] = r.in(-3, 3);
  p.initial_rpy_deg[1] = r.in(-3, 3);
  p.initial_rpy_deg[2] = r.in(0, 360);
  const double tremor = 1e-3 * o.tremor_rms_mrad, hand = 1e-3 * o.hand_tremor_rms_mrad;
  if (o.initial_rest) {
    const double total = r.in(2.0, 4.0);
    if (o.start_in_hand) {
      const double in_hand = r.in(0.8, 1.5);
      p.segments.push_back(rest_seg(in_hand, hand));
      p.segments.push_back(rest_seg(total - in_hand, tremor));
    } else {
      p.segments.push_back(rest_seg(total, tremor));
    }
  }
  // Poses: the six faces, the eight corners and six of the twelve edges of the cube.
  std::vector<Eigen::Vector3d> cand;
  for (int i = 0; i < 3; ++i)
    for (int s = -1; s <= 1; s += 2) {
      Eigen::Vector3d v = Eigen::Vector3d::Zero();
      v[i] = s;
      cand.push_back(v);
    }
  for (int x = -1; x <= 1; x += 2)
    for (int y = -1; y <= 1; y += 2)
      for (int z = -1; z <= 1; z += 2) cand.push_back(Eigen::Vector3d(x, y, z).normalized());
  std::vector<Eigen::Vector3d> edges;
  for (int i = 0; i < 3; ++i)
    for (int a = -1; a <= 1; a += 2)
      for (int b = -1; b <= 1; b += 2) {
        Eigen::Vector3d v = Eigen::Vector3d::Zero();
        v[(i + 1) % 3] = a;
        v[(i + 2) % 3] = b;
        edges.push_back(v.normalized());
      }
  for (int k = 0; k < 6; ++k) {  // six edges, drawn without replacement
    const std::size_t j = static_cast<std::size_t>(r() * static_cast<double>(edges.size()));
    cand.push_back(edges[std::min(j, edges.size() - 1)]);
    edges.erase(edges.begin() + static_cast<std::ptrdiff_t>(std::min(j, edges.size() - 1)));
  }
  // Order: from the current up direction, a random remaining pose 30..120 deg away when there is
  // one (a hand turns the sensor by moderate angles), else the nearest.
  Eigen::Vector3d cur = Eigen::Vector3d::UnitZ();
  while (!cand.empty()) {
    std::vector<std::size_t> ok;
    for (std::size_t i = 0; i < cand.size(); ++i) {
      const double a = std::acos(std::clamp(cur.dot(cand[i]), -1.0, 1.0)) / kRadPerDeg;
      if (a >= 30 && a <= 120) ok.push_back(i);
    }
    std::size_t pick = 0;
    if (!ok.empty()) {
      pick = ok[std::min(ok.size() - 1,
                         static_cast<std::size_t>(r() * static_cast<double>(ok.size())))];
    } else {
      for (std::size_t i = 1; i < cand.size(); ++i)
        if (cur.dot(cand[i]) > cur.dot(cand[pick])) pick = i;
    }
    const Eigen::Vector3d up = tilt(cand[pick], kHandPoseTiltDeg, r);
    p.segments.push_back(face_up_seg(up, r.in(1.0, 2.0)));
    p.segments.push_back(rest_seg(r.in(2.0, 6.0), tremor));
    cur = cand[pick];
    cand.erase(cand.begin() + static_cast<std::ptrdiff_t>(pick));
  }
  return p;
}

void faces_box_axes(const FacesOptions &o, double axes_body[3][3]) {
  Uniform r(o.seed ^ kFacesStream);
  const double m = 1e-3 * o.box_misalign_mrad;
  const Eigen::Vector3d rho(r.in(-m, m), r.in(-m, m), r.in(-m, m));
  const Eigen::Matrix3d B = rho.norm() > 0
                                ? Eigen::AngleAxisd(rho.norm(), rho.normalized()).toRotationMatrix()
                                : Eigen::Matrix3d::Identity();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) axes_body[i][j] = B(i, j);
}

Plan faces_plan(const FacesOptions &o) {
  if (!(o.initial_rest_s > 0) || !(o.face_s > 0) || !(o.tip_s > 0) || !(o.turn_s > 0) ||
      !(o.turn_rest_s > 0) || !(o.box_misalign_mrad >= 0 && o.box_misalign_mrad <= 100))
    throw Error("faces plan: durations must be > 0 and the misalignment 0..100 mrad");
  double ax[3][3];
  faces_box_axes(o, ax);
  Eigen::Matrix3d B;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) B(i, j) = ax[i][j];
  Uniform r(o.seed ^ kFacesStream ^ 0x796177ull);  // "yaw"
  Plan p;
  p.name = "faces";
  p.initial_temp_degc = 25.0;
  // Initial attitude: the box's +z face up (C B e_z = e_z), any heading.
  rpy_of(rot_z(r.in(0, 2 * kPi)) * B.transpose(), p.initial_rpy_deg);
  const Eigen::Vector3d bx = B.col(0), by = B.col(1), bz = B.col(2);
  p.segments.push_back(rest_seg(o.initial_rest_s, 0));
  const Eigen::Vector3d faces[6] = {bx, -bx, by, -by, -bz, bz};
  for (const auto &f : faces) {
    p.segments.push_back(face_up_seg(f, o.tip_s));
    p.segments.push_back(rest_seg(o.face_s, 0));
  }
  // Turns about each box axis while it points up: z (already up), then x, then y.
  p.segments.push_back(rotate_seg(bz, 360.0, o.turn_s));
  p.segments.push_back(rest_seg(o.turn_rest_s, 0));
  p.segments.push_back(face_up_seg(bx, o.tip_s));
  p.segments.push_back(rest_seg(o.turn_rest_s, 0));
  p.segments.push_back(rotate_seg(bx, 360.0, o.turn_s));
  p.segments.push_back(rest_seg(o.turn_rest_s, 0));
  p.segments.push_back(face_up_seg(by, o.tip_s));
  p.segments.push_back(rest_seg(o.turn_rest_s, 0));
  p.segments.push_back(rotate_seg(by, 360.0, o.turn_s));
  p.segments.push_back(rest_seg(o.turn_rest_s, 0));
  return p;
}

}  // namespace sc::sim
