# Protocol end to end over the simulator bus: strapcal (CLI + host library) against
# strapcal-device, and the flash benchmark (frames on the bus vs the ISO-TP minimum, time).
add_executable(test_proto_e2e ${CMAKE_CURRENT_LIST_DIR}/test_proto_e2e.cpp)
target_link_libraries(test_proto_e2e PRIVATE sc_host GTest::gtest GTest::gtest_main)
target_include_directories(test_proto_e2e PRIVATE ${CMAKE_CURRENT_LIST_DIR})
target_compile_definitions(test_proto_e2e PRIVATE SC_STRAPCAL_EXE="$<TARGET_FILE:strapcal>"
                                                  SC_DEVICE_EXE="$<TARGET_FILE:strapcal-device>")
add_dependencies(test_proto_e2e strapcal strapcal-device)
sc_host_target(test_proto_e2e)
gtest_discover_tests(test_proto_e2e DISCOVERY_TIMEOUT 60 TEST_PREFIX "proto."
                     PROPERTIES LABELS "proto;e2e" TIMEOUT 120)

add_executable(proto_bench_flash ${CMAKE_CURRENT_LIST_DIR}/bench_flash.cpp)
target_link_libraries(proto_bench_flash PRIVATE sc_host)
target_include_directories(proto_bench_flash PRIVATE ${CMAKE_CURRENT_LIST_DIR})
target_compile_definitions(proto_bench_flash PRIVATE SC_STRAPCAL_EXE="$<TARGET_FILE:strapcal>"
                                               SC_DEVICE_EXE="$<TARGET_FILE:strapcal-device>")
add_dependencies(proto_bench_flash strapcal strapcal-device)
sc_host_target(proto_bench_flash)
sc_add_bench(flash COMMAND proto_bench_flash DEPENDS proto_bench_flash strapcal strapcal-device)
