# The calibration database (host/src/db, docs/db.md): the same suite on SQLite and on a
# throwaway PostgreSQL server (schema migrations, 8 concurrent writers, a writer killed inside
# its transaction), the CLI (fit/check --db, db history/check/repeatability, batch), and the
# benchmarks db_insert_ms (both back ends) and batch_units_per_hour.
add_executable(db_writer ${CMAKE_CURRENT_LIST_DIR}/db_writer.cpp)
target_link_libraries(db_writer PRIVATE sc_db)
sc_host_target(db_writer)

foreach(backend sqlite postgresql)
  add_test(NAME db.${backend}_suite
           COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/suite.sh $<TARGET_FILE:db_writer> ${backend})
  set_tests_properties(db.${backend}_suite PROPERTIES LABELS "db" TIMEOUT 600
                       SKIP_RETURN_CODE 77)
endforeach()
sc_add_bench(db_insert
             COMMAND bash -c "bash ${CMAKE_CURRENT_LIST_DIR}/suite.sh $<TARGET_FILE:db_writer> sqlite bench && bash ${CMAKE_CURRENT_LIST_DIR}/suite.sh $<TARGET_FILE:db_writer> postgresql bench"
             DEPENDS db_writer)

add_test(NAME db.cli COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/cli_db.sh $<TARGET_FILE:strapcal>)
set_tests_properties(db.cli PROPERTIES LABELS "db;cli" TIMEOUT 900)
add_test(NAME db.defects COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/db_defects.sh $<TARGET_FILE:strapcal>)
set_tests_properties(db.defects PROPERTIES LABELS "db;cli" TIMEOUT 300)
add_test(NAME db.batch COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/batch.sh $<TARGET_FILE:strapcal>)
set_tests_properties(db.batch PROPERTIES LABELS "db;cli" TIMEOUT 900)
sc_add_bench(batch COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/batch.sh $<TARGET_FILE:strapcal> bench 20
             DEPENDS strapcal)
add_test(NAME db.repeatability_sim
         COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/repeat.sh $<TARGET_FILE:strapcal> 12)
set_tests_properties(db.repeatability_sim PROPERTIES LABELS "db;cli" TIMEOUT 1200)
add_test(NAME db.repeatability_real
         COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/repeat_real.sh $<TARGET_FILE:strapcal>
                 ${CMAKE_SOURCE_DIR}/tests/data/real)
set_tests_properties(db.repeatability_real PROPERTIES LABELS "db;cli" TIMEOUT 600)
add_test(NAME db.device
         COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/device_db.sh $<TARGET_FILE:strapcal>
                 $<TARGET_FILE:strapcal-device>)
set_tests_properties(db.device PROPERTIES LABELS "db;cli" TIMEOUT 600)
add_test(NAME db.cli_postgresql
         COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/pg_server.sh bash ${CMAKE_CURRENT_LIST_DIR}/cli_pg.sh
                 $<TARGET_FILE:strapcal>)
set_tests_properties(db.cli_postgresql PROPERTIES LABELS "db;cli" TIMEOUT 600 SKIP_RETURN_CODE 77)
