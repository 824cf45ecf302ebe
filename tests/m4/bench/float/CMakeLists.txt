# The float32 yardstick of the compensation benchmark: hard-float ABI on the M4F's FPU. The
# toolchain's -mfloat-abi=soft is removed for this directory only (directory-scoped variable), so
# the compiler driver picks the thumb/v7e-m+fp/hard multilib of libgcc and newlib.
string(REPLACE "-mfloat-abi=soft" "" CMAKE_C_FLAGS "${CMAKE_C_FLAGS}")
set(SC_BENCH_HARD_FP -mfloat-abi=hard -mfpu=fpv4-sp-d16)
set(src ${CMAKE_CURRENT_SOURCE_DIR}/..)
# sc_m4_rt.c is compiled again here: with __ARM_FP defined it enables CP10/CP11 at reset.
add_executable(m4_bench_comp_float ${src}/bench_comp_float.c ${src}/comp_float.c
                                   ${CMAKE_SOURCE_DIR}/firmware/port/cortex-m4/sc_m4_rt.c)
set_target_properties(m4_bench_comp_float PROPERTIES SUFFIX ".elf")
target_include_directories(
  m4_bench_comp_float PRIVATE ${src} ${CMAKE_SOURCE_DIR}/tests/portable
                              ${CMAKE_SOURCE_DIR}/firmware/port/cortex-m4
                              ${CMAKE_SOURCE_DIR}/common/include
                              ${CMAKE_SOURCE_DIR}/firmware/core/include)
# No firmware core here: the generator's sets have G2 = 0, as the default build's (sc_comp_gen.h).
target_compile_options(m4_bench_comp_float PRIVATE ${SC_BENCH_HARD_FP} -O2 -ffreestanding
                                                   -ffp-contract=fast ${SC_WARN_C})
target_link_options(m4_bench_comp_float PRIVATE ${SC_BENCH_HARD_FP} -nostartfiles --specs=nano.specs
                    -T${CMAKE_SOURCE_DIR}/firmware/port/cortex-m4/stm32f405.ld)
