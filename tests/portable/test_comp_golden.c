/* Golden vectors of the fixed-point compensation (firmware/core/src/comp.c), run natively AND on
 * the emulated Cortex-M4 (tests/m4 builds every tests/portable/test_*.c): both runs must give
 * the same CRC-32C over every output bit, so x86-64 (portable C) and the M4 (DSP intrinsics,
 * Q flag) are proved bit-identical.
 *
 * The inputs come from a seeded integer generator (tests/portable/sc_comp_gen.h, splitmix64):
 * 16 parameter sets with every term of the model active (K2 and G2 included), saturated-input
 * detection and an overload hold, 64 samples each, on both input paths,
 * including counts beyond the int32 path's range, temperatures outside [T_min, T_max], and
 * outputs beyond their formats (each case's flags are hashed too). The stored CRC was produced
 * by this file on x86-64 and reproduced on the Cortex-M4 under qemu-system-arm; a few full
 * vectors are stored verbatim so that a mismatch shows where it starts. Independently of the
 * stored values, every unsaturated output is checked against the double reference
 * (sc_cal_to_params + sc_ref_compensate, soft-float on the M4) to within 1 output LSB.
 * The per-temperature terms (computed once per temperature code, comp.c): the stream's
 * temperatures differ from sample to sample, so each sample recomputes them; a second state
 * fed every sample twice in a row (the second time from the kept terms) must give the same
 * bits as the first for every output and the stateless flags. */
#include <stdint.h>
#include <string.h>

#include "sc_comp_gen.h"
#include "sc/comp.h"
#include "sc/crc32c.h"
#include "sc/image.h"
#include "sc/le.h"
#include "sc_check.h"

int main(void);

#define GOLD_SETS 16
#define GOLD_SAMPLES 64

/* CRC-32C of all outputs (acc[3], gyr[3], flags as little-endian int32) of both paths. */
#define GOLD_CRC 0x6a8f8f82u

/* Set 0, samples 0 and 1, int16 path; set 1, sample 0, int32 path. */
static const int32_t gold_vec[3][7] = {
    {382431, -1846112, 383603, 4685373, -17746119, 9858140, 12},
    {563758, -1634584, 1072084, -416407, -17527297, 7969472, 9},
    {916624, -22589333, -8108032, -17314409, 1957468, 7753978, 0},
};

/* Set to 1 to print the vectors to store (after a deliberate change of the arithmetic). */
static const int sc_gold_generate = 0;

static double max_err_lsb;

/* SNR of the fixed-point outputs against the double reference, CMSIS-DSP style:
 * 10 log10(sum ref^2 / sum (fixed - ref)^2) over every unsaturated output, per triad. The floor
 * (measured 173 dB for the accelerometer and 174 dB (175 with G2) for the gyro on this data,
 * x86-64 and M4 alike; 167 and 174 dB before K2; the floor is 7 dB below the lower, i.e. losing
 * more than one bit of precision on average fails) catches a systematic loss of precision that the
 * 1-LSB bound alone would let through. */
#define GOLD_SNR_FLOOR_DB 160
static double sig_pow[2], err_pow[2];

/* floor(10 log10(ratio)) for ratio >= 1, without libm (the M4 build links none): whole decades,
 * then 1 dB steps (10^0.1). */
static int db_floor(double ratio) {
  int db = 0;
  while (ratio >= 10.0) {
    ratio /= 10.0;
    db += 10;
  }
  while (ratio >= 1.2589254117941673) {
    ratio /= 1.2589254117941673;
    db += 1;
  }
  return db;
}

