// strapcal host — the six-face protocol's front end: faces and turns (faces_protocol.hpp).
#include "io/constants.hpp"
#include "fit/faces_protocol.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "fit/faces.hpp"
#include "fit/motion.hpp"
#include "io/session_csv.hpp"

namespace sc::fit {

using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

namespace faces_detail {

namespace {

constexpr double kTwoPi = 2 * kPi;
constexpr const char *kAxis[3] = {"x", "y", "z"};
constexpr const char *kFaceName[6] = {"+x", "-x", "+y", "-y", "+z", "-z"};

// Coarse accelerometer bias, so that offsets (e.g. offset-binary counts) do not hide the faces:
// the centre of the sphere through the static means (algebraic fit |x|^2 = 2 b.x + c on the
// centred means); when the means do not determine a sphere (too few or all in one plane), the
// midpoint of each axis' extreme means.
Vector3d coarse_bias(const std::vector<Stat> &st) {
  Vector3d mean = Vector3d::Zero(), lo, hi;
  lo.setConstant(std::numeric_limits<double>::infinity());
  hi = -lo;
  for (const auto &x : st) {
    mean += x.ra / static_cast<double>(st.size());
    lo = lo.cwiseMin(x.ra);
    hi = hi.cwiseMax(x.ra);
  }
  Vector3d mid = 0.5 * (lo + hi);
  double scale = 0;
  for (const auto &x : st) scale = std::max(scale, (x.ra - mean).norm());
  if (st.size() < 4 || !(scale > 0)) return mid;
  MatrixXd X(static_cast<int>(st.size()), 4);
  VectorXd y(static_cast<int>(st.size()));
  for (std::size_t j = 0; j < st.size(); ++j) {
    const Vector3d c = (st[j].ra - mean) / scale;
    X.row(static_cast<int>(j)) << 2 * c.x(), 2 * c.y(), 2 * c.z(), 1.0;
    y[static_cast<int>(j)] = c.squaredNorm();
  }
  Eigen::JacobiSVD<MatrixXd> svd(X, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const auto &sv = svd.singularValues();
  if (!(sv[3] > 1e-3 * sv[0])) return mid;
  const VectorXd p = svd.solve(y);
  const Vector3d bc = p.head<3>();
  if (!(p[3] + bc.squaredNorm() > 0)) return mid;
  return mean + scale * bc;
}

}  // namespace

Analysis analyse(const Session &s, const Detection &det) {
  Analysis A;
  for (const auto &iv : det.statics) {
    if (iv.last <= iv.first || iv.last > s.samples.size()) continue;
    Stat st;
    st.first = iv.first;
    st.last = iv.last;
    for (std::size_t i = iv.first; i < iv.last; ++i) {
      const Sample &x = s.samples[i];
      st.ra += Vector3d(x.acc[0], x.acc[1], x.acc[2]);
      st.rg += Vector3d(x.gyr[0], x.gyr[1], x.gyr[2]);
      st.temp += s.has_temp ? x.temp_degc : 25.0;
    }
    st.n = static_cast<double>(iv.last - iv.first);
    st.ra /= st.n;
    st.rg /= st.n;
    st.temp /= st.n;
    A.st.push_back(st);
  }
  if (A.st.size() < 6) {
    A.why = std::to_string(A.st.size()) + " static intervals found, the six faces need at least 6";
    return A;
  }
  A.coarse_bias = coarse_bias(A.st);
  const double cos_tol = std::cos(kFaceToleranceDeg * kPi / 180.0);
  for (auto &st : A.st) {
    const Vector3d d = (st.ra - A.coarse_bias).normalized();
    int k = 0;
    for (int i = 1; i < 3; ++i)
      if (std::fabs(d[i]) > std::fabs(d[k])) k = i;
    if (std::fabs(d[k]) >= cos_tol) {
      st.face = 2 * k + (d[k] < 0 ? 1 : 0);
      ++A.face_count[st.face];
    } else {
      ++A.n_other;
    }
  }
  // Turns: consecutive static intervals on one face, the rate between them integrated with the
  // mean rate of both intervals removed (that removes the bias, G a and the Earth rate at rest).
  const double w_unit = s.gyr_unit == GyrUnit::Lsb ? 0.0 : gyr_unit_to_rad_s(s.gyr_unit);
  std::vector<Turn> cand;
  for (std::size_t i = 0; i + 1 < A.st.size(); ++i) {
    const Stat &p = A.st[i], &q = A.st[i + 1];
    if (p.face < 0 || p.face != q.face) continue;
    const double ang = angle_deg(p.ra - A.coarse_bias, q.ra - A.coarse_bias);
    if (ang > kTurnSameFaceDeg) continue;
    Turn t;
    t.before = static_cast<int>(i);
    t.after = static_cast<int>(i + 1);
    t.a = p.last - 1;
    t.b = q.first;
    const Vector3d lb = (p.n * p.rg + q.n * q.rg) / (p.n + q.n);
    for (std::size_t k = t.a; k < t.b; ++k) {
      const Sample &x0 = s.samples[k], &x1 = s.samples[k + 1];
      const double dt = x1.t_s - x0.t_s;
      const Vector3d g0(x0.gyr[0], x0.gyr[1], x0.gyr[2]), g1(x1.gyr[0], x1.gyr[1], x1.gyr[2]);
      t.v_raw += 0.5 * dt * (g0 + g1 - 2 * lb);
      if (k < det.gyr_saturated.size() && det.gyr_saturated[k]) t.saturated = true;
    }
    t.T = s.samples[t.b].t_s - s.samples[t.a].t_s;
    const Vector3d d = t.v_raw.normalized();
    int k = 0;
    for (int j = 1; j < 3; ++j)
      if (std::fabs(d[j]) > std::fabs(d[k])) k = j;
    if (!(std::fabs(d[k]) >= cos_tol)) continue;
    t.axis = k;
    t.sign = d[k] < 0 ? -1 : 1;
    if (w_unit > 0 && std::fabs(t.v_raw.norm() * w_unit / kTwoPi - 1.0) > kTurnAngleTol) continue;
    cand.push_back(t);
  }
  if (w_unit == 0 && !cand.empty()) {
    // Counts of unknown weight: keep the turns whose angle agrees with the median's.
    std::vector<double> m(cand.size());
    std::transform(cand.begin(), cand.end(), m.begin(),
                   [](const Turn &t) { return t.v_raw.norm(); });
    std::nth_element(m.begin(), m.begin() + static_cast<std::ptrdiff_t>(m.size() / 2), m.end());
    const double med = m[m.size() / 2];
    for (const auto &t : cand)
      if (std::fabs(t.v_raw.norm() / med - 1.0) <= kTurnAngleTol) A.turns.push_back(t);
  } else {
    A.turns = cand;
  }
  // Verdict.
  std::string missing;
  for (int f = 0; f < 6; ++f)
    if (A.face_count[f] == 0) missing += std::string(missing.empty() ? "" : ", ") + kFaceName[f];
  bool axis_turn[3] = {false, false, false};
  int n_sat = 0;
  for (const auto &t : A.turns) {
    if (t.saturated)
      ++n_sat;
    else
      axis_turn[t.axis] = true;
  }
  std::string no_turn;
  for (int k = 0; k < 3; ++k)
    if (!axis_turn[k]) no_turn += std::string(no_turn.empty() ? "" : ", ") + kAxis[k];
  int faces_found = 0;
  for (int f = 0; f < 6; ++f) faces_found += A.face_count[f] > 0 ? 1 : 0;
  std::string why;
  if (!missing.empty())
    why = std::to_string(faces_found) + " of 6 faces found among " + std::to_string(A.st.size()) +
          " static intervals (missing " + missing + " up)";
  if (!no_turn.empty()) {
    if (!why.empty()) why += "; ";
    why += std::to_string(A.turns.size()) + " full turns found, none about " + no_turn;
    if (n_sat > 0) why += " (" + std::to_string(n_sat) + " saturated)";
  }
  A.why = why;
  return A;
}

}  // namespace faces_detail

bool faces_protocol_match(const Session &s, const Detection &det, std::string *why) {
  const faces_detail::Analysis A = faces_detail::analyse(s, det);
  if (why) *why = A.why;
  return A.why.empty();
}

}  // namespace sc::fit
