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

# ---- Cortex-M4 compensation benchmark, registered with sc_add_bench ----
add_subdirectory(bench)
# ---- end h1 ----
