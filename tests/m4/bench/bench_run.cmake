# Run the compensation benchmark ELFs under qemu-system-arm with the instruction-count plugin and
# print the compensation's BENCH lines. Arguments: PLUGIN, FIXED_ELF, FLOAT_ELF, COMP_OBJ,
# INSNS_BUDGET and FLASH_BUDGET (cmake/budgets.cmake: both per-sample paths of the usual sample
# must hold the first, comp.c's object the second).
# Plugin lines: "sc_insn_count <region> <instructions from sc_bench_begin to sc_bench_end>".
# Region 0 of each ELF is empty; its count (the markers' own cost) is subtracted.

function(run_elf elf outvar)
  execute_process(
    COMMAND timeout 300 qemu-system-arm -M netduinoplus2 -nographic -monitor none -serial none
            -semihosting-config enable=on,target=native -plugin ${PLUGIN} -d plugin
            -kernel ${elf}
    OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "bench: ${elf} exited with ${rc}\n${out}${err}")
  endif()
  set(${outvar} "${out}\n${err}" PARENT_SCOPE)
endfunction()

function(region text k outvar)
  string(REGEX MATCH "sc_insn_count ${k} ([0-9]+)" m "${text}")
  if(NOT m)
    message(FATAL_ERROR "bench: no count for region ${k}:\n${text}")
  endif()
  set(${outvar} ${CMAKE_MATCH_1} PARENT_SCOPE)
endfunction()

macro(bench line)
  execute_process(COMMAND ${CMAKE_COMMAND} -E echo "${line}")
endmacro()

run_elf(${FIXED_ELF} fixed)
run_elf(${FLOAT_ELF} flt)
region("${fixed}" 0 f0)
foreach(k RANGE 1 7)
  region("${fixed}" ${k} fk)
  math(EXPR n${k} "${fk} - ${f0}")
endforeach()
region("${flt}" 0 g0)
region("${flt}" 1 g1)
math(EXPR nflt "${g1} - ${g0}")
math(EXPR ratio_x100 "(${n1} * 100 + ${nflt} / 2) / ${nflt}")

# Sanity: the float yardstick computes the same sample (to float32 precision).
string(REGEX MATCH "fixed_out ([-0-9 ]+)" mf "${fixed}")
string(REGEX MATCH "float_out ([-0-9 ]+)" mg "${flt}")
if(NOT mf OR NOT mg)
  message(FATAL_ERROR "bench: missing outputs\n${fixed}\n${flt}")
endif()
string(REPLACE " " ";" vf "${CMAKE_MATCH_1}")
string(REGEX MATCH "float_out ([-0-9 ]+)" mg "${flt}")
string(REPLACE " " ";" vg "${CMAKE_MATCH_1}")
foreach(i RANGE 0 5)
  list(GET vf ${i} a)
  list(GET vg ${i} b)
  math(EXPR d "${a} - ${b}")
  if(d LESS 0)
    math(EXPR d "-${d}")
  endif()
  if(a LESS 0)
    math(EXPR a "-${a}")
  endif()
  math(EXPR tol "${a} / 100000 + 256")  # 1e-5 relative + 256 LSB: float32 has 24 bits
  if(d GREATER tol)
    message(FATAL_ERROR "bench: float yardstick disagrees with the fixed-point output (${vf} vs ${vg})")
  endif()
endforeach()

execute_process(COMMAND arm-none-eabi-size ${COMP_OBJ} OUTPUT_VARIABLE sz RESULT_VARIABLE rc)
string(REGEX MATCH "\n *([0-9]+)[ \t]+([0-9]+)[ \t]+([0-9]+)" m "${sz}")
if(NOT rc EQUAL 0 OR NOT m)
  message(FATAL_ERROR "bench: arm-none-eabi-size ${COMP_OBJ} failed: ${sz}")
endif()
math(EXPR flash "${CMAKE_MATCH_1} + ${CMAKE_MATCH_2}")  # text (incl. rodata) + data

