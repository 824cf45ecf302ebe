# Thermal-ramp benchmark (tests/bench/bench_thermal.cpp): held-out residual over the noise floor
# and leg-difference honesty over seeds, and what a lag the firmware does not filter leaves.
add_executable(bench_prog_thermal ${CMAKE_SOURCE_DIR}/tests/bench/bench_thermal.cpp)
target_link_libraries(bench_prog_thermal PRIVATE sc_fit sc_sim)
sc_host_target(bench_prog_thermal)
sc_add_bench(thermal COMMAND bench_prog_thermal DEPENDS bench_prog_thermal)
