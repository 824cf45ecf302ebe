# Fit-engine benchmark (tests/bench/bench_fit.cpp): uncertainty honesty over seeds, efficiency
# against the Cramer-Rao bound, speed and memory on a 1-hour 1 kHz thermal session.
add_executable(bench_prog_fit ${CMAKE_SOURCE_DIR}/tests/bench/bench_fit.cpp)
target_link_libraries(bench_prog_fit PRIVATE sc_host)
sc_host_target(bench_prog_fit)
sc_add_bench(fit COMMAND bench_prog_fit DEPENDS bench_prog_fit)
