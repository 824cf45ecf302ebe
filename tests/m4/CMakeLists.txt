# Tests on the emulated Cortex-M4: the portable C tests, run by ctest through qemu-system-arm
# (CMAKE_CROSSCOMPILING_EMULATOR). Exit status = number of failed checks.
include(${CMAKE_SOURCE_DIR}/tests/portable/CMakeLists.txt)
foreach(src ${SC_PORTABLE_TESTS})
  get_filename_component(name ${src} NAME_WE)
  sc_m4_executable(m4_${name} ${src} ${CMAKE_SOURCE_DIR}/tests/portable/sc_check.c
                   ${CMAKE_SOURCE_DIR}/tests/portable/sc_check_m4.c)
  target_include_directories(m4_${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests/portable)
  target_link_libraries(m4_${name} PRIVATE sc_fw_core sc_common)
  add_test(NAME m4.${name} COMMAND m4_${name})
  set_tests_properties(m4.${name} PROPERTIES LABELS "m4" TIMEOUT 300)
endforeach()

# The golden vectors against the other build of comp.c (tests/comp_alt/stage.cmake natively).
sc_m4_executable(m4_test_comp_golden_alt ${CMAKE_SOURCE_DIR}/tests/portable/test_comp_golden.c
                 ${CMAKE_SOURCE_DIR}/tests/portable/sc_check.c
                 ${CMAKE_SOURCE_DIR}/tests/portable/sc_check_m4.c $<TARGET_OBJECTS:sc_fw_comp_alt>)
target_include_directories(m4_test_comp_golden_alt PRIVATE ${CMAKE_SOURCE_DIR}/tests/portable)
target_link_libraries(m4_test_comp_golden_alt PRIVATE sc_fw_core sc_common)
add_test(NAME m4.test_comp_golden_alt COMMAND m4_test_comp_golden_alt)
set_tests_properties(m4.test_comp_golden_alt PROPERTIES LABELS "m4" TIMEOUT 300)

# ---- Cortex-M4 compensation benchmark, registered with sc_add_bench ----
add_subdirectory(bench)
# ---- end h1 ----
