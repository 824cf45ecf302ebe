# Host benchmarks (`cmake --build --preset host --target bench`). Each tests/bench/bench_<name>.cpp
# is one program printing `BENCH <name> <value> [unit]` lines; register it with one line below.
# The programs may include the test helpers of tests/unit (flash emulator, simulators).
function(sc_bench_program name)
  add_executable(bench_prog_${name} ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/bench_${name}.cpp)
  target_link_libraries(bench_prog_${name} PRIVATE sc_host)
  target_include_directories(bench_prog_${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests/unit)
  target_compile_definitions(bench_prog_${name} PRIVATE SC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  sc_host_target(bench_prog_${name})
  sc_add_bench(${name} COMMAND bench_prog_${name} DEPENDS bench_prog_${name})
endfunction()

sc_bench_program(store) # power cuts at every step, random cut storms, endurance
sc_bench_program(field) # zero-rate / reversal statistics and Earth-rate residuals
sc_bench_program(real) # the fit on tests/data/real and on the handheld plan
sc_bench_program(fit_sweep) # fit across plans x options x seeds, checked on a second session
sc_bench_program(segment) # the detector against the simulator's true rests; the fit's direction figure against them
sc_bench_program(guide) # one refresh of the record --guide view at 1 kHz; the worker update
sc_bench_program(k2) # accelerometer K2: normalised error over seeds, check without it
# Functions over 150 lines and files over 600 lines in host/src and the Linux port (issue 28).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
sc_add_bench(code_size COMMAND Python3::Interpreter ${CMAKE_CURRENT_LIST_DIR}/code_size.py
                               ${CMAKE_SOURCE_DIR} --list)
# Process CPU of `strapcal fit` run as a child, start-up included (issue 30 item 1).
sc_add_bench(fit_cpu COMMAND Python3::Interpreter ${CMAKE_CURRENT_LIST_DIR}/bench_fit_cpu.py
                             $<TARGET_FILE:strapcal> ${CMAKE_SOURCE_DIR} DEPENDS strapcal)