/* |fixed - reference| in output LSB for one unsaturated sample. */
static void check_reference(const sc_cal_t *cal, const sc_q10_22_t fb[3], const sc_raw_sample_t *in,
                            const sc_comp_sample_t *out) {
  if ((out->flags & SC_FLAG_SATURATED) != 0u) return;
  sc_params_t p;
  sc_cal_to_params(cal, &p);
  for (int i = 0; i < 3; ++i) p.field_bias_rad_s[i] = sc_fix_to_double(fb[i], SC_Q10_22_FRAC);
  double ra[3], rg[3], a[3], w[3];
  for (int i = 0; i < 3; ++i) {
    ra[i] = (double)in->acc_lsb[i];
    rg[i] = (double)in->gyr_lsb[i];
  }
  const unsigned fl = sc_ref_compensate(&p, ra, rg, sc_fix_to_double(in->temp_degc, 16), a, w);
  /* The stateless flags agree with the reference; an input saturation is always an overload. */
  SC_CHECK((out->flags & (SC_FLAG_TEMP_CLAMPED | SC_FLAG_INPUT_SATURATED)) == fl);
  SC_CHECK((out->flags & SC_FLAG_INPUT_SATURATED) == 0u || (out->flags & SC_FLAG_OVERLOAD) != 0u);
  for (int i = 0; i < 3; ++i) {
    double ea = (double)out->acc_mps2[i] - a[i] * 1048576.0;
    double eg = (double)out->gyr_rad_s[i] - w[i] * 4194304.0;
    sig_pow[0] += a[i] * 1048576.0 * a[i] * 1048576.0;
    sig_pow[1] += w[i] * 4194304.0 * w[i] * 4194304.0;
    err_pow[0] += ea * ea;
    err_pow[1] += eg * eg;
    if (ea < 0) ea = -ea;
    if (eg < 0) eg = -eg;
    if (ea > max_err_lsb) max_err_lsb = ea;
    if (eg > max_err_lsb) max_err_lsb = eg;
    SC_CHECK(ea <= 1.0);
    SC_CHECK(eg <= 1.0);
  }
}

static uint32_t hash_out(uint32_t crc, const sc_comp_sample_t *o) {
  uint8_t b[28];
  for (int i = 0; i < 3; ++i) {
    sc_le_put32(b + 4 * i, sc_i32_to_u32(o->acc_mps2[i]));
    sc_le_put32(b + 12 + 4 * i, sc_i32_to_u32(o->gyr_rad_s[i]));
  }
  sc_le_put32(b + 24, o->flags);
  return sc_crc32c_update(crc, b, sizeof b);
}

static void check_vec(int k, const sc_comp_sample_t *o) {
  const int32_t got[7] = {o->acc_mps2[0],  o->acc_mps2[1],  o->acc_mps2[2],   o->gyr_rad_s[0],
                          o->gyr_rad_s[1], o->gyr_rad_s[2], (int32_t)o->flags};
  for (int i = 0; i < 7; ++i) SC_CHECK_EQ_U32(got[i], gold_vec[k][i]);
  if (sc_gold_generate) { /* generation mode: print the vector to store */
    sc_check_out("vec");
    for (int i = 0; i < 7; ++i) {
      sc_check_out(" ");
      sc_check_out_i64(got[i]);
    }
    sc_check_out("\n");
  }
}

/* One sample through either path. */
static void apply(sc_comp_t *c, int int32_path, const sc_raw_sample_t *in, sc_comp_sample_t *out) {
  if (int32_path) {
    sc_comp_apply(c, in, out);
    return;
  }
  sc_raw16_sample_t in16;
  for (int i = 0; i < 3; ++i) {
    in16.acc_lsb[i] = (int16_t)in->acc_lsb[i];
    in16.gyr_lsb[i] = (int16_t)in->gyr_lsb[i];
  }
  in16.temp_degc = in->temp_degc;
  sc_comp_apply16(c, &in16, out);
}

