// Six-face method (fit/faces.hpp): protocol matching, clear refusals, and recovery of simulated
// units with honest uncertainties (normalised errors per parameter group over many seeds).
//
// Most tests give fit_faces a detection built from the simulator's own rest intervals (trimmed
// like the detector trims, noise variance measured on them): that tests the six-face fit apart
// from the static detector. One test runs the project's detect_static end to end.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <algorithm>
#include <cstdlib>
#include <map>
#include <string>

#include "fit/detect.hpp"
#include "fit/faces.hpp"
#include "fit/fit_output.hpp"
#include "io/error.hpp"
#include "sim/sim.hpp"

namespace {

sc::sim::SimResult simulate_faces(std::uint64_t seed, bool white_only, double rate_hz = 100,
                                  double initial_rest_s = 2.5, bool logger = false) {
  sc::sim::Config cfg;
  if (logger) {  // a logger's timestamps: jitter and dropped samples
    cfg.jitter_frac = 0.4;
    cfg.drop_rate = 0.01;
  }
  if (white_only)
    for (int i = 0; i < 3; ++i) {
      cfg.noise.acc.bias_instability[i] = cfg.noise.acc.bias_random_walk[i] = 0;
      cfg.noise.gyr.bias_instability[i] = cfg.noise.gyr.bias_random_walk[i] = 0;
    }
  cfg.rate_hz = rate_hz;
  cfg.seed = seed;
  cfg.lat_deg = 45.0;
  sc::sim::FacesOptions fo;
  fo.seed = seed;
  fo.initial_rest_s = initial_rest_s;
  return sc::sim::simulate(sc::sim::random_unit(seed, cfg.sensor), sc::sim::faces_plan(fo), cfg);
}

// The simulator's rests, each trimmed by 0.1 s at both ends, with the per-axis noise variance
// pooled over them (each rest's own mean removed), in counts^2.
sc::fit::Detection truth_detection(const sc::sim::SimResult &r) {
  sc::fit::Detection d;
  std::vector<double> dt;
  for (std::size_t i = 1; i < r.session.samples.size(); ++i)
    dt.push_back(r.session.samples[i].t_s - r.session.samples[i - 1].t_s);
  std::nth_element(dt.begin(), dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2), dt.end());
  d.dt_s = dt[dt.size() / 2];
  d.rate_hz = 1.0 / d.dt_s;
  d.window_s = 0.2;
  d.window = 21;
  d.threshold_factor = 0;
  const auto trim = static_cast<std::size_t>(std::lround(0.1 * d.rate_hz));
  double sa[3] = {0, 0, 0}, sg[3] = {0, 0, 0}, n = 0;
  for (std::size_t k : r.rest_intervals) {
    const auto &it = r.intervals[k];
    if (it.end - it.begin < 2 * trim + 10) continue;
    sc::fit::Interval iv{it.begin + trim, it.end - trim};
    double ma[3] = {0, 0, 0}, mg[3] = {0, 0, 0};
    const double m = static_cast<double>(iv.last - iv.first);
    for (std::size_t i = iv.first; i < iv.last; ++i)
      for (int a = 0; a < 3; ++a) {
        ma[a] += r.session.samples[i].acc[a] / m;
        mg[a] += r.session.samples[i].gyr[a] / m;
      }
    for (std::size_t i = iv.first; i < iv.last; ++i)
      for (int a = 0; a < 3; ++a) {
        sa[a] += std::pow(r.session.samples[i].acc[a] - ma[a], 2);
        sg[a] += std::pow(r.session.samples[i].gyr[a] - mg[a], 2);
      }
    n += m - 1;
    d.statics.push_back(iv);
  }
  for (int a = 0; a < 3; ++a) {
    d.acc_var[a] = sa[a] / n;
    d.gyr_var[a] = sg[a] / n;
  }
  d.gyr_saturated.assign(r.session.samples.size(), 0);
  return d;
}

sc::fit::FitOptions options_for(const sc::sim::SimResult &r) {
  sc::fit::FitOptions o;
  o.g_mps2 = r.g_mps2;
  o.has_lat = true;
  o.lat_deg = r.lat_deg;
  // The reference weights: M compares with the truth only relative to the same weight.
  o.acc_lsb_mps2 = r.truth.acc.lsb_weight;
  o.gyr_lsb_rad_s = r.truth.gyr.lsb_weight;
  o.t_ref_degc = r.truth.t_ref_degc;  // the session is at 25 degC = the truth's T_ref
  return o;
}

