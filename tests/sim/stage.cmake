# Simulator stage: the speed benchmark of the simulator and the session CSV reader/writer, and
# the CLI test of `strapcal simulate`.
add_executable(sim_bench ${CMAKE_CURRENT_LIST_DIR}/sim_bench.cpp)
target_link_libraries(sim_bench PRIVATE sc_host)
sc_host_target(sim_bench)
sc_add_bench(sim COMMAND sim_bench ${CMAKE_BINARY_DIR} DEPENDS sim_bench)

add_test(NAME cli.simulate
         COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/simulate_cli.sh $<TARGET_FILE:strapcal>)
set_tests_properties(cli.simulate PROPERTIES LABELS "cli")
