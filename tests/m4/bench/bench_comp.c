/* strapcal — Cortex-M4 benchmark of the fixed-point compensation (soft-float ABI, the firmware's
 * own build of sc_fw_core). Run under qemu-system-arm with the sc_insn_count plugin by
 * bench_run.cmake, which turns the plugin's region counts into BENCH lines.
 *
 * Regions (plugin output "sc_insn_count <k> <n>"), every one a whole per-sample path
 * (compensation + saturated-input check + overload hold; every term of the model active):
 *   0  empty (the fixed cost of the markers, subtracted from the others)
 *   1  sc_comp_apply16, usual sample: its temperature code is the previous sample's
 *   2  sc_comp_apply (int32 counts) with the 16-bit part's set (weights >= 256 LSB/count), usual
 *   3  sc_comp_apply16 on a sample with a new temperature code (the per-temperature terms
 *      recomputed: one out-of-line call)
 *   4  sc_comp_apply, 16-bit-class weights, new temperature code
 *   5  sc_comp_apply with a 24-bit part's set (weight < 256 LSB/count), usual sample
 *   6  sc_comp_apply16 on a sample that clamps its temperature, saturates outputs and inputs
 *      (new temperature code; starts the overload hold)
 *   7  sc_comp_apply16, usual sample inside the running hold
 * The set has every term of the model non-zero, K2, G2 and saturated-input detection included.
 * Then an on-target accuracy run: seeded parameter sets and samples (sc_comp_gen.h), the
 * fixed-point outputs against the double reference computed on the M4 itself
 * (sc_cal_to_params + sc_ref_compensate in soft-float double), max |error| in output LSB over
 * the unsaturated outputs -> "BENCH fw_comp_max_err_lsb". The state size -> fw_core_ram_bytes.
 */
#include <stdint.h>

#include "sc/comp.h"
#include "sc/fixed.h"
#include "sc/image.h"
#include "sc_bench_marks.h"
#include "sc_comp_gen.h"
#include "sc_m4_rt.h"

SC_BENCH_MARKS_DEFINE

int main(void);

#define ACC_SETS 40
#define ACC_SAMPLES 50

static sc_comp_t comp;

/* Print x >= 0 with 4 decimals (no printf on the target). */
static void put_fixed4(double x) {
  const uint32_t v = (uint32_t)(x * 10000.0 + 0.5);
  sc_m4_put_u32(v / 10000u);
  sc_m4_puts(".");
  const uint32_t f = v % 10000u;
  if (f < 1000u) sc_m4_puts("0");
  if (f < 100u) sc_m4_puts("0");
  if (f < 10u) sc_m4_puts("0");
  sc_m4_put_u32(f);
}

static double accuracy_run(uint32_t *checked) {
  sc_gen_t g = {0xB3C4A11Full};
  double max_err = 0.0;
  for (int s = 0; s < ACC_SETS; ++s) {
    const unsigned bits = (s & 1) ? (unsigned)(17 + s % 8) : 16u;
    sc_cal_t cal;
    sc_gen_cal(&g, bits, &cal);
    sc_q10_22_t fb[3];
    for (int i = 0; i < 3; ++i) fb[i] = sc_gen_mag(&g, 4u, 24u);
    if (sc_comp_init(&comp, &cal, fb) != SC_OK) return 1e9;
    sc_params_t p;
    sc_cal_to_params(&cal, &p);
    for (int i = 0; i < 3; ++i) p.field_bias_rad_s[i] = sc_fix_to_double(fb[i], SC_Q10_22_FRAC);
    for (int k = 0; k < ACC_SAMPLES; ++k) {
      sc_raw_sample_t in;
      sc_gen_sample(&g, bits, &in);
      sc_comp_sample_t out;
      if (s & 1) {
        sc_comp_apply(&comp, &in, &out);
      } else {
        sc_raw16_sample_t in16;
        for (int i = 0; i < 3; ++i) {
          in16.acc_lsb[i] = (int16_t)in.acc_lsb[i];
          in16.gyr_lsb[i] = (int16_t)in.gyr_lsb[i];
        }
        in16.temp_degc = in.temp_degc;
        sc_comp_apply16(&comp, &in16, &out);
      }
      if (out.flags & SC_FLAG_SATURATED) continue;
      double ra[3], rg[3], a[3], w[3];
      for (int i = 0; i < 3; ++i) {
        ra[i] = (double)in.acc_lsb[i];
        rg[i] = (double)in.gyr_lsb[i];
      }
      (void)sc_ref_compensate(&p, ra, rg, sc_fix_to_double(in.temp_degc, 16), a, w);
      for (int i = 0; i < 3; ++i) {
        double ea = (double)out.acc_mps2[i] - a[i] * 1048576.0;
        double eg = (double)out.gyr_rad_s[i] - w[i] * 4194304.0;
        if (ea < 0) ea = -ea;
        if (eg < 0) eg = -eg;
        if (ea > max_err) max_err = ea;
        if (eg > max_err) max_err = eg;
      }
      *checked += 6u;
    }
  }
  return max_err;
}

