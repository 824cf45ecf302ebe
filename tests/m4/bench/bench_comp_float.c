/* strapcal — Cortex-M4F benchmark of the float32 yardstick (comp_float.c), hard-float ABI.
 * Region 0: empty (marker cost); region 1: one full 6-axis sample of the same parameter set and
 * sample as bench_comp.c region 1. Also checks its result against the fixed-point answer
 * computed by the host-independent generator (a sanity check that it computes the model). */
#include <stdint.h>

#include "comp_float.h"
#include "sc_bench_marks.h"
#include "sc_comp_gen.h"
#include "sc_m4_rt.h"

SC_BENCH_MARKS_DEFINE

int main(void);

static sc_flt_params_t fp;

int main(void) {
  sc_gen_t g = {0xBE4C0001ull}; /* the set of bench_comp.c */
  sc_cal_t cal;
  sc_gen_cal(&g, 16u, &cal);
  cal.acc.sat_counts = 32767; /* as bench_comp.c */
  cal.gyr.sat_counts = 32767;
  const sc_q10_22_t fb[3] = {12345, -23456, 34567};
  sc_flt_from_cal(&cal, fb, &fp);
  const sc_raw16_sample_t in16 = {{1234, -20345, 16001}, {-321, 7777, -30000}, 47 * 65536 + 1234};
  float acc[3], gyr[3];
  uint32_t flags = 0;

  sc_bench_begin();
  sc_bench_end();
  sc_bench_begin();
  sc_flt_comp(&fp, &in16, acc, gyr, &flags);
  sc_bench_end();

  /* Print the float result in output LSB so that bench_run.cmake can compare it with the
   * fixed-point one (float32 carries ~24 bits: agreement to ~1e-6 relative is expected). */
  sc_m4_puts("float_out");
  for (int i = 0; i < 3; ++i) {
    sc_m4_puts(" ");
    sc_m4_put_i32((int32_t)(acc[i] * 1048576.0f));
  }
  for (int i = 0; i < 3; ++i) {
    sc_m4_puts(" ");
    sc_m4_put_i32((int32_t)(gyr[i] * 4194304.0f));
  }
  sc_m4_puts("\n");
  return flags != 0u;
}
