# Allan deviation: comparison with the Python reference allantools and the speed benchmark.
# Both run tests/allan/run_ref.sh, which makes a venv with allantools + numpy in the build dir.
add_executable(allan_probe ${CMAKE_CURRENT_LIST_DIR}/allan_probe.cpp)
target_link_libraries(allan_probe PRIVATE sc_host)
sc_host_target(allan_probe)

# Exit 77 (no PyPI, not under CI) is a visible SKIP; with CI=true the script fails instead.
add_test(NAME allan.allantools_reference
         COMMAND sh ${CMAKE_CURRENT_LIST_DIR}/run_ref.sh compare $<TARGET_FILE:allan_probe>
                 ${CMAKE_BINARY_DIR}/allan_ref)
set_tests_properties(allan.allantools_reference PROPERTIES LABELS "allan;slow" TIMEOUT 600
                     SKIP_RETURN_CODE 77)

sc_add_bench(allan COMMAND sh ${CMAKE_CURRENT_LIST_DIR}/run_ref.sh bench
             $<TARGET_FILE:allan_probe> ${CMAKE_BINARY_DIR}/allan_ref DEPENDS allan_probe)

# The commands end to end (simulate -> allan -> export), a few seconds.
add_test(NAME allan.cli_allan_export
         COMMAND sh ${CMAKE_CURRENT_LIST_DIR}/cli_allan_export.sh $<TARGET_FILE:strapcal>
                 ${CMAKE_BINARY_DIR}/allan_cli)
set_tests_properties(allan.cli_allan_export PROPERTIES LABELS "allan;cli" TIMEOUT 120)
