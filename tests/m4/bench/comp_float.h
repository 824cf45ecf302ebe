/* strapcal — float32 yardstick of the compensation (comp_float.c). */
#ifndef SC_COMP_FLOAT_H
#define SC_COMP_FLOAT_H

#include <stdint.h>

#include "sc/comp.h"

typedef struct {
  float w;       /* unit per count */
  float c[3][4]; /* c_k in unit / degC^k */
  float m[3][3];
  float s[3][2]; /* s1 1/degC, s2 1/degC^2 */
} sc_flt_triad_t;

typedef struct {
  float t_ref, t_min, t_max;
  sc_flt_triad_t acc, gyr;
  float g[3][3];
  float k2[3];    /* K2, s^2/m */
  float g2[3][6]; /* G2, (rad/s)/(m/s^2)^2 */
  int32_t sat[2]; /* sat_counts of acc, gyr (0 = off) */
  float fb[3];
} sc_flt_params_t;

void sc_flt_comp(const sc_flt_params_t *p, const sc_raw16_sample_t *in, float acc[3], float gyr[3],
                 uint32_t *flags);
void sc_flt_from_cal(const sc_cal_t *c, const sc_q10_22_t fb[3], sc_flt_params_t *p);

#endif /* SC_COMP_FLOAT_H */
