# The HTML report in a real browser: a sample report from simulated sessions (report_sample),
# opened in headless Chromium; every plot must render and the screenshot must not be blank.
# The screenshot stays in <build>/report_check/report.png as the test's artifact.
add_executable(report_sample ${CMAKE_CURRENT_LIST_DIR}/report_sample.cpp)
target_link_libraries(report_sample PRIVATE sc_host)
sc_host_target(report_sample)

# Exit 77 = no Chromium and no way to install it (not root / no apt, not under CI): a visible
# SKIP. With CI=true a missing browser fails.
add_test(NAME report.chromium
         COMMAND sh ${CMAKE_CURRENT_LIST_DIR}/check_report.sh $<TARGET_FILE:report_sample>
                 ${CMAKE_BINARY_DIR}/report_check)
set_tests_properties(report.chromium PROPERTIES LABELS "report;slow" TIMEOUT 600
                     SKIP_RETURN_CODE 77)