// The fitted terms with their truth, by group, from the entries' names as fit_faces writes them.
struct Term {
  std::string group;
  double fit, sigma, truth;
};
std::vector<Term> fitted_terms(const sc::fit::FitResult &fr, const sc_params_t &t) {
  std::map<std::string, const sc::fit::ParamEntry *> by;
  for (const auto &e : fr.entries) by[e.name] = &e;
  std::vector<Term> out;
  auto take = [&](const std::string &name, const std::string &group, double truth) {
    const auto it = by.find(name);
    if (it == by.end()) {
      ADD_FAILURE() << "no entry " << name;
      return;
    }
    if (!it->second->fitted) {
      ADD_FAILURE() << name << " not fitted";
      return;
    }
    out.push_back({group, it->second->value, it->second->sigma, truth});
  };
  const char *ax = "xyz";
  for (int i = 0; i < 3; ++i) {
    take(std::string("acc.bias.") + ax[i] + ".c0", "acc.bias.c0", t.acc.bias[i][0]);
    take(std::string("gyr.bias.") + ax[i] + ".c0", "gyr.bias.c0", t.gyr.bias[i][0]);
    for (int j = 0; j < 3; ++j) {
      const std::string ij = std::to_string(i) + "." + std::to_string(j);
      if (j <= i) take("acc.m." + ij, "acc.m", t.acc.m[i][j]);
      take("gyr.m." + ij, "gyr.m", t.gyr.m[i][j]);
      take("gyr.g_sens." + ij, "gyr.g_sens", t.g_sens_rad_s_per_mps2[i][j]);
    }
  }
  return out;
}

TEST(Faces, ProtocolMatchesTheFacesPlanAndNotTheDefaultPlan) {
  const auto sim = simulate_faces(3, false);
  std::string why = "unset";
  EXPECT_TRUE(sc::fit::faces_protocol_match(sim.session, truth_detection(sim), &why)) << why;
  EXPECT_TRUE(why.empty()) << why;

  // The default plan: faces, corners and edges, but no full turns.
  sc::sim::Config cfg;
  cfg.seed = 4;
  const auto def = sc::sim::simulate(sc::sim::random_unit(4), sc::sim::default_plan(), cfg);
  const auto ddet = truth_detection(def);
  EXPECT_FALSE(sc::fit::faces_protocol_match(def.session, ddet, &why));
  EXPECT_NE(why.find("full turns"), std::string::npos) << why;
  try {
    sc::fit::fit_faces(def.session, ddet, options_for(def));
    ADD_FAILURE() << "fit_faces accepted the default plan";
  } catch (const sc::Error &e) {
    EXPECT_EQ(e.code(), sc::ErrorCode::NotObservable) << e.what();
  }
}

TEST(Faces, MissingFaceIsNamed) {
  const auto sim = simulate_faces(5, false);
  auto det = truth_detection(sim);
  // Drop every static interval with the -y face up (gravity along -y in the sensor).
  std::vector<sc::fit::Interval> keep;
  for (const auto &iv : det.statics) {
    double m = 0;
    for (std::size_t i = iv.first; i < iv.last; ++i) m += sim.session.samples[i].acc[1];
    if (m / static_cast<double>(iv.last - iv.first) > -1000) keep.push_back(iv);
  }
  ASSERT_LT(keep.size(), det.statics.size());
  det.statics = keep;
  std::string why;
  EXPECT_FALSE(sc::fit::faces_protocol_match(sim.session, det, &why));
  EXPECT_NE(why.find("5 of 6 faces"), std::string::npos) << why;
  EXPECT_NE(why.find("-y"), std::string::npos) << why;
}

