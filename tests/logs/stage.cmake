# Autopilot log readers (PX4 ULog, ArduPilot DataFlash): errors and listings without PyPI; the
# cross-check against pyulog/pymavlink (venv in the build dir; exit 77 without PyPI outside CI,
# a failure under CI=true); the benchmark on generated 100 MB logs (bench target only).
add_test(NAME logs.errors
         COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/run_logs.sh errors $<TARGET_FILE:strapcal>
                 ${CMAKE_SOURCE_DIR}/tests/data/real ${CMAKE_BINARY_DIR}/logs_errors)
set_tests_properties(logs.errors PROPERTIES LABELS "cli;logs" TIMEOUT 300)
add_test(NAME logs.reference
         COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/run_logs.sh ref $<TARGET_FILE:strapcal>
                 ${CMAKE_SOURCE_DIR}/tests/data/real ${CMAKE_BINARY_DIR}/logs_ref)
set_tests_properties(logs.reference PROPERTIES LABELS "cli;logs;slow" TIMEOUT 900
                     SKIP_RETURN_CODE 77)
sc_add_bench(logs COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/run_logs.sh bench $<TARGET_FILE:strapcal>
             ${CMAKE_SOURCE_DIR}/tests/data/real ${CMAKE_BINARY_DIR}/logs_bench DEPENDS strapcal)
