# The compensation tests again against the other build of comp.c (SC_COMP_GSENS2 toggled,
# firmware/core's sc_fw_comp_alt): the golden vectors (their own stored values) and the
# accuracy run, so that both builds are held to the 1-LSB bound, and the refusal of G2 by the
# build without it is tested in whichever build is the default. The object library's comp.c
# takes precedence over the one in sc_fw_core's archive.
add_executable(native_test_comp_golden_alt ${CMAKE_SOURCE_DIR}/tests/portable/test_comp_golden.c
                                           ${CMAKE_SOURCE_DIR}/tests/portable/sc_check.c
                                           ${CMAKE_SOURCE_DIR}/tests/portable/sc_check_host.c
                                           $<TARGET_OBJECTS:sc_fw_comp_alt>)
target_include_directories(native_test_comp_golden_alt PRIVATE ${CMAKE_SOURCE_DIR}/tests/portable)
target_link_libraries(native_test_comp_golden_alt PRIVATE sc_fw_core sc_common)
target_compile_options(native_test_comp_golden_alt PRIVATE ${SC_WARN_C})
add_test(NAME native.test_comp_golden_alt COMMAND native_test_comp_golden_alt)
set_tests_properties(native.test_comp_golden_alt PROPERTIES LABELS "portable")

add_executable(test_comp_accuracy_alt ${CMAKE_SOURCE_DIR}/tests/unit/test_comp_accuracy.cpp
                                      $<TARGET_OBJECTS:sc_fw_comp_alt>)
target_link_libraries(test_comp_accuracy_alt PRIVATE sc_common sc_fw_core GTest::gtest
                                                     GTest::gtest_main)
sc_host_target(test_comp_accuracy_alt)
gtest_discover_tests(test_comp_accuracy_alt TEST_PREFIX "alt." DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS "unit")
# What each build must do with G2 (test_comp_accuracy.cpp, CompBuild).
if(SC_COMP_GSENS2)
  target_compile_definitions(test_comp_accuracy PRIVATE SC_TEST_EXPECT_GSENS2=1)
  target_compile_definitions(test_comp_accuracy_alt PRIVATE SC_TEST_EXPECT_GSENS2=0)
else()
  target_compile_definitions(test_comp_accuracy PRIVATE SC_TEST_EXPECT_GSENS2=0)
  target_compile_definitions(test_comp_accuracy_alt PRIVATE SC_TEST_EXPECT_GSENS2=1)
endif()
