// strapcal host — fit engine: the gyro static stage (bias, g-sensitivity, Earth rate, slow drift)
// (see engine.hpp, docs/fit.md).
#include "fit/engine.hpp"
#include "fit/truncation.hpp"

namespace sc::fit::detail {

void Engine::append_lat_prior(const GyrStaticModel &m, LinearLs &L) const {
  if (!have_chain || opt.has_lat) return;
  const Eigen::Index r = L.y.size();
  L.A.conservativeResize(r + 1, Eigen::NoChange);
  L.y.conservativeResize(r + 1);
  L.A.row(r).setZero();
  L.A(r, lat_col(m)) = 1.0 / (kEarthRate_rad_s * std::sqrt(kLatPriorVarFactor));
  L.y[r] = 0.0;
}

Engine::LinearLs Engine::gyr_static_system(const GyrStaticModel &m, bool raw) const {
  const int np = m.np() + earth_cols();
  const int ne = 2;
  int rows = 0;
  for (const auto &si : ints) rows += 3 * (si.c_end - si.c_begin);
  LinearLs L;
  L.A.setZero(rows, np);
  L.y.setZero(rows);
  const double W = kEarthRate_rad_s;
  int row0 = 0;
  const Matrix3d Cinv = Mg.inverse();
  for (const auto &si : ints) {
    const int m_ch = si.c_end - si.c_begin;
    const int nr = 3 * m_ch;
    MatrixXd A = MatrixXd::Zero(nr, np);
    VectorXd y(nr);
    MatrixXd Sig = MatrixXd::Zero(nr, nr);
    const Vector3d nup = si.a.normalized();
    Matrix3d H = Matrix3d::Zero();
    Eigen::Matrix<double, 3, Eigen::Dynamic> Eb(3, ne);  // body-i directions of the unknowns
    Vector3d earth_known = Vector3d::Zero();
    if (have_chain) {
      // e_i = R0_i^T e_0: the segment's Earth vector carried to pose i by the motions.
      const StaticInt &s0 =
          ints[static_cast<std::size_t>(seg_first[static_cast<std::size_t>(si.seg)])];
      const Vector3d n0 = s0.a.normalized();
      Eb = si.R0.transpose() * tangent_basis(n0);
      if (opt.has_lat) earth_known = (W * lat_s) * nup;
    } else if (opt.has_lat) {
      H = 0.5 * W * W * lat_c * lat_c * (Matrix3d::Identity() - nup * nup.transpose());
      earth_known = (W * lat_s) * nup;
    } else {
      H = (W * W / 3.0) * Matrix3d::Identity();
    }
    H += gyr_floor2 * Matrix3d::Identity();
    for (int c = 0; c < m_ch; ++c) {
      const Chunk &ch = chunks[static_cast<std::size_t>(si.c_begin) + static_cast<std::size_t>(c)];
      const Vector3d S = Vector3d::Ones() + gyr_s[1] * ch.P[1] + gyr_s[2] * ch.P[2];
      const Matrix3d CS = Cinv * S.cwiseInverse().asDiagonal();  // (diag(S) M_g)^-1
      const Vector3d yy = ch.xg - CS * earth_known;
      Eigen::Matrix<double, 3, Eigen::Dynamic> Ae(3, ne);
      if (have_chain) Ae = CS * Eb;
      for (int i = 0; i < 3; ++i) {
        const int r = 3 * c + i;
        y[r] = yy[i];
        for (int q = 0; q <= m.kb; ++q) A(r, 3 * q + i) = q == 0 ? 1.0 : ch.P[q];
        if (m.with_g)
          for (int j = 0; j < 3; ++j) A(r, 3 * (m.kb + 1) + 3 * i + j) = ch.a[j];
        if (m.with_g2) {
          // Trace-free: |a|^2 = g at every pose, so the sum of the squares is a bias.
          const auto q = g2_products(ch.a);
          const double d[5] = {q[0] - q[2], q[1] - q[2], q[3], q[4], q[5]};
          for (int j = 0; j < 5; ++j) A(r, m.g2_col() + 5 * i + j) = d[j];
        }
        if (have_chain) {
          for (int j = 0; j < ne; ++j) A(r, m.np() + ne * si.seg + j) = Ae(i, j);
          if (!opt.has_lat) A(r, lat_col(m)) = (CS * nup)[i];
        }
        Sig(r, r) += var_g / ch.ng;
      }
      for (int c2 = 0; c2 < m_ch; ++c2) Sig.block<3, 3>(3 * c, 3 * c2) += H;
    }
    if (raw) {
      L.A.middleRows(row0, nr) = A;
      L.y.segment(row0, nr) = y;
    } else {
      Eigen::LLT<MatrixXd> llt(Sig);
      L.A.middleRows(row0, nr) = llt.matrixL().solve(A);
      L.y.segment(row0, nr) = llt.matrixL().solve(y);
    }
    row0 += nr;
  }
  if (!raw) append_lat_prior(m, L);
  return L;
}

LsqResult Engine::solve_linear(const LinearLs &L) const {
  LsqProblem p;
  p.n_res = static_cast<int>(L.y.size());
  p.n_par = static_cast<int>(L.A.cols());
  p.eval = [&L](const VectorXd &x, VectorXd &r, MatrixXd *J) {
    r = L.A * x - L.y;
    if (J) *J = L.A;
  };
  LsqOptions lo;
  lo.use_nlopt = false;
  lo.max_gn_iter = 2;
  LsqResult r = solve_lsq(p, VectorXd::Zero(p.n_par), lo);
  r.optimiser = "linear least squares (GLS, SVD)";
  return r;
}

double Engine::gyr_floor_estimate(const GyrStaticModel &m, const VectorXd &x) const {
  const LinearLs L = gyr_static_system(m, true);
  const VectorXd e = L.y - L.A * x;
  const double W = kEarthRate_rad_s;
  const double trH = have_chain ? 0.0 : opt.has_lat ? W * W * lat_c * lat_c : W * W;
  double se = 0, sv = 0;
  int row = 0;
  for (const auto &si : ints) {
    Vector3d ei = Vector3d::Zero();
    double n = 0;
    for (int c = si.c_begin; c < si.c_end; ++c, row += 3) {
      const double nc = chunks[static_cast<std::size_t>(c)].n;
      ei += nc * e.segment<3>(row);
      n += nc;
    }
    ei /= n;
    se += ei.squaredNorm();
    sv += 3.0 * var_g / si.ng + trH;
  }
  const double n = static_cast<double>(ints.size());
  const double p = (m.np() + earth_cols()) / 3.0;
  if (n <= p + 1) return 0;
  return std::max(0.0, (se * n / (n - p) - sv) / (3.0 * n));
}

void Engine::fit_gyr_static(bool final_pass) {
  progress(0.4, "gyroscope bias and g-sensitivity");
  std::vector<GyrStaticModel> cands;
  const int fixed_order = opt.temp_order >= 0 ? opt.temp_order : -1;
  const int kmax = std::max(temp_cap, fixed_order);  // what the poses support (fit_acc)
  for (int k = 0; k <= kmax; ++k)
    if (fixed_order < 0 || k == fixed_order) cands.push_back({k, true});
  if (cands.empty()) cands.push_back({0, true});
  gyr_floor2 = 0;
  // Pose floor from the richest supported order (as the accelerometer's).
  const GyrStaticModel floor_model{kmax, true};
  for (int it = 0; it < 2; ++it) {
    const GyrStaticModel &mm = floor_model;
    const LinearLs L = gyr_static_system(mm);
    if (L.y.size() <= mm.np()) break;
    const LsqResult r = solve_linear(L);
    if (!r.full_rank) break;
    gyr_floor2 = gyr_floor_estimate(mm, r.x);
  }
  // Slow drift (final pass of a session that spans temperature): fit/drift.hpp's model, by
  // restricted maximum likelihood (stage_gyr_drift.cpp).
  gyr_drift = DriftModel{};
  RwWhitener rw;
  const bool use_rw = final_pass && have_chain && temp_span;
  if (use_rw) rw = gyr_choose_drift(cands.back());
  double best_bic = std::numeric_limits<double>::infinity();
  LsqResult best;
  GyrStaticModel bm;
  std::string note;
  g_sigma_unsupported = 0;
  for (int pass = 0; pass < 2 && !std::isfinite(best_bic); ++pass) {
    for (auto m : cands) {
      m.with_g = pass == 0;
      const LinearLs L = use_rw ? rw_system(m, rw) : gyr_static_system(m);
      if (L.y.size() <= m.np()) continue;
      LsqResult r = solve_linear(L);
      if (!r.full_rank) continue;
      if (m.with_g) {
        // G must be determined to better than its plausible range, or it is not installed.
        double smax = 0;
        for (int k = 0; k < 9; ++k) {
          const int c = 3 * (m.kb + 1) + k;
          smax = std::max(smax, std::sqrt(std::max(0.0, r.cov(c, c))));
        }
        if (smax > plausible_range("gyr.g_sens.0.0")) {
          g_sigma_unsupported = std::max(g_sigma_unsupported, smax);
          continue;
        }
      }
      const double n = static_cast<double>(L.y.size());
      const double bic = n * std::log(std::max(r.chi2, 1e-300) / n) + m.np() * std::log(n);
      note +=
          (note.empty() ? "" : ", ") + std::to_string(m.kb) + ": " + text::printf_line("%.1f", bic);
      if (bic < best_bic) {
        best_bic = bic;
        best = r;
        bm = m;
      }
    }
  }
  if (!std::isfinite(best_bic))
    throw Error(sc::ErrorCode::NotObservable,
                s.source + ": the gyro bias is not observable from the static poses");
  if (final_pass) gyr_try_g2(bm, best, use_rw, rw, &bm, &best);
  for (int q = 0; q < 4; ++q) gyr_c[q] = Vector3d::Zero();
  for (int q = 0; q <= bm.kb; ++q) gyr_c[q] = best.x.segment<3>(3 * q);
  G2.setZero();
  g2_fitted = bm.with_g2;
  if (bm.with_g2)
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 6; ++j) G2(i, j) = best.x[bm.g2_col() + 6 * i + j];
  G.setZero();
  g_fitted = bm.with_g;
  if (bm.with_g)
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) G(i, j) = best.x[3 * (bm.kb + 1) + 3 * i + j];
  res.gyr_bias_order = bm.kb;
  cov_gs = best.cov;
  sandwich_drift = gyr_drift;
  if (use_rw && temp_span && temp_cap < 3) {
    MatrixXd sw;
    if (gyr_sandwich_cov(bm, best, rw, &sw)) cov_gs = sw;
  }
  if (temp_span && temp_cap < 3) {
    const MatrixXd om = gyr_omitted_cov(bm, use_rw, rw);
    cov_gs.topLeftCorner(om.rows(), om.cols()) += om;
  }
  // As for the accelerometer; with the drift model the session-common offset is part of it.
  if (!use_rw || (sandwich_drift.K2 == 0 && sandwich_drift.comp_var == 0)) {
    const double sg_bi = kAllanFloorPerB * opt.gyr_bias_instability_rad_s;
    for (int i = 0; i < 3; ++i)
      cov_gs(i, i) += kCommonFloorFactor * std::max(gyr_floor2, sg_bi * sg_bi);
  }
  gs_names.clear();
  for (int q = 0; q <= bm.kb; ++q)
    for (int i = 0; i < 3; ++i)
      gs_names.push_back(std::string("gyr.bias.") + kAxis[i] + ".c" + std::to_string(q));
  if (bm.with_g)
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        gs_names.push_back("gyr.g_sens." + std::to_string(i) + "." + std::to_string(j));
  if (bm.with_g2)
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 6; ++j)
        gs_names.push_back("gyr.g_sens2." + std::to_string(i) + "." + std::to_string(j));
  if (final_pass) {
    StageStats st;
    st.kind = FitStage::GyrStatic;
    st.name = "gyroscope static";
    st.n_residuals = static_cast<std::size_t>(best.r.size());
    st.n_params = static_cast<std::size_t>(bm.np());
    st.chi2 = best.chi2;
    st.chi2_dof = best.chi2_dof;
    st.condition = best.condition;
    st.rank = best.rank;
    st.optimiser = best.optimiser;
    if (cands.size() > 1) st.optimiser += "; temperature order by BIC {" + note + "}";
    if (use_rw) st.optimiser += rw_note;
    st.optimiser += g2_note;
    res.stages.push_back(st);
    if (best.chi2_dof > kChi2FailFactor)
      res.warnings.push_back(
          "gyroscope static stage chi2/dof " + text::printf_line("%.3g", best.chi2_dof) +
          ": the rests are noisier than the white noise of the quietest windows (tremor, or a "
          "rate that wanders); its sigmas are scaled by that factor");
    if (!g_fitted && g_sigma_unsupported > 0)
      res.warnings.push_back(
          "gyro g-sensitivity G is not determined by these poses (1-sigma up to " +
          text::printf_line("%.3g (rad/s)/(m/s^2)", g_sigma_unsupported) +
          " against a plausible range of " +
          text::printf_line("%.3g", plausible_range("gyr.g_sens.0.0")) +
          " for MEMS gyros, 0.1 deg/s/g): held at 0 (nominal)");
    else if (!g_fitted)
      res.warnings.push_back(
          "gyro g-sensitivity G is not observable from these poses: held at 0 (nominal)");
  }
}

