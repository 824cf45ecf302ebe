// The Earth's constants, defined once in common/ (sc/geo.h): WGS-84 normal gravity against the
// published values (NIMA TR8350.2: equatorial and polar normal gravity, defining constants).
#include <gtest/gtest.h>

#include <cmath>

#include "fit/fit.hpp"
#include "sc/geo.h"
#include "sim/sim.hpp"

TEST(Geo, NormalGravityOnTheEllipsoidMatchesWgs84) {
  EXPECT_NEAR(sc_geo_normal_gravity_mps2(0, 0), 9.7803253359, 1e-10);   // gamma_e
  EXPECT_NEAR(sc_geo_normal_gravity_mps2(90, 0), 9.8321849378, 1e-9);   // gamma_p
  EXPECT_NEAR(sc_geo_normal_gravity_mps2(-90, 0), 9.8321849378, 1e-9);  // symmetric
  // Somigliana at 45 deg, evaluated independently from the closed form with the published
  // gamma_e, gamma_p: gamma = (a gamma_e cos^2 + b gamma_p sin^2) / sqrt(a^2 cos^2 + b^2 sin^2).
  const double a = 6378137.0, b = 6356752.3142, ge = 9.7803253359, gp = 9.8321849378;
  for (double lat : {15.0, 30.0, 45.0, 60.0, 75.0}) {
    const double c = std::cos(lat * M_PI / 180), s = std::sin(lat * M_PI / 180);
    const double g = (a * ge * c * c + b * gp * s * s) / std::sqrt(a * a * c * c + b * b * s * s);
    EXPECT_NEAR(sc_geo_normal_gravity_mps2(lat, 0), g, 2e-9) << lat;
  }
}

TEST(Geo, FreeAirGradientAndHeights) {
  // The normal free-air gradient is about -0.3086 mGal/m (-3.086e-6 s^-2), to within a few
  // parts per thousand over latitude.
  for (double lat : {0.0, 45.0, 90.0}) {
    const double d =
        (sc_geo_normal_gravity_mps2(lat, 1.0) - sc_geo_normal_gravity_mps2(lat, -1.0)) / 2;
    EXPECT_NEAR(d, -3.086e-6, 0.01e-6) << lat;
  }
  // Second order in h: at 10 km the curvature term 3 g h^2 / a^2 is 2.3e-5 m/s^2.
  const double g0 = sc_geo_normal_gravity_mps2(45, 0), g10 = sc_geo_normal_gravity_mps2(45, 1e4);
  const double lin = (sc_geo_normal_gravity_mps2(45, 1.0) - g0) * 1e4;
  EXPECT_NEAR(g10 - g0 - lin, 3 * g0 * 1e8 / (6378137.0 * 6378137.0), 1e-7);
}

TEST(Geo, FitUsesTheCommonDefinition) {
  EXPECT_EQ(sc::fit::normal_gravity_mps2(33.3, 120), sc_geo_normal_gravity_mps2(33.3, 120));
  EXPECT_EQ(sc::fit::kEarthRate_rad_s, SC_EARTH_RATE_RAD_S);
  EXPECT_NEAR(SC_EARTH_RATE_RAD_S * 180 / M_PI * 3600, 15.041, 1e-3);
}

TEST(Geo, SimulatorAndFitAgree) {
  for (double lat : {0.0, 37.5, 60.0})
    EXPECT_EQ(sc::sim::normal_gravity_mps2(lat, 250.0), sc::fit::normal_gravity_mps2(lat, 250.0));
  EXPECT_EQ(sc::sim::kEarthRate_rad_s, sc::fit::kEarthRate_rad_s);
}