// One session: the fit reduces |a| - g by orders of magnitude, every fitted term lies within
// 4.5 sigma of the truth, the terms it cannot determine are held with the warning.
TEST(Faces, RecoversOneUnit) {
  const auto sim = simulate_faces(11, false);
  const auto fr = sc::fit::fit_faces(sim.session, truth_detection(sim), options_for(sim));
  double gb = 0, ga = 0;
  for (const auto &p : fr.poses) {
    gb += p.g_err_before_mps2 * p.g_err_before_mps2;
    ga += p.g_err_after_mps2 * p.g_err_after_mps2;
  }
  const double n = static_cast<double>(fr.poses.size());
  std::printf("poses %zu: |a|-g rms before %.4g after %.4g m/s^2\n", fr.poses.size(),
              std::sqrt(gb / n), std::sqrt(ga / n));
  ASSERT_EQ(fr.motions.size(), 3u);
  for (const auto &m : fr.motions) {
    std::printf("turn %.2f s: rotation left %.4f deg before, %.5f deg after\n", m.duration_s,
                m.dir_err_before_deg, m.dir_err_after_deg);
    EXPECT_LT(m.dir_err_after_deg * 10, m.dir_err_before_deg);
  }
  for (const auto &st : fr.stages)
    std::printf("stage %s: n %zu p %zu chi2/dof %.3f cond %.3g %s\n", st.name.c_str(),
                st.n_residuals, st.n_params, st.chi2_dof, st.condition, st.optimiser.c_str());
  // One statistics per stage (the final static pass's), in the order of the data flow.
  using S = sc::fit::FitStage;
  ASSERT_EQ(fr.stages.size(), 3u);
  EXPECT_EQ(fr.stages[0].kind, S::Acc);
  EXPECT_EQ(fr.stages[1].kind, S::GyrStatic);
  EXPECT_EQ(fr.stages[2].kind, S::GyrMotion);
  EXPECT_EQ(fr.stages[1].name, "gyro at rest (six faces)");
  EXPECT_GE(fr.poses.size(), 10u);  // 6 faces + initial rest + turn rests
  EXPECT_LT(std::sqrt(ga / n) * 100, std::sqrt(gb / n));
  std::map<std::string, std::pair<double, double>> sig;  // per group: smallest, largest sigma
  for (const auto &t : fitted_terms(fr, sim.truth)) {
    auto &m = sig.emplace(t.group, std::make_pair(t.sigma, t.sigma)).first->second;
    m.first = std::min(m.first, t.sigma);
    m.second = std::max(m.second, t.sigma);
  }
  for (const auto &[g, m] : sig)
    std::printf("%-12s sigma %.3g .. %.3g\n", g.c_str(), m.first, m.second);
  for (const auto &t : fitted_terms(fr, sim.truth)) {
    EXPECT_GT(t.sigma, 0) << t.group;
    EXPECT_LT(std::fabs(t.fit - t.truth), 4.5 * t.sigma)
        << t.group << " fit " << t.fit << " truth " << t.truth << " sigma " << t.sigma;
  }
  bool warned = false;
  for (const auto &w : fr.warnings) {
    std::printf("warning: %s\n", w.c_str());
    if (w.find("six-face method does not determine them") != std::string::npos) warned = true;
  }
  EXPECT_TRUE(warned);
  for (const auto &e : fr.entries)
    if (e.name.find(".c1") != std::string::npos || e.name.find("scale_tc") != std::string::npos) {
      EXPECT_FALSE(e.fitted) << e.name;
      EXPECT_EQ(e.value, 0.0) << e.name;
    }
}

// Issue 27 item 9: every entry of the six-face fit carries its id (its name was right but the
// id stayed at the default, acc.bias.x.c0, so `fit --truth` compared every term with that).
TEST(Faces, EntriesCarryTheirIdsAndTruthComparesTermByTerm) {
  const auto sim = simulate_faces(11, false);
  const auto fr = sc::fit::fit_faces(sim.session, truth_detection(sim), options_for(sim));
  ASSERT_EQ(fr.entries.size(), 84u);  // 2 x 27 triad terms, 9 G, 3 K2, 18 G2
  for (const auto &e : fr.entries) {
    EXPECT_EQ(e.id.name(), e.name);
    EXPECT_EQ(e.id.in(fr.params), e.value) << e.name;
  }
  const auto tc = sc::fit::compare_with_truth(fr, sim.truth);
  std::size_t n = 0;
  for (const auto &e : fr.entries) {
    if (!e.fitted) continue;
    ++n;
    ASSERT_TRUE(tc.z.contains(e.name)) << e.name;
    const double want = (e.value - e.id.in(sim.truth)) / e.sigma;
    EXPECT_NEAR(tc.z[e.name].get<double>(), want, 1e-9 * (1 + std::fabs(want))) << e.name;
    EXPECT_LT(std::fabs(want), 5.0) << e.name;  // e.g. acc.m.0.0 vs 1 + scale error, not vs a bias
  }
  EXPECT_GE(n, 27u);
}

struct Z {
  double sum = 0, sum2 = 0;
  int n = 0;
};

std::map<std::string, Z> recovery(int seeds, std::uint64_t seed0, bool white_only,
                                  bool logger = false) {
  std::map<std::string, Z> g;
  for (int k = 0; k < seeds; ++k) {
    const std::uint64_t seed = seed0 + static_cast<std::uint64_t>(k);
    const auto sim = simulate_faces(seed, white_only, 100, 2.5, logger);
    const auto fr = sc::fit::fit_faces(sim.session, truth_detection(sim), options_for(sim));
    for (const auto &t : fitted_terms(fr, sim.truth)) {
      const double z = (t.fit - t.truth) / t.sigma;
      auto &s = g[t.group];
      s.sum += z;
      s.sum2 += z * z;
      ++s.n;
    }
  }
  for (const auto &[name, s] : g)
    std::printf("%-14s n %4d  mean z %6.3f  rms z %6.3f\n", name.c_str(), s.n, s.sum / s.n,
                std::sqrt(s.sum2 / s.n));
  return g;
}

