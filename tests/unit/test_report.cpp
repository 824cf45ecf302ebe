// HTML report (host/src/report): gnuplot SVGs inlined, self-contained, ids unique per plot,
// sections without data say so, and a missing gnuplot is a clear error. The rendering in a real
// browser is checked by tests/report (headless Chromium).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <regex>
#include <set>
#include <string>

#include "fit/fit_output.hpp"
#include "io/error.hpp"
#include "io/files.hpp"
#include "report/gnuplot.hpp"
#include "report/plots.hpp"
#include "report/report.hpp"

namespace {

sc::report::ReportInput sample() {
  sc::report::ReportInput in;
  in.serial = "UNIT<1>&";
  for (int i = 0; i < 6; ++i)
    in.poses.push_back({i, i * 5.0, i * 5.0 + 3, 25.0 + i, 0.05 * (i + 1), 1e-4 * (i + 1)});
  for (int i = 0; i < 5; ++i) in.motions.push_back({i, i, i + 1, 2.0 + i, 0.01 * (i + 1)});
  sc::report::TempDependence t;
  t.title = "gyroscope bias";
  t.unit = "rad/s";
  for (int a = 0; a < 3; ++a) {
    t.axes[static_cast<std::size_t>(a)].temp_degc = {-20, 0, 25, 50, 70};
    t.axes[static_cast<std::size_t>(a)].value = {1e-3, 2e-3, 3e-3, 4e-3, 6e-3};
    t.axes[static_cast<std::size_t>(a)].coeffs = {3e-3, 4e-5, 1e-7, 0};
  }
  in.temperature.push_back(t);
  in.params.push_back({"acc.bias.x.c0", 0.0123, 1e-4, "m/s^2"});
  in.params.push_back({"acc.m.xx", 1.001, -1, "1"});
  in.warnings.push_back("temperature range <narrow>");
  sc::noise::AllanResult a;
  a.rate_hz = 100;
  a.n_samples = 1000;
  a.source = "mem";
  for (const char *name : {"gyr_x", "gyr_y", "gyr_z"}) {
    sc::noise::AllanCurve c;
    c.name = name;
    c.unit = "rad/s";
    for (double tau = 0.01; tau < 20; tau *= 2)
      c.points.push_back({tau, 1, 10, 1e-3 / std::sqrt(tau), 50, 0.9e-3 / std::sqrt(tau),
                          1.1e-3 / std::sqrt(tau)});
    c.terms.random_walk.found = true;
    c.terms.random_walk.value = 1e-3;
    in.allan = a;
    in.allan->curves.push_back(c);
    a = *in.allan;
  }
  return in;
}

std::size_t count(const std::string &s, const std::string &what) {
  std::size_t n = 0;
  for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

TEST(Report, SelfContainedWithEveryPlot) {
  const std::string html = sc::report::render_report(sample());
  // poses, motions, one temperature plot, the gyro Allan plot (no acc curves)
  EXPECT_EQ(count(html, "<figure class=\"plot\""), 4u);
  EXPECT_EQ(count(html, "<svg"), 4u);
  EXPECT_EQ(html.find("<?xml"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("src="), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  // The only URLs are XML namespace names, which a browser never fetches.
  std::regex url("https?://[^\"' ]*");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), url); it != std::sregex_iterator();
       ++it)
    EXPECT_TRUE(it->str().rfind("http://www.w3.org/", 0) == 0) << it->str();
  // ids are unique across the inlined SVGs, and every reference points to one of them.
  std::set<std::string> ids;
  std::regex idre("\\bid=['\"]([^'\"]+)['\"]");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), idre); it != std::sregex_iterator();
       ++it)
    EXPECT_TRUE(ids.insert((*it)[1]).second) << "duplicate id " << (*it)[1];
  std::regex refre("href=['\"]#([^'\"]+)['\"]");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), refre);
       it != std::sregex_iterator(); ++it)
    EXPECT_TRUE(ids.count((*it)[1])) << "dangling reference #" << (*it)[1];
  // Text is escaped; the table carries values and sigmas.
  EXPECT_NE(html.find("UNIT&lt;1&gt;&amp;"), std::string::npos);
  EXPECT_NE(html.find("temperature range &lt;narrow&gt;"), std::string::npos);
  EXPECT_NE(html.find("acc.bias.x.c0"), std::string::npos);
  EXPECT_NE(html.find("0.0001"), std::string::npos);
  EXPECT_NE(html.find("n/a"), std::string::npos);
}

TEST(Report, EmptySectionsSaySo) {
  sc::report::ReportInput in;
  const std::string html = sc::report::render_report(in);
  EXPECT_EQ(count(html, "<svg"), 0u);
  EXPECT_GE(count(html, "Not available"), 5u);
}

