# Native tests. GoogleTest for the host and for C code through extern "C"; the portable C
# tests (tests/portable) run here natively and in tests/m4 on the emulated Cortex-M4.
find_package(GTest REQUIRED)
include(GoogleTest)

# Each tests/unit/test_*.cpp is its own executable, so one module's test cannot hide another's.
file(GLOB SC_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/test_*.cpp)
foreach(src ${SC_UNIT_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE sc_host GTest::gtest GTest::gtest_main GTest::gmock)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/unit)
  target_compile_definitions(${name} PRIVATE SC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  target_compile_definitions(${name} PRIVATE SC_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  sc_host_target(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit")
endforeach()

include(${CMAKE_CURRENT_SOURCE_DIR}/portable/CMakeLists.txt)
foreach(src ${SC_PORTABLE_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(native_${name} ${src} portable/sc_check.c portable/sc_check_host.c)
  target_include_directories(native_${name} PRIVATE portable)
  target_link_libraries(native_${name} PRIVATE sc_fw_core sc_common)
  target_compile_options(native_${name} PRIVATE ${SC_WARN_C})
  add_test(NAME native.${name} COMMAND native_${name})
  set_tests_properties(native.${name} PROPERTIES LABELS "portable")
endforeach()

# Further stages (CLI, protocol end to end, VM, fuzz, e2e) register here.
file(GLOB SC_TEST_STAGES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/stage.cmake)
foreach(stage ${SC_TEST_STAGES})
  include(${stage})
endforeach()
