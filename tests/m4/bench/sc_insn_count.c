/* strapcal — a QEMU TCG plugin that counts the guest instructions executed between marker
 * functions (tests/m4/bench). Built with the host gcc as a shared object and loaded by
 * `qemu-system-arm -plugin libsc_insn_count.so`.
 *
 * Debian's QEMU 7.2 loads plugins but ships no qemu-plugin.h, so the few functions of the
 * stable plugin API (QEMU_PLUGIN_VERSION 1, docs/devel/tcg-plugins.rst of QEMU 7.2) used here
 * are declared below by hand, with the signatures of that API.
 *
 * Every translated instruction gets an inline 64-bit add to `insns` (exact: no sampling). The
 * first instruction of `sc_bench_begin` snapshots the counter; the first instruction of
 * `sc_bench_end` prints "sc_insn_count <k> <delta>" (k counts the regions from 0). The fixed
 * cost of the two marker calls is measured by the guest as an empty region and subtracted by
 * the driver script (bench.cmake). */
#include <inttypes.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

typedef uint64_t qemu_plugin_id_t;
struct qemu_plugin_tb;
struct qemu_plugin_insn;
typedef struct qemu_info_t qemu_info_t;
enum qemu_plugin_cb_flags { QEMU_PLUGIN_CB_NO_REGS, QEMU_PLUGIN_CB_R_REGS, QEMU_PLUGIN_CB_RW_REGS };
enum qemu_plugin_op { QEMU_PLUGIN_INLINE_ADD_U64 };
typedef void (*qemu_plugin_vcpu_tb_trans_cb_t)(qemu_plugin_id_t id, struct qemu_plugin_tb *tb);
typedef void (*qemu_plugin_vcpu_udata_cb_t)(unsigned int vcpu_index, void *userdata);
typedef void (*qemu_plugin_udata_cb_t)(qemu_plugin_id_t id, void *userdata);

#define SC_PLUGIN_EXPORT __attribute__((visibility("default")))

extern void qemu_plugin_register_vcpu_tb_trans_cb(qemu_plugin_id_t id,
                                                  qemu_plugin_vcpu_tb_trans_cb_t cb);
extern size_t qemu_plugin_tb_n_insns(const struct qemu_plugin_tb *tb);
extern struct qemu_plugin_insn *qemu_plugin_tb_get_insn(const struct qemu_plugin_tb *tb,
                                                        size_t idx);
extern uint64_t qemu_plugin_insn_vaddr(const struct qemu_plugin_insn *insn);
extern const char *qemu_plugin_insn_symbol(const struct qemu_plugin_insn *insn);
extern void qemu_plugin_register_vcpu_insn_exec_cb(struct qemu_plugin_insn *insn,
                                                   qemu_plugin_vcpu_udata_cb_t cb,
                                                   enum qemu_plugin_cb_flags flags, void *userdata);
extern void qemu_plugin_register_vcpu_insn_exec_inline(struct qemu_plugin_insn *insn,
                                                       enum qemu_plugin_op op, void *ptr,
                                                       uint64_t imm);
extern void qemu_plugin_outs(const char *string);

SC_PLUGIN_EXPORT int qemu_plugin_version = 1;

static uint64_t insns;  /* instructions executed so far (single vCPU) */
static uint64_t mark;   /* value of insns at the last sc_bench_begin */
static unsigned region; /* regions closed so far */

static void on_begin(unsigned int vcpu, void *udata) {
  (void)vcpu;
  (void)udata;
  mark = insns;
}

static void on_end(unsigned int vcpu, void *udata) {
  (void)vcpu;
  (void)udata;
  char line[96];
  snprintf(line, sizeof line, "sc_insn_count %u %" PRIu64 "\n", region++, insns - mark);
  qemu_plugin_outs(line);
}

/* Marker = the instruction at the start of the symbol (the symbol name is reported for every
 * instruction of the function; only the one at its lowest address of the first translation
 * matters, so remember the entry address on first sight). */
static uint64_t begin_pc = UINT64_MAX, end_pc = UINT64_MAX;

static void on_tb(qemu_plugin_id_t id, struct qemu_plugin_tb *tb) {
  (void)id;
  const size_t n = qemu_plugin_tb_n_insns(tb);
  for (size_t i = 0; i < n; ++i) {
    struct qemu_plugin_insn *insn = qemu_plugin_tb_get_insn(tb, i);
    qemu_plugin_register_vcpu_insn_exec_inline(insn, QEMU_PLUGIN_INLINE_ADD_U64, &insns, 1);
    const uint64_t pc = qemu_plugin_insn_vaddr(insn);
    const char *sym = qemu_plugin_insn_symbol(insn);
    if (sym != NULL && begin_pc == UINT64_MAX && strcmp(sym, "sc_bench_begin") == 0) begin_pc = pc;
    if (sym != NULL && end_pc == UINT64_MAX && strcmp(sym, "sc_bench_end") == 0) end_pc = pc;
    if (pc == begin_pc)
      qemu_plugin_register_vcpu_insn_exec_cb(insn, on_begin, QEMU_PLUGIN_CB_NO_REGS, NULL);
    if (pc == end_pc)
      qemu_plugin_register_vcpu_insn_exec_cb(insn, on_end, QEMU_PLUGIN_CB_NO_REGS, NULL);
  }
}

SC_PLUGIN_EXPORT int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t *info, int argc,
                                         char **argv);
SC_PLUGIN_EXPORT int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t *info, int argc,
                                         char **argv) {
  (void)info;
  (void)argc;
  (void)argv;
  qemu_plugin_register_vcpu_tb_trans_cb(id, on_tb);
  return 0;
}