// Issue 27 item 10: the scale-factor temperature terms, when fitted, get their own plots (ppm);
// a bias plot without measured points promises none.
TEST(Report, ScaleFactorOverTemperatureWhenFitted) {
  sc::fit::FitResult r;
  sc_params_identity(&r.params, 1e-3, 1e-4);
  r.params.t_ref_degc = 25;
  r.params.gyr.scale_tc[0][0] = 2e-5;  // 20 ppm/degC
  sc::fit::ParamEntry e;
  e.id = {sc::fit::ParamId::Triad::Gyr, sc::fit::ParamId::Kind::ScaleTc, 0, 1};
  e.name = e.id.name();
  e.value = 2e-5;
  e.sigma = 1e-6;
  e.fitted = true;
  r.entries.push_back(e);
  auto ri = sc::fit::report_input(r, "U1", "s.csv");
  ASSERT_EQ(ri.temperature.size(), 4u);
  EXPECT_EQ(ri.temperature[3].title, "gyroscope scale factor");
  EXPECT_EQ(ri.temperature[3].unit, "ppm");
  ASSERT_EQ(ri.temperature[3].axes[0].coeffs.size(), 3u);
  EXPECT_NEAR(ri.temperature[3].axes[0].coeffs[1], 20.0, 1e-9);
  const std::string html = sc::report::render_report(ri);
  EXPECT_NE(html.find("gyroscope scale factor: lines: the fitted polynomial"), std::string::npos);
  EXPECT_EQ(html.find("points measured at the static plateaus"), std::string::npos);
  r.entries[0].fitted = false;
  EXPECT_EQ(sc::fit::report_input(r, "U1", "s.csv").temperature.size(), 2u);
}

// Issue 27 item 10: the measured biases of the fit (temp_points.cpp) are drawn as points on the
// bias plots, and the caption says what they are; the scale-factor plots carry lines only.
TEST(Report, BiasPlotsDrawTheMeasuredPoints) {
  sc::fit::FitResult r;
  sc_params_identity(&r.params, 1e-3, 1e-4);
  r.params.t_ref_degc = 25;
  r.acc_bias_points = {{-10.0, {0.01, 0.02, 0.03}}, {40.0, {0.011, 0.021, 0.031}}};
  r.gyr_bias_points = {{-10.0, {1e-3, 2e-3, 3e-3}}};
  auto ri = sc::fit::report_input(r, "U1", "s.csv");
  ASSERT_EQ(ri.temperature.size(), 2u);
  ASSERT_EQ(ri.temperature[0].axes[2].temp_degc.size(), 2u);
  EXPECT_DOUBLE_EQ(ri.temperature[0].axes[2].value[1], 0.031);
  ASSERT_EQ(ri.temperature[1].axes[1].value.size(), 1u);
  EXPECT_DOUBLE_EQ(ri.temperature[1].axes[1].value[0], 2e-3);
  const std::string html = sc::report::render_report(ri);
  EXPECT_NE(html.find("accelerometer bias: points: the bias each 1 degC bin"), std::string::npos);
  EXPECT_NE(html.find("gyroscope bias: points: the mean rate at rest"), std::string::npos);
  EXPECT_GE(count(html, "<svg"), 2u);
}

TEST(Report, MissingGnuplotIsAClearError) {
  const char *old = std::getenv("PATH");
  const std::string saved = old ? old : "";
  setenv("PATH", "/nonexistent", 1);
  try {
    sc::report::render_report(sample());
    ADD_FAILURE() << "no error without gnuplot";
  } catch (const sc::Error &e) {
    EXPECT_EQ(e.code(), sc::ErrorCode::Io) << e.what();
    // The advice is the point: the message names the package to install.
    EXPECT_NE(std::string(e.what()).find("gnuplot-nox"), std::string::npos) << e.what();
  }
  setenv("PATH", saved.c_str(), 1);
}

TEST(Report, GnuplotErrorIsReported) {
  sc::report::Gnuplot gp;
  try {
    gp.svg("plot this_is_not_a_function(x)\n");
    ADD_FAILURE() << "no error on a bad script";
  } catch (const sc::Error &e) {
    EXPECT_EQ(e.code(), sc::ErrorCode::Internal) << e.what();  // our script, not the user's
  }
}

TEST(Report, AllanSvgFile) {
  const std::string path = ::testing::TempDir() + "/allan_test.svg";
  sc::report::write_allan_svg(path, *sample().allan);
  const std::string svg = sc::read_file_text(path);
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(svg.find("Gyroscope Allan deviation"), std::string::npos);
  EXPECT_NE(svg.find("gyr_x N = 0.001"), std::string::npos);
}

}  // namespace
