/* strapcal — region markers for the instruction-counting QEMU plugin (sc_insn_count.c): the
 * plugin counts the guest instructions executed from the entry of sc_bench_begin to the entry
 * of sc_bench_end. The functions are empty but not inlinable and clobber memory, so the code
 * measured between them cannot move across them. */
#ifndef SC_BENCH_MARKS_H
#define SC_BENCH_MARKS_H

__attribute__((noinline, used)) void sc_bench_begin(void);
__attribute__((noinline, used)) void sc_bench_end(void);

#define SC_BENCH_MARKS_DEFINE                                                                      \
  __attribute__((noinline, used)) void sc_bench_begin(void) { __asm__ volatile("" ::: "memory"); } \
  __attribute__((noinline, used)) void sc_bench_end(void) { __asm__ volatile("" ::: "memory"); }

#endif /* SC_BENCH_MARKS_H */
