// strapcal host — fit engine: the accelerometer stage (scalar method) (see engine.hpp,
// docs/fit.md).
#include "fit/engine.hpp"
#include "fit/truncation.hpp"

namespace sc::fit::detail {

void Engine::acc_unpack(const AccModel &m, const VectorXd &x, Vector3d c[4], Matrix3d &M,
                        Vector3d sc[3], Vector3d *k2) const {
  if (k2) *k2 = m.k2 ? Vector3d(x.segment<3>(m.k2_col())) : Vector3d::Zero();
  for (int k = 0; k < 4; ++k) c[k] = Vector3d::Zero();
  for (int k = 0; k < 3; ++k) sc[k] = Vector3d::Zero();
  c[0] = x.segment<3>(0);
  M.setZero();
  for (int e = 0; e < 6; ++e) M(kLower[e][0], kLower[e][1]) = x[3 + e];
  for (int k = 1; k <= m.kb; ++k) c[k] = x.segment<3>(9 + 3 * (k - 1));
  for (int k = 1; k <= m.ks; ++k) sc[k] = x.segment<3>(9 + 3 * m.kb + 3 * (k - 1));
}

LsqProblem Engine::acc_problem(const AccModel &m, const std::vector<unsigned char> *keep) const {
  LsqProblem p;
  p.n_res = static_cast<int>(chunks.size());
  p.n_par = m.np();
  p.eval = [this, m, keep](const VectorXd &x, VectorXd &r, MatrixXd *J) {
    Vector3d c[4], sc[3], k2;
    Matrix3d M;
    acc_unpack(m, x, c, M, sc, &k2);
    r.resize(static_cast<int>(chunks.size()));
    if (J) J->setZero(static_cast<int>(chunks.size()), m.np());
    std::vector<double> sigs(chunks.size());
    for (std::size_t k = 0; k < chunks.size(); ++k) {
      const Chunk &ch = chunks[k];
      Vector3d b = c[0];
      for (int q = 1; q <= m.kb; ++q) b += c[q] * ch.P[q];
      const Vector3d u = ch.xa - b;
      const Vector3d nl = u - k2.cwiseProduct(u.cwiseAbs2());  // n = u - K2 .* u.^2
      const Vector3d v = M * nl;
      Vector3d S = Vector3d::Ones();
      for (int q = 1; q <= m.ks; ++q) S += sc[q] * ch.P[q];
      const Vector3d a = S.cwiseProduct(v);
      const double na = a.norm();
      const Vector3d nh = a / na;
      const double sig = std::sqrt(nh.cwiseAbs2().dot(Vector3d::Constant(var_a)) / ch.n);
      const int row = static_cast<int>(k);
      sigs[k] = sig;
      r[row] = (na - g) / sig;
      if (!J) continue;
      const Vector3d ns = nh.cwiseProduct(S);  // d|a|/dv
      const Vector3d dn = M.transpose() * ns;  // d|a|/dn
      // d|a|/db = -(d|a|/dn) .* (1 - 2 K2 .* u)
      const Vector3d du = -dn.cwiseProduct(Vector3d::Ones() - 2.0 * k2.cwiseProduct(u));
      for (int i = 0; i < 3; ++i) (*J)(row, i) = du[i] / sig;
      for (int e = 0; e < 6; ++e) (*J)(row, 3 + e) = ns[kLower[e][0]] * nl[kLower[e][1]] / sig;
      if (m.k2)
        for (int i = 0; i < 3; ++i) (*J)(row, m.k2_col() + i) = -dn[i] * u[i] * u[i] / sig;
      for (int q = 1; q <= m.kb; ++q)
        for (int i = 0; i < 3; ++i) (*J)(row, 9 + 3 * (q - 1) + i) = du[i] * ch.P[q] / sig;
      for (int q = 1; q <= m.ks; ++q)
        for (int i = 0; i < 3; ++i)
          (*J)(row, 9 + 3 * m.kb + 3 * (q - 1) + i) = nh[i] * v[i] * ch.P[q] / sig;
    }
    // Held-out chunks (whole intervals) contribute nothing.
    auto mask = [keep](VectorXd &rr, MatrixXd *JJ) {
      if (!keep) return;
      for (Eigen::Index k = 0; k < rr.size(); ++k)
        if (!(*keep)[static_cast<std::size_t>(k)]) {
          rr[k] = 0;
          if (JJ) JJ->row(k).setZero();
        }
    };
    if (acc_floor2 <= 0) return mask(r, J);
    // Pose-level noise floor f^2 shared by the chunks of one interval: the covariance of the
    // white-whitened residuals of a block is I + f^2 s s^T (s_k = 1/sigma_k); its inverse
    // square root is I - beta u u^T with u = s/|s|, beta = 1 - 1/sqrt(1 + f^2 |s|^2).
    for (const auto &si : ints) {
      const int c0 = si.c_begin, m_ch = si.c_end - si.c_begin;
      VectorXd u(m_ch);
      for (int cc = 0; cc < m_ch; ++cc)
        u[cc] = 1.0 / sigs[static_cast<std::size_t>(c0) + static_cast<std::size_t>(cc)];
      const double s2 = u.squaredNorm();
      u /= std::sqrt(s2);
      const double beta = 1.0 - 1.0 / std::sqrt(1.0 + acc_floor2 * s2);
      r.segment(c0, m_ch) -= beta * u * u.dot(r.segment(c0, m_ch));
      if (J) J->middleRows(c0, m_ch) -= beta * u * (u.transpose() * J->middleRows(c0, m_ch));
    }
    mask(r, J);
  };
  return p;
}

double Engine::acc_floor_estimate(const AccModel &m, const VectorXd &x) {
  const double keep = acc_floor2;
  acc_floor2 = 0;
  VectorXd r;
  acc_problem(m).eval(x, r, nullptr);
  acc_floor2 = keep;
  double se = 0, sv = 0;
  for (const auto &si : ints) {
    double wsum = 0, esum = 0;
    for (int c = si.c_begin; c < si.c_end; ++c) {
      const Chunk &ch = chunks[static_cast<std::size_t>(c)];
      const double sig2 = var_a / ch.n;
      const double e = r[c] * std::sqrt(sig2);
      wsum += 1.0 / sig2;
      esum += e / sig2;
    }
    const double ei = esum / wsum;
    se += ei * ei;
    sv += 1.0 / wsum;
  }
  const double n = static_cast<double>(ints.size());
  if (n <= m.np() + 1) return 0;
  return std::max(0.0, (se * n / (n - m.np()) - sv) / n);
}

VectorXd Engine::acc_x0(const AccModel &m) const {
  VectorXd x = VectorXd::Zero(m.np());
  x[3] = x[5] = x[8] = 1.0;
  return x;
}

std::vector<std::string> Engine::acc_names_for(const AccModel &m) {
  std::vector<std::string> v;
  v.reserve(static_cast<std::size_t>(m.np()));
  for (int i = 0; i < 3; ++i) v.push_back(std::string("acc.bias.") + kAxis[i] + ".c0");
  for (int e = 0; e < 6; ++e)
    v.push_back("acc.m." + std::to_string(kLower[e][0]) + "." + std::to_string(kLower[e][1]));
  for (int q = 1; q <= m.kb; ++q)
    for (int i = 0; i < 3; ++i)
      v.push_back(std::string("acc.bias.") + kAxis[i] + ".c" + std::to_string(q));
  for (int q = 1; q <= m.ks; ++q)
    for (int i = 0; i < 3; ++i)
      v.push_back(std::string("acc.scale_tc.") + kAxis[i] + ".s" + std::to_string(q));
  if (m.k2)
    for (int i = 0; i < 3; ++i) v.push_back(std::string("acc.k2.") + kAxis[i]);
  return v;
}

// Per interval: the weighted mean of |a| - g over its chunks (x: the model's parameters, or
// none for the uncalibrated nominal model a = w r), and the variance of that mean (white
// noise plus the pose floor). Returns sum e_i^2 / var_i over the intervals with fold[i] == f
// (f < 0: all), and their count in *n.
double Engine::acc_heldout(const AccModel *m, const VectorXd *x, const std::vector<int> &fold,
                           int f, int *n) const {
  Vector3d c[4] = {Vector3d::Zero(), Vector3d::Zero(), Vector3d::Zero(), Vector3d::Zero()};
  Vector3d sc[3] = {Vector3d::Zero(), Vector3d::Zero(), Vector3d::Zero()};
  Matrix3d M = Matrix3d::Identity();
  Vector3d k2 = Vector3d::Zero();
  if (m && x) acc_unpack(*m, *x, c, M, sc, &k2);
  double score = 0;
  int cnt = 0;
  for (std::size_t k = 0; k < ints.size(); ++k) {
    if (f >= 0 && fold[k] != f) continue;
    const StaticInt &si = ints[k];
    double wsum = 0, esum = 0;
    for (int ci = si.c_begin; ci < si.c_end; ++ci) {
      const Chunk &ch = chunks[static_cast<std::size_t>(ci)];
      const Vector3d b = c[0] + c[1] * ch.P[1] + c[2] * ch.P[2] + c[3] * ch.P[3];
      const Vector3d S = Vector3d::Ones() + sc[1] * ch.P[1] + sc[2] * ch.P[2];
      const Vector3d u = ch.xa - b;
      const double e = S.cwiseProduct(M * (u - k2.cwiseProduct(u.cwiseAbs2()))).norm() - g;
      const double w = ch.n / var_a;
      wsum += w;
      esum += w * e;
    }
    const double ei = esum / wsum;
    score += ei * ei / (1.0 / wsum + acc_floor2);
    ++cnt;
  }
  if (n) *n = cnt;
  return score;
}

// Folds for held-out validation: the intervals sorted by temperature, dealt round-robin, so
// that every fold holds poses of every temperature.
std::vector<int> Engine::interval_folds(int K) const {
  std::vector<std::size_t> idx(ints.size());
  for (std::size_t k = 0; k < idx.size(); ++k) idx[k] = k;
  std::stable_sort(idx.begin(), idx.end(),
                   [&](std::size_t a, std::size_t b) { return ints[a].temp < ints[b].temp; });
  std::vector<int> fold(ints.size(), 0);
  for (std::size_t r = 0; r < idx.size(); ++r) fold[idx[r]] = static_cast<int>(r % K);
  return fold;
}

// K-fold held-out score of a model (mean normalised squared |a| - g of the held-out poses,
// ~1 for a model that predicts poses it did not see as well as the noise allows). Each fold
// is refitted by Gauss-Newton from the full-data solution.
double Engine::acc_cv(const AccModel &m, const VectorXd &x_full, const std::vector<int> &fold,
                      int K) {
  double score = 0;
  int n = 0;
  std::vector<unsigned char> keep(chunks.size());
  for (int f = 0; f < K; ++f) {
    for (std::size_t c = 0; c < chunks.size(); ++c)
      keep[c] = fold[static_cast<std::size_t>(chunks[c].interval)] != f;
    LsqOptions lo;
    lo.use_nlopt = false;
    lo.max_gn_iter = 2;
    lo.want_cov = false;  // only r.x is used
    const LsqResult r = solve_lsq(acc_problem(m, &keep), x_full, lo);
    int nf = 0;
    score += acc_heldout(&m, &r.x, fold, f, &nf);
    n += nf;
  }
  return n > 0 ? score / n : 0.0;
}

void Engine::stage_misfit(const std::string &what, double chi2_dof) {
  if (opt.temp_order >= 0 && !opt.force) {
    res.warnings.push_back(what + "; installed as asked by --temp-order, its sigmas scaled by " +
                           text::printf_line("sqrt(chi2/dof) = %.3g", std::sqrt(chi2_dof)));
    return;
  }
  if (!opt.force)
    throw Error(sc::ErrorCode::Rejected, s.source + ": " + what + " (--force to write it anyway)");
  res.warnings.push_back(what);
}

// What the poses can support: a temperature term only where the session sees the bias at
// several temperatures, each with diverse poses (temp_support.hpp); sets tsup and temp_cap.
void Engine::acc_temp_support(bool forced) {
  std::vector<double> tt;
  std::vector<Vector3d> dd;
  for (const auto &ch : chunks) {
    tt.push_back(ch.temp);
    dd.push_back(pose_direction(ch.xa));
  }
  tsup = temp_support(tt, dd);
  temp_cap = temp_span ? tsup.max_order : 0;
  if (forced && opt.temp_order > temp_cap && !opt.force)
    throw Error(sc::ErrorCode::NotObservable,
                s.source + ": --temp-order " + std::to_string(opt.temp_order) +
                    " given, but the poses support at most order " + std::to_string(temp_cap) +
                    " (" + tsup.summary +
                    "): a higher order would fit the orientation of the poses, not the sensor; "
                    "record diverse poses at more temperatures, or pass --force");
  if (temp_span && temp_cap < 3 && !forced)
    res.warnings.push_back(
        "the session spans " +
        text::printf_line("%.1f degC", res.session_t_max_degc - res.session_t_min_degc) +
        " but has " + tsup.summary + ": temperature terms limited to order " +
        std::to_string(temp_cap) +
        (temp_cap == 0 ? " (the matrices and biases hold at the session's mean temperature)" : ""));
}

// Pose-level floor from the richest supported candidate (two variance-component iterations):
// a forced lower order must not hide the drift it leaves unmodelled in a large floor.
void Engine::acc_floor_from_richest() {
  acc_floor2 = 0;
  const AccModel mm{temp_cap, std::min(temp_cap, 2), k2_on};
  for (int it = 0; it < 2; ++it) {
    if (chunks.size() <= static_cast<std::size_t>(mm.np())) break;
    LsqOptions lo;
    const LsqResult r = solve_lsq(acc_problem(mm), acc_x0(mm), lo);
    if (!r.full_rank) break;
    acc_floor2 = acc_floor_estimate(mm, r.x);
  }
}

// One candidate model fitted (NLopt, then Gauss-Newton) and scored on held-out rests; not ok
// (with why) when it has more terms than chunks, lacks rank or leaves a temperature term
// undetermined.
Engine::AccCand Engine::acc_fit_candidate(const AccModel &m, const std::vector<int> &fold,
                                          int folds) {
  AccCand c;
  c.m = m;
  if (chunks.size() <= static_cast<std::size_t>(m.np())) {
    c.why = "more parameters than static chunks";
    return c;
  }
  LsqOptions lo;
  lo.use_nlopt = true;
  c.r = solve_lsq(acc_problem(m), acc_x0(m), lo);
  if (!c.r.full_rank) {
    c.why = "rank " + std::to_string(c.r.rank) + " of " + std::to_string(m.np());
    return c;
  }
  // Temperature terms must be determined to better than their plausible range.
  const auto names = acc_names_for(m);
  for (std::size_t k = 9; k < names.size(); ++k) {
    const double sg = std::sqrt(std::max(0.0, c.r.cov(static_cast<int>(k), static_cast<int>(k))));
    if (sg > plausible_range(names[k])) {
      c.why = names[k] + " not determined (1-sigma " + text::printf_line("%.3g", sg) +
              " > plausible " + text::printf_line("%.3g", plausible_range(names[k])) + ")";
      break;
    }
  }
  c.ok = c.why.empty();
  c.cv = ints.size() >= 2 * static_cast<std::size_t>(folds) ? acc_cv(m, c.r.x, fold, folds)
                                                            : c.r.chi2_dof;
  return c;
}

// K2 at the chosen order, only where it pays (acc_k2_pays): bc becomes the model without K2
// when K2 does not improve the held-out prediction or too few rests can show it. Returns the
// stage note of a kept K2's scores.
std::string Engine::acc_decide_k2(AccCand &bc, const std::vector<int> &fold, int folds) {
  std::string k2_note;
  if (bc.m.k2 && ints.size() < 2 * static_cast<std::size_t>(folds)) {
    // Too few rests to score K2 on held-out ones: it is held (terms only where they pay).
    const AccModel m0{bc.m.kb, bc.m.ks, false};
    LsqOptions lo;
    lo.use_nlopt = true;
    const LsqResult r0 = solve_lsq(acc_problem(m0), acc_x0(m0), lo);
    if (r0.full_rank) {
      res.warnings.push_back(
          "accelerometer K2 (second-order nonlinearity): observable but held at 0, " +
          std::to_string(ints.size()) + " rests are too few to show that it improves the " +
          "held-out prediction (at least " + std::to_string(2 * folds) + " needed)");
      bc.m = m0;
      bc.r = r0;
      bc.cv = r0.chi2_dof;
    }
  } else if (bc.m.k2) {
    const K2Verdict kv = acc_k2_pays(bc.m, bc.r.x, fold, folds);
    const std::string scores = text::printf_line("%.3g", kv.cv_with) + " with it, " +
                               text::printf_line("%.3g", kv.cv_without) + " without, over " +
                               std::to_string(kv.folds) + " folds of the rests";
    if (!kv.keep) {
      res.warnings.push_back(
          "accelerometer K2 (second-order nonlinearity): observable but held at 0, it does "
          "not improve the held-out prediction (score " +
          scores + ")");
      bc.m.k2 = false;
      bc.r = kv.without;
      bc.cv = kv.cv_without4;
    } else if (kv.folds > 0) {
      k2_note = "; K2 by held-out score " + scores;
    }
  }
  return k2_note;
}

// Never worse than uncalibrated: the held-out |a| - g score cv of the chosen model against the
// nominal model's.
void Engine::acc_guard_uncalibrated(double cv, const std::vector<int> &fold) {
  int nu = 0;
  const double uncal = acc_heldout(nullptr, nullptr, fold, -1, &nu) / std::max(1, nu);
  validation.acc_heldout_score = cv;
  validation.acc_uncal_score = uncal;
  if (cv > uncal) {
    const std::string what =
        "the calibration predicts held-out poses worse than no "
        "calibration (accelerometer |a|-g score " +
        text::printf_line("%.3g", cv) + " against " + text::printf_line("%.3g", uncal) +
        " without it, over " + std::to_string(ints.size()) +
        " rests that passed the stationarity test; `strapcal inspect` shows them)";
    if (!opt.force)
      throw Error(sc::ErrorCode::Rejected,
                  s.source + ": " + what + "; nothing written (--force to write it)");
    res.warnings.push_back(what);
  }
}

void Engine::fit_acc() {
  progress(0.2, "accelerometer (scalar method)");
  const bool forced = opt.temp_order >= 0;
  if (forced && opt.temp_order > 0 && !temp_span)
    throw Error(
        sc::ErrorCode::NotObservable,
        s.source + ": --temp-order " + std::to_string(opt.temp_order) +
            " needs a session that spans temperature (this one spans " +
            text::printf_line("%.2f degC", res.session_t_max_degc - res.session_t_min_degc) +
            ", at least " + text::printf_line("%.0f degC", kMinTempSpanDegc) + " needed)");
  acc_temp_support(forced);
  const int top = forced ? std::max(opt.temp_order, temp_cap) : temp_cap;
  k2_on = opt.fit_acc_k2 && acc_k2_observable();
  if (!opt.fit_acc_k2)
    res.warnings.push_back(
        "accelerometer K2 (second-order nonlinearity): 3 terms held at 0 by option (--no-k2)");
  // Candidates by increasing number of terms, each temperature order with K2 when it is
  // observable; K2 itself is then decided at the chosen order, like a temperature order only
  // where it improves the held-out prediction (acc_k2_pays; docs/fit.md "Terms only where
  // they pay").
  std::vector<AccModel> cands;
  for (int k = 0; k <= top; ++k) cands.push_back({k, std::min(k, 2), k2_on});
  std::stable_sort(cands.begin(), cands.end(),
                   [](const AccModel &a, const AccModel &b) { return a.np() < b.np(); });
  acc_floor_from_richest();
  constexpr int kFolds = 4;
  const std::vector<int> fold = interval_folds(kFolds);
  std::vector<AccCand> fitted;
  fitted.reserve(cands.size());
  for (const auto &m : cands) fitted.push_back(acc_fit_candidate(m, fold, kFolds));
  // Choice: the lowest supported order whose held-out score is within its sampling spread
  // (sqrt(2/n) relative, a mean of chi-square(1) terms) of the best supported one.
  const double spread = std::sqrt(2.0 / std::max<double>(1.0, static_cast<double>(ints.size())));
  // The same rule among the K2 variants of one order (forced --temp-order).
  const auto pick = [&](int order) {
    double best_cv = std::numeric_limits<double>::infinity();
    for (const auto &c : fitted)
      if (c.ok && (order < 0 ? c.m.kb <= temp_cap : c.m.kb == order))
        best_cv = std::min(best_cv, c.cv);
    for (std::size_t k = 0; k < fitted.size(); ++k) {
      const AccCand &c = fitted[k];
      if (c.ok && (order < 0 ? c.m.kb <= temp_cap : c.m.kb == order) &&
          c.cv <= best_cv * (1 + spread))
        return static_cast<int>(k);
    }
    return -1;
  };
  int chosen = -1;
  const int auto_choice = pick(-1);
  std::string note;
  for (const auto &c : fitted)
    note += (note.empty() ? "" : ", ") + std::to_string(c.m.kb) + (c.m.k2 ? "+K2" : "") + ": " +
            (c.r.x.size() ? text::printf_line("%.3g", c.cv) : std::string("-")) +
            (c.ok ? "" : " (" + c.why + ")");
  if (forced) {
    int fi = pick(opt.temp_order);
    for (std::size_t k = 0; fi < 0 && k < fitted.size(); ++k)
      if (fitted[k].m.kb == opt.temp_order && fitted[k].m.k2 == k2_on) fi = static_cast<int>(k);
    AccCand &c = fitted[static_cast<std::size_t>(fi)];
    if (c.r.x.size() == 0 || !c.r.full_rank)
      throw Error(sc::ErrorCode::NotObservable,
                  s.source + ": --temp-order " + std::to_string(opt.temp_order) +
                      " given, but the accelerometer model of that order is not observable from "
                      "these poses (" +
                      c.why + "; " + tsup.summary + ")");
    chosen = fi;
    if (!c.ok)
      res.warnings.push_back("--temp-order " + std::to_string(opt.temp_order) + " given: " + c.why);
    if (auto_choice >= 0 && auto_choice != chosen &&
        c.cv > fitted[static_cast<std::size_t>(auto_choice)].cv * (1 + spread))
      res.warnings.push_back(
          "--temp-order " + std::to_string(opt.temp_order) +
          " given, but the data contradicts it: held-out accelerometer score " +
          text::printf_line("%.3g", c.cv) + " against " +
          text::printf_line("%.3g", fitted[static_cast<std::size_t>(auto_choice)].cv) +
          " for order " + std::to_string(fitted[static_cast<std::size_t>(auto_choice)].m.kb) +
          ", the automatic choice");
  } else {
    chosen = auto_choice;
  }
  if (chosen < 0) {
    const AccCand &c0 = fitted.front();
    throw Error(sc::ErrorCode::NotObservable,
                s.source + ": the accelerometer cannot be calibrated from this session: the " +
                    std::to_string(ints.size()) +
                    " rests found do not determine even the "
                    "simplest model's " +
                    std::to_string(c0.m.np()) + " terms (bias, scale and misalignment; " + c0.why +
                    "). Either the rests do not point gravity in enough different directions "
                    "(record at least 9 clearly different orientations, the six faces and some "
                    "tilted ones), or the counts are not what they seem (unsigned or "
                    "offset-binary counts read as signed: see the counts line above, and "
                    "--encoding/--bits); `strapcal inspect` shows the rests found");
  }
  AccCand &bc = fitted[static_cast<std::size_t>(chosen)];
  const std::string k2_note = acc_decide_k2(bc, fold, kFolds);
  k2_on = bc.m.k2;
  const LsqResult &best = bc.r;
  const AccModel bm = bc.m;
  acc_unpack(bm, best.x, acc_c, Ma, acc_s, &acc_k2);
  res.acc_bias_order = bm.kb;
  res.acc_scale_order = bm.ks;
  cov_acc = best.cov;
  if (temp_span && temp_cap < 3) cov_acc += acc_omitted_cov(bm, best.x);
  // The bias the session sees is the model's c0 plus the bias-instability process averaged
  // over the session. Its pose-to-pose part is the floor f^2; the part common to the whole
  // session cannot be told from c0: added with kCommonFloorFactor * f^2, or with the Allan
  // floor of a stated bias instability when that is larger (FitOptions).
  const double sa_bi = kAllanFloorPerB * opt.acc_bias_instability_mps2;
  for (int i = 0; i < 3; ++i)
    cov_acc(i, i) += kCommonFloorFactor * std::max(acc_floor2, sa_bi * sa_bi);
  StageStats st;
  st.kind = FitStage::Acc;
  st.name = "accelerometer";
  st.n_residuals = chunks.size();
  st.n_params = static_cast<std::size_t>(bm.np());
  st.chi2 = best.chi2;
  st.chi2_dof = best.chi2_dof;
  st.condition = best.condition;
  st.rank = best.rank;
  st.optimiser = best.optimiser;
  if (fitted.size() > 1 || !k2_note.empty())
    st.optimiser += "; temperature order by held-out score {" + note + "}" + k2_note;
  res.stages.push_back(st);
  // A model far from the data (chi2/dof with the supported model's pose floor) is a failure.
  if (best.chi2_dof > kChi2FailFactor) {
    const std::string what = "accelerometer stage chi2/dof " +
                             text::printf_line("%.3g", best.chi2_dof) +
                             (forced ? " with --temp-order " + std::to_string(opt.temp_order) +
                                           " given: the data contradicts that order"
                                     : ": the model does not describe the poses");
    stage_misfit(what, best.chi2_dof);
  }
  acc_guard_uncalibrated(bc.cv, fold);
  // Compensated acceleration of every chunk.
  for (auto &ch : chunks) ch.a = acc_apply(ch.xa, ch.P);
  acc_names = acc_names_for(bm);
}

// The bias temperature orders the plateaus cannot support (above temp_cap) are absorbed into
// the fitted terms: their typical size enters the covariance (fit/truncation.hpp).
MatrixXd Engine::acc_omitted_cov(const AccModel &m, const VectorXd &x) const {
  const AccModel m3{3, m.ks, m.k2};
  VectorXd x3 = VectorXd::Zero(m3.np());
  std::vector<int> fitted, omitted;
  std::vector<double> sigma;
  for (int k = 0; k < m.np(); ++k) {
    // c0, M and c1..c_kb keep their columns; the scale terms and K2 follow the bias block.
    const int k3 = k < 9 + 3 * m.kb ? k : k + 3 * (3 - m.kb);
    x3[k3] = x[k];
    fitted.push_back(k3);
  }
  for (int q = std::max(temp_cap, m.kb) + 1; q <= 3; ++q)
    for (int i = 0; i < 3; ++i) {
      omitted.push_back(9 + 3 * (q - 1) + i);
      sigma.push_back(
          typical_sigma(std::string("acc.bias.") + kAxis[i] + ".c" + std::to_string(q)));
    }
  VectorXd r;
  MatrixXd J;
  acc_problem(m3).eval(x3, r, &J);
  return omitted_term_cov(J, fitted, omitted, sigma);
}

Vector3d Engine::acc_apply(const Vector3d &xa, const double P[4]) const {
  Vector3d b = acc_c[0] + acc_c[1] * P[1] + acc_c[2] * P[2] + acc_c[3] * P[3];
  Vector3d S = Vector3d::Ones() + acc_s[1] * P[1] + acc_s[2] * P[2];
  const Vector3d u = xa - b;
  return S.cwiseProduct(Ma * (u - acc_k2.cwiseProduct(u.cwiseAbs2())));
}

}  // namespace sc::fit::detail
