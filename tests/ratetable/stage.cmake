# Rate-table stage: the side-by-side benchmark (rate table against hand turns on the same
# simulated units) and the CLI test of simulate --plan rate-table, fit and check.
add_executable(bench_prog_rate_table ${CMAKE_SOURCE_DIR}/tests/bench/bench_rate_table.cpp)
target_link_libraries(bench_prog_rate_table PRIVATE sc_host)
target_include_directories(bench_prog_rate_table PRIVATE ${CMAKE_SOURCE_DIR}/tests/unit)
sc_host_target(bench_prog_rate_table)
sc_add_bench(rate_table COMMAND bench_prog_rate_table DEPENDS bench_prog_rate_table)

add_test(NAME cli.rate_table
         COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/rate_table_cli.sh $<TARGET_FILE:strapcal>)
set_tests_properties(cli.rate_table PROPERTIES LABELS "cli")