int main(void) {
  /* A full parameter set: every bias, matrix, scale and G term non-zero (sc_comp_gen.h). */
  sc_gen_t g = {0xBE4C0001ull};
  sc_cal_t cal;
  sc_gen_cal(&g, 16u, &cal);
  /* Saturated-input detection on (at the int16 full scale, 100 ms hold): the usual sample pays
   * the test, the saturating one (region 6) the overload path too. */
  cal.acc.sat_counts = 32767;
  cal.gyr.sat_counts = 32767;
  cal.overload_hold_ms = 100u;
  const sc_q10_22_t fb[3] = {12345, -23456, 34567};
  if (sc_comp_init(&comp, &cal, fb) != SC_OK) return 1;
  const sc_raw16_sample_t in16 = {{1234, -20345, 16001}, {-321, 7777, -30000}, 47 * 65536 + 1234};
  const sc_raw_sample_t in32 = {{1234, -20345, 16001}, {-321, 7777, -30000}, 47 * 65536 + 1234};
  const sc_raw16_sample_t in_sat = {{32767, -32768, 32767}, {-32768, 32767, -32768}, 99 * 65536};
  sc_comp_sample_t o16, o32, osat, owide;
  static sc_comp_t comp24;
  sc_cal_t cal24;
  sc_gen_cal(&g, 24u, &cal24);
  cal24.acc.sat_counts = (1 << 23) - 1;
  cal24.gyr.sat_counts = (1 << 23) - 1;
  if (sc_comp_init(&comp24, &cal24, fb) != SC_OK) return 2;
  const sc_raw_sample_t in24 = {
      {1234567, -2034567, 8000001}, {-32100, 777777, -3000000}, 47 * 65536 + 1234};

  /* The 16-bit set's weights are 16-bit-class (>= 2^23 raw, 256 LSB/count): region 2 measures
   * the int32 path with such a weight, as its BENCH line says. */
  if (cal.acc.lsb_weight < (1 << 23) || cal.gyr.lsb_weight < (1 << 23)) return 4;
  const sc_raw16_sample_t in16b = {{-4321, 20345, -16001}, {321, -7777, 30000}, 31 * 65536 + 77};
  const sc_raw_sample_t in32b = {{4321, -20345, 16001}, {-321, 7777, -30000}, 30 * 65536 + 5};
  sc_comp_sample_t o16b, o32b, ohold;
  sc_comp_apply16(&comp, &in16, &o16); /* primes the temperature: regions 1 and 2 are usual */
  sc_comp_apply(&comp24, &in24, &o32); /* the same for region 5 */

  sc_bench_begin();
  sc_bench_end();
  sc_bench_begin();
  sc_comp_apply16(&comp, &in16, &o16);
  sc_bench_end();
  sc_bench_begin();
  sc_comp_apply(&comp, &in32, &owide);
  sc_bench_end();
  sc_bench_begin();
  sc_comp_apply16(&comp, &in16b, &o16b);
  sc_bench_end();
  sc_bench_begin();
  sc_comp_apply(&comp, &in32b, &o32b);
  sc_bench_end();
  sc_bench_begin();
  sc_comp_apply(&comp24, &in24, &o32);
  sc_bench_end();
  sc_bench_begin();
  sc_comp_apply16(&comp, &in_sat, &osat);
  sc_bench_end();
  sc_comp_apply16(&comp, &in16, &ohold); /* new temperature code again, inside the hold */
  sc_bench_begin();
  sc_comp_apply16(&comp, &in16, &ohold);
  sc_bench_end();

  int bad = 0;
  for (int i = 0; i < 3; ++i) /* both paths compute the same sample */
    bad |= (o16.acc_mps2[i] != owide.acc_mps2[i]) | (o16.gyr_rad_s[i] != owide.gyr_rad_s[i]);
  bad |= (o16.flags != 0u) | (owide.flags != 0u) | (o16b.flags != 0u) | (o32b.flags != 0u);
  bad |= (osat.flags & (SC_FLAG_TEMP_CLAMPED | SC_FLAG_INPUT_SATURATED | SC_FLAG_OVERLOAD)) !=
         (SC_FLAG_TEMP_CLAMPED | SC_FLAG_INPUT_SATURATED | SC_FLAG_OVERLOAD);
  bad |= (ohold.flags != SC_FLAG_OVERLOAD);
  bad |= (comp.input_sat_count != 1u) | (comp.overload_count != 3u);
  bad |= (o32.flags != 0u);
  /* A usual sample gives the bits of the same sample with its terms recomputed. */
  const sc_comp_sample_t o16_hit = o16;
  if (sc_comp_init(&comp, &cal, fb) != SC_OK) return 3;
  sc_comp_apply16(&comp, &in_sat, &osat);
  sc_comp_apply16(&comp, &in16, &o16);
  for (int i = 0; i < 3; ++i)
    bad |= (o16.acc_mps2[i] != o16_hit.acc_mps2[i]) | (o16.gyr_rad_s[i] != o16_hit.gyr_rad_s[i]);

  sc_m4_puts("fixed_out");
  for (int i = 0; i < 3; ++i) {
    sc_m4_puts(" ");
    sc_m4_put_i32(o16.acc_mps2[i]);
  }
  for (int i = 0; i < 3; ++i) {
    sc_m4_puts(" ");
    sc_m4_put_i32(o16.gyr_rad_s[i]);
  }
  sc_m4_puts("\n");

  uint32_t checked = 0;
  const double err = accuracy_run(&checked);
  sc_m4_puts("BENCH fw_comp_max_err_lsb ");
  put_fixed4(err);
  sc_m4_puts(" LSB\n");
  sc_m4_puts("bench_comp: accuracy outputs checked on target ");
  sc_m4_put_u32(checked);
  sc_m4_puts("\n");
  sc_m4_puts("BENCH fw_core_ram_bytes ");
  sc_m4_put_u32((uint32_t)sizeof(sc_comp_t));
  sc_m4_puts(" bytes\n");
  return bad || err > 1.0 || checked == 0u;
}
