/* strapcal common — the Earth, defined once: rotation rate, standard gravity and WGS-84 normal
 * gravity. The host's fit and simulator and the firmware's field routines all take these from
 * here (the firmware core keeps only its fixed-point images of them, derived in its comments).
 */
#ifndef SC_GEO_H
#define SC_GEO_H

#ifdef __cplusplus
extern "C" {
#endif

/* WGS-84 angular velocity of the Earth, rad/s (15.041 deg/h). */
#define SC_EARTH_RATE_RAD_S 7.292115e-5
/* Standard gravity (CGPM 1901), m/s^2: the weight of one "g". */
#define SC_STANDARD_GRAVITY_MPS2 9.80665

/* WGS-84 normal gravity at geodetic latitude lat_deg and height alt_m above the ellipsoid
 * (NIMA TR8350.2 eqs. 4-1 and 4-3): Somigliana's closed form on the ellipsoid, then the
 * free-air correction to second order in the height. m/s^2. */
double sc_geo_normal_gravity_mps2(double lat_deg, double alt_m);

#ifdef __cplusplus
}
#endif

#endif /* SC_GEO_H */
