// strapcal host — fit engine: the bias measured at each temperature, independently of the fitted
// polynomial, for the report's temperature plots (what the polynomial is drawn against).
#include <map>

#include "fit/engine.hpp"

namespace sc::fit::detail {

namespace {

constexpr double kBinDegc = 1.0;             // chunks within one bin share one measured point
constexpr int kMinIntervalsPerBin = 4;       // the accelerometer bias needs diverse poses...
constexpr double kMinConditionRatio = 0.05;  // ...spanning all three axes (eigenvalue ratio)

struct Bin {
  std::vector<const Chunk *> chunks;
  double t_sum = 0, w_sum = 0;
};

}  // namespace

// |compensated specific force| - g of one chunk, with the fitted model except the bias, which
// is the constant b of the bin.
static double gravity_residual(const Engine &e, const Chunk &ch, const Vector3d &b) {
  const Vector3d S = Vector3d::Ones() + e.acc_s[1] * ch.P[1] + e.acc_s[2] * ch.P[2];
  const Vector3d u = ch.xa - b;
  return S.cwiseProduct(e.Ma * (u - e.acc_k2.cwiseProduct(u.cwiseAbs2()))).norm() - e.g;
}

// The accelerometer bias that makes the bin's poses agree with gravity, the rest of the model
// held at the fit (Gauss-Newton from the fitted polynomial's value). False when the bin's poses
// do not determine all three components.
static bool bin_acc_bias(const Engine &e, const Bin &bin, Vector3d &b) {
  const double h = 1e-6 * std::max(1.0, e.g);
  for (int it = 0; it < 8; ++it) {
    Eigen::Matrix3d JtJ = Eigen::Matrix3d::Zero();
    Vector3d Jtr = Vector3d::Zero();
    for (const Chunk *ch : bin.chunks) {
      const double r = gravity_residual(e, *ch, b);
      Vector3d J;
      for (int k = 0; k < 3; ++k) {
        Vector3d bh = b;
        bh[k] += h;
        J[k] = (gravity_residual(e, *ch, bh) - r) / h;
      }
      JtJ += ch->n * J * J.transpose();
      Jtr += ch->n * J * r;
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(JtJ);
    const Vector3d &ev = es.eigenvalues();
    if (!(ev[2] > 0) || ev[0] < kMinConditionRatio * ev[2]) return false;
    const Vector3d step = JtJ.ldlt().solve(Jtr);
    b -= step;
    if (step.norm() < 1e-9 * std::max(1.0, e.g)) break;
  }
  return b.allFinite();
}

void Engine::temperature_points() {
  // Bins of kBinDegc by chunk temperature (a session without a temperature channel: one bin).
  std::map<long, Bin> bins;
  for (const Chunk &ch : chunks) {
    Bin &bin = bins[std::lround(std::floor(ch.temp / kBinDegc))];
    bin.chunks.push_back(&ch);
    bin.t_sum += ch.n * ch.temp;
    bin.w_sum += ch.n;
  }
  for (const auto &kv : bins) {
    const Bin &bin = kv.second;
    if (!(bin.w_sum > 0)) continue;
    const double T = bin.t_sum / bin.w_sum;
    double P[4] = {1, 0, 0, 0};
    for (const Chunk *ch : bin.chunks)
      for (int q = 1; q < 4; ++q) P[q] += ch->n * ch->P[q] / bin.w_sum;
    // Gyro: the mean rate at rest minus the g-sensitivity, Earth rate included.
    Vector3d wg_sum = Vector3d::Zero();
    double ng_sum = 0;
    for (const Chunk *ch : bin.chunks) {
      wg_sum += ch->ng * (ch->xg - G * ch->a - g2_term(ch->a));
      ng_sum += ch->ng;
    }
    if (ng_sum > 0) {
      const Vector3d w = wg_sum / ng_sum;
      res.gyr_bias_points.push_back({T, {w[0], w[1], w[2]}});
    }
    // Accelerometer: only where the bin holds enough diverse poses.
    std::vector<int> intervals;
    for (const Chunk *ch : bin.chunks)
      if (std::find(intervals.begin(), intervals.end(), ch->interval) == intervals.end())
        intervals.push_back(ch->interval);
    if (static_cast<int>(intervals.size()) < kMinIntervalsPerBin) continue;
    Vector3d b = acc_c[0] + acc_c[1] * P[1] + acc_c[2] * P[2] + acc_c[3] * P[3];
    if (bin_acc_bias(*this, bin, b)) res.acc_bias_points.push_back({T, {b[0], b[1], b[2]}});
  }
}

}  // namespace sc::fit::detail