// With k + 1 plateaus the fitted bias polynomial passes through every plateau and takes the
// higher orders the sensor has with no residual to show them (docs/fit.md "Few temperature
// plateaus"). The Jacobian of the same model with the cubic bias, without G2 (its trace-free
// parametrisation is only for the fit), gives B = (J_f^T J_f)^-1 J_f^T J_o; the result covers
// the bias and G columns of m, the rest (G2, Earth rate) gets none.
MatrixXd Engine::gyr_omitted_cov(const GyrStaticModel &m, bool use_rw, const RwWhitener &w) const {
  GyrStaticModel m3 = m;
  m3.kb = 3;
  m3.with_g2 = m3.g2_expanded = false;
  const LinearLs L = use_rw ? rw_system(m3, w) : gyr_static_system(m3);
  const int nb = 3 * (m.kb + 1);                             // m's bias columns
  const int nf = nb + (m.with_g ? 9 : 0);                    // ... and G
  const int extra = static_cast<int>(L.A.cols()) - m3.np();  // Earth-rate columns
  std::vector<int> fitted, omitted;
  std::vector<double> sigma;
  for (int k = 0; k < nb; ++k) fitted.push_back(k);
  for (int k = 0; k < (m.with_g ? 9 : 0) + extra; ++k) fitted.push_back(12 + k);
  for (int q = std::max(temp_cap, m.kb) + 1; q <= 3; ++q)
    for (int i = 0; i < 3; ++i) {
      omitted.push_back(3 * q + i);
      sigma.push_back(
          typical_sigma(std::string("gyr.bias.") + kAxis[i] + ".c" + std::to_string(q)));
    }
  if (omitted.empty()) return MatrixXd::Zero(0, 0);
  return omitted_term_cov(L.A, fitted, omitted, sigma).topLeftCorner(nf, nf);
}

}  // namespace sc::fit::detail
