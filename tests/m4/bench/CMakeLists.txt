# Cortex-M4 benchmark of the fixed-point compensation, run by the `bench` target:
#   cmake --build --preset cortex-m4 --target bench
# Two bare-metal ELFs run under qemu-system-arm with an instruction-counting TCG plugin:
#   m4_bench_comp        the firmware's fixed-point code (soft-float ABI, sc_fw_core as built)
#   m4_bench_comp_float  a float32 implementation of the same model, hard FPU (fpv4-sp-d16)
# bench_run.cmake turns the plugin's counts, the guest's output and the size of comp.c's
# object into the BENCH lines.

include(budgets)
sc_m4_executable(m4_bench_comp bench_comp.c)
target_include_directories(m4_bench_comp PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                                                 ${CMAKE_SOURCE_DIR}/tests/portable)
target_link_libraries(m4_bench_comp PRIVATE sc_fw_core sc_common)
# The float yardstick (hard-float ABI) lives in float/: that directory drops the toolchain's
# -mfloat-abi=soft from CMAKE_C_FLAGS, which would otherwise select the soft-float multilib.
add_subdirectory(float)

# The plugin is a host shared object: built by the host gcc with a custom command, so the cross
# configuration is not involved.
set(SC_PLUGIN ${CMAKE_CURRENT_BINARY_DIR}/libsc_insn_count.so)
add_custom_command(
  OUTPUT ${SC_PLUGIN}
  COMMAND gcc -shared -fPIC -O2 -Wall -Wextra -Werror -o ${SC_PLUGIN}
          ${CMAKE_CURRENT_SOURCE_DIR}/sc_insn_count.c
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sc_insn_count.c
  COMMENT "Building the QEMU instruction-count plugin with the host gcc" VERBATIM)
add_custom_target(sc_insn_count_plugin DEPENDS ${SC_PLUGIN})

sc_add_bench(
  fw_comp
  COMMAND ${CMAKE_COMMAND} -DPLUGIN=${SC_PLUGIN} -DFIXED_ELF=$<TARGET_FILE:m4_bench_comp>
          -DFLOAT_ELF=$<TARGET_FILE:m4_bench_comp_float>
          -DCOMP_OBJ=${CMAKE_BINARY_DIR}/firmware/core/CMakeFiles/sc_fw_core.dir/src/comp.c.obj
          -DINSNS_BUDGET=${SC_FW_COMP_INSNS_BUDGET}
          -DFLASH_BUDGET=${SC_FW_CORE_FLASH_BUDGET_BYTES}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/bench_run.cmake
  DEPENDS m4_bench_comp m4_bench_comp_float sc_insn_count_plugin)

# The DroneCAN node's flash and RAM on the Cortex-M4 (issue 29).
add_library(m4_dcan_ram_probe OBJECT dcan_ram_probe.c)
target_link_libraries(m4_dcan_ram_probe PRIVATE sc_fw_core)
# device_dcan.c as it is with the node built in (the image leaves it out: SC_FW_DRONECAN).
add_library(m4_dcan_glue OBJECT ${CMAKE_SOURCE_DIR}/firmware/core/src/device_dcan.c)
target_link_libraries(m4_dcan_glue PRIVATE sc_fw_core)
target_compile_definitions(m4_dcan_glue PRIVATE SC_FW_DRONECAN=1)
target_compile_options(m4_dcan_glue PRIVATE -Os -ffreestanding) # as in sc_fw_core (cold code)
sc_add_bench(
  fw_dronecan
  COMMAND ${CMAKE_COMMAND} -DOBJ_DIR=${CMAKE_BINARY_DIR}/firmware/core/CMakeFiles/sc_fw_core.dir/src
          -DGLUE_OBJ=$<TARGET_OBJECTS:m4_dcan_glue>
          -DPROBE_OBJ=$<TARGET_OBJECTS:m4_dcan_ram_probe> -DFW_ELF=$<TARGET_FILE:strapcal-fw>
          -P ${CMAKE_CURRENT_SOURCE_DIR}/dronecan_size.cmake
  DEPENDS m4_dcan_ram_probe m4_dcan_glue strapcal-fw sc_fw_core)
