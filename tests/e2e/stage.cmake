# End to end: the README's main command in a fresh clone, with its table checked.
add_test(NAME e2e.main_job_fresh_clone
         COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/main_job.sh ${CMAKE_SOURCE_DIR})
set_tests_properties(e2e.main_job_fresh_clone PROPERTIES LABELS "e2e;slow" TIMEOUT 1800
                     RUN_SERIAL TRUE)