void expect_honest(const std::map<std::string, Z> &g) {
  EXPECT_EQ(g.size(), 5u);
  for (const auto &[name, s] : g) {
    const double rms = std::sqrt(s.sum2 / s.n);
    EXPECT_LT(std::fabs(s.sum / s.n), 0.5) << name;
    EXPECT_GT(rms, 0.7) << name;
    EXPECT_LT(rms, 1.4) << name;
  }
}

int n_seeds() {
  return std::getenv("SC_FACES_SEEDS") ? std::atoi(std::getenv("SC_FACES_SEEDS")) : 100;
}

TEST(Faces, UncertaintiesHonestWhiteNoise) { expect_honest(recovery(n_seeds(), 200, true)); }

TEST(Faces, UncertaintiesHonestRealisticNoise) { expect_honest(recovery(n_seeds(), 300, false)); }

// The same with a logger's timestamps (jitter 0.4 of the period, 1 % of the samples dropped):
// the turns are integrated over the actual time steps.
TEST(Faces, UncertaintiesHonestJitterAndDrops) {
  expect_honest(recovery(n_seeds(), 400, false, true));
}

// Offset-binary counts: the faces are still found (the coarse bias is taken from the extremes)
// and the fit is the same but for the offset in the biases.
TEST(Faces, OffsetBinaryCountsFitTheSame) {
  auto sim = simulate_faces(21, false);
  const auto det = truth_detection(sim);
  const auto a = sc::fit::fit_faces(sim.session, det, options_for(sim));
  sc::sim::to_offset_binary(sim.session, 16, 16);
  const auto b = sc::fit::fit_faces(sim.session, det, options_for(sim));
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(b.params.acc.bias[i][0] - a.params.acc.bias[i][0], 32768 * sim.truth.acc.lsb_weight,
                1e-9);
    EXPECT_NEAR(b.params.gyr.bias[i][0] - a.params.gyr.bias[i][0], 32768 * sim.truth.gyr.lsb_weight,
                1e-9);
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(b.params.acc.m[i][j], a.params.acc.m[i][j], 1e-9);
      EXPECT_NEAR(b.params.gyr.m[i][j], a.params.gyr.m[i][j], 1e-9);
    }
  }
}

// End to end with the project's static detector (an initial rest long enough for the detector
// of this branch; the 2.5 s rest of the protocol is the detector's own test).
TEST(Faces, WithTheStaticDetector) {
  const auto sim = simulate_faces(31, false, 100, 6.0);
  const auto det = sc::fit::detect_static(sim.session);
  std::string why;
  ASSERT_TRUE(sc::fit::faces_protocol_match(sim.session, det, &why)) << why;
  const auto fr = sc::fit::fit_faces(sim.session, det, options_for(sim));
  for (const auto &t : fitted_terms(fr, sim.truth))
    EXPECT_LT(std::fabs(t.fit - t.truth), 5 * t.sigma) << t.group;
}

// Counts of unknown weight: the weights come from the faces (g / |r|) and the turns (2 pi), with
// warnings, and the calibrated unit is the same as with the weights given.
TEST(Faces, UnknownWeightsFromFacesAndTurns) {
  const auto sim = simulate_faces(41, false);
  const auto det = truth_detection(sim);
  auto o = options_for(sim);
  o.acc_lsb_mps2 = o.gyr_lsb_rad_s = 0;
  const auto fr = sc::fit::fit_faces(sim.session, det, o);
  int warned = 0;
  for (const auto &w : fr.warnings)
    if (w.find("count weight not given") != std::string::npos) ++warned;
  EXPECT_EQ(warned, 2);
  // Scale relative to the weight: w * M_ii is the physical sensitivity; compare with the truth.
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(fr.params.acc.lsb_weight * fr.params.acc.m[i][i],
                sim.truth.acc.lsb_weight * sim.truth.acc.m[i][i], 5e-4 * sim.truth.acc.lsb_weight);
    EXPECT_NEAR(fr.params.gyr.lsb_weight * fr.params.gyr.m[i][i],
                sim.truth.gyr.lsb_weight * sim.truth.gyr.m[i][i], 5e-4 * sim.truth.gyr.lsb_weight);
  }
}

}  // namespace