int main(void) {
  sc_gen_t g = {0x5C03601Dull};
  uint32_t crc = SC_CRC32C_INIT;
  unsigned saturated = 0, clamped = 0, input_sat = 0, held = 0;
  for (int set = 0; set < GOLD_SETS; ++set) {
    const int int32_path = set & 1;
    const unsigned bits = int32_path ? (unsigned)(17 + (set / 2) % 8) : 16u;
    sc_cal_t cal;
    sc_gen_cal(&g, bits, &cal);
    sc_q10_22_t fb[3];
    for (int i = 0; i < 3; ++i) fb[i] = sc_gen_mag(&g, 4u, 24u);
    sc_comp_t c, twice;
    SC_CHECK(sc_comp_init(&c, &cal, fb) == SC_OK);
    SC_CHECK(sc_comp_init(&twice, &cal, fb) == SC_OK);
    for (int k = 0; k < GOLD_SAMPLES; ++k) {
      sc_raw_sample_t in;
      sc_gen_sample(&g, bits, &in);
      if (int32_path && k % 16 == 15) in.acc_lsb[k % 3] = sc_gen_bits(&g, 31u);
      sc_comp_sample_t out, o1, o2;
      apply(&c, int32_path, &in, &out);
      apply(&twice, int32_path, &in, &o1);
      apply(&twice, int32_path, &in, &o2); /* the same temperature code: the kept terms */
      for (int i = 0; i < 3; ++i) {
        SC_CHECK(o1.acc_mps2[i] == out.acc_mps2[i] && o2.acc_mps2[i] == out.acc_mps2[i]);
        SC_CHECK(o1.gyr_rad_s[i] == out.gyr_rad_s[i] && o2.gyr_rad_s[i] == out.gyr_rad_s[i]);
      }
      const uint32_t stateless = SC_FLAG_TEMP_CLAMPED | SC_FLAG_SATURATED | SC_FLAG_INPUT_SATURATED;
      SC_CHECK((o2.flags & stateless) == (out.flags & stateless));
      crc = hash_out(crc, &out);
      if ((out.flags & SC_FLAG_SATURATED) != 0u) ++saturated;
      if ((out.flags & SC_FLAG_TEMP_CLAMPED) != 0u) ++clamped;
      if ((out.flags & SC_FLAG_INPUT_SATURATED) != 0u) ++input_sat;
      if ((out.flags & (SC_FLAG_OVERLOAD | SC_FLAG_INPUT_SATURATED)) == SC_FLAG_OVERLOAD) ++held;
      if (!int32_path || k % 16 != 15) check_reference(&cal, fb, &in, &out);
      if (set == 0 && k < 2) check_vec(k, &out);
      if (set == 1 && k == 0) check_vec(2, &out);
    }
    SC_CHECK(c.sample_count == GOLD_SAMPLES && twice.sample_count == 2 * GOLD_SAMPLES);
  }
  crc ^= SC_CRC32C_XOROUT;
  /* The data must exercise both flags, or the CRC would not cover those paths. */
  SC_CHECK(saturated > 0u);
  SC_CHECK(clamped > 0u);
  SC_CHECK(input_sat > 0u);
  SC_CHECK(held > 0u);
  sc_check_out("comp_golden: crc ");
  sc_check_out_hex32(crc);
  sc_check_out(", saturated ");
  sc_check_out_i64(saturated);
  sc_check_out(", clamped ");
  sc_check_out_i64(clamped);
  sc_check_out(", input saturated ");
  sc_check_out_i64(input_sat);
  sc_check_out(", held ");
  sc_check_out_i64(held);
  sc_check_out(", max error vs double reference (micro-LSB) ");
  sc_check_out_i64((int64_t)(max_err_lsb * 1e6));
  sc_check_out("\n");
  for (int t = 0; t < 2; ++t) {
    SC_CHECK(err_pow[t] > 0.0); /* the rounding error is never exactly zero over this data */
    const int snr_db = err_pow[t] > 0.0 ? db_floor(sig_pow[t] / err_pow[t]) : 0;
    sc_check_out(t == 0 ? "comp_golden: SNR acc (dB) " : "comp_golden: SNR gyr (dB) ");
    sc_check_out_i64(snr_db);
    sc_check_out(", floor ");
    sc_check_out_i64(GOLD_SNR_FLOOR_DB);
    sc_check_out("\n");
    SC_CHECK(snr_db >= GOLD_SNR_FLOOR_DB);
  }
  SC_CHECK_EQ_U32(crc, GOLD_CRC);
  return sc_check_report("comp_golden");
}
