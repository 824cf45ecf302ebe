/* strapcal common — WGS-84 normal gravity (see sc/geo.h). */
#include "sc/geo.h"

#include <math.h>

double sc_geo_normal_gravity_mps2(double lat_deg, double alt_m) {
  /* Defining and derived WGS-84 constants (TR8350.2, tables 3.1 and 3.3). */
  const double a = 6378137.0;           /* semi-major axis, m */
  const double f = 1.0 / 298.257223563; /* flattening */
  const double m = 0.00344978650684;    /* omega^2 a^2 b / GM */
  const double g_e = 9.7803253359;      /* normal gravity at the equator, m/s^2 */
  const double k = 0.00193185265241;    /* Somigliana's constant */
  const double e2 = 6.69437999014e-3;   /* first eccentricity squared */
  const double pi = 3.14159265358979323846;
  const double s = sin(lat_deg * pi / 180.0);
  const double s2 = s * s;
  const double g0 = g_e * (1.0 + k * s2) / sqrt(1.0 - e2 * s2);
  return g0 *
         (1.0 - 2.0 / a * (1.0 + f + m - 2.0 * f * s2) * alt_m + 3.0 / (a * a) * alt_m * alt_m);
}