# The whole per-sample path (bench_comp.c regions): compensation + overload, every term.
bench("BENCH fw_sample_path_insns ${n1} insns")
bench("BENCH fw_sample_path_insns_int32 ${n2} insns")
bench("BENCH fw_sample_path_insns_temp_change ${n3} insns")
bench("BENCH fw_sample_path_insns_int32_temp_change ${n4} insns")
bench("BENCH fw_comp_insns_per_sample_int32 ${n5} insns")
bench("BENCH fw_comp_insns_per_sample_saturating ${n6} insns")
bench("BENCH fw_comp_insns_per_sample_in_hold ${n7} insns")
bench("BENCH fw_comp_float_insns_per_sample ${nflt} insns")
math(EXPR rint "${ratio_x100} / 100")
math(EXPR rfrac "${ratio_x100} % 100")
if(rfrac LESS 10)
  set(rfrac "0${rfrac}")
endif()
bench("BENCH fw_comp_fixed_to_float_ratio ${rint}.${rfrac}")
string(REGEX MATCHALL "BENCH [a-z0-9_]+ [^\n]*" guest "${fixed}")
foreach(l ${guest})
  bench("${l}")
endforeach()
bench("BENCH fw_core_flash_bytes ${flash} bytes")
foreach(k 1 2)
  if(INSNS_BUDGET AND n${k} GREATER INSNS_BUDGET)
    message(FATAL_ERROR "bench: ${n${k}} instructions per sample (region ${k}), budget "
                        "${INSNS_BUDGET} (cmake/budgets.cmake)")
  endif()
endforeach()
if(FLASH_BUDGET AND flash GREATER FLASH_BUDGET)
  message(FATAL_ERROR "bench: comp.c takes ${flash} bytes of flash, budget ${FLASH_BUDGET} "
                      "(cmake/budgets.cmake)")
endif()

# Stack of the two entry points, from GCC's -fstack-usage of comp.c (firmware/core's cross
# build): each inlines the whole chain and calls, one at a time, sc_comp_temperature (a new
# temperature code) and sc_comp_rare (a saturated or clamped sample, the overload hold), which
# call nothing. Any other out-of-line function would change that sum: refuse then.
string(REGEX REPLACE "\\.obj$" ".su" su_file "${COMP_OBJ}")
file(STRINGS "${su_file}" su_lines)
foreach(l ${su_lines})
  if(NOT l MATCHES ":([a-z0-9_]+)\t([0-9]+)\t([a-z,]+)$")
    message(FATAL_ERROR "bench: unexpected line in ${su_file}: ${l}")
  endif()
  if(NOT CMAKE_MATCH_3 STREQUAL "static")
    message(FATAL_ERROR "bench: ${CMAKE_MATCH_1} has a ${CMAKE_MATCH_3} stack frame")
  endif()
  set(su_${CMAKE_MATCH_1} ${CMAKE_MATCH_2})
  if(NOT CMAKE_MATCH_1 MATCHES
     "^sc_comp_(apply16|apply|temperature|rare|init|set_field_bias|supports|set_rate)$")
    message(FATAL_ERROR "bench: comp.c has a new out-of-line function ${CMAKE_MATCH_1}: "
                        "check the stack sums below")
  endif()
endforeach()
foreach(f apply16 apply temperature rare)
  if(NOT DEFINED su_sc_comp_${f})
    message(FATAL_ERROR "bench: ${su_file} lacks sc_comp_${f}")
  endif()
endforeach()
set(callee ${su_sc_comp_temperature})
if(su_sc_comp_rare GREATER callee)
  set(callee ${su_sc_comp_rare})
endif()
math(EXPR stack16 "${su_sc_comp_apply16} + ${callee}")
math(EXPR stack32 "${su_sc_comp_apply} + ${callee}")
bench("BENCH fw_comp_apply16_stack_bytes ${stack16} bytes")
bench("BENCH fw_comp_apply_stack_bytes ${stack32} bytes")
