# CLI tests of `strapcal image`: encode/decode round trip and the refusal of a bad image.
add_test(NAME cli.image_roundtrip
         COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/image_roundtrip.sh $<TARGET_FILE:strapcal>
                 ${CMAKE_SOURCE_DIR}/tests/data/params_example.json)
set_tests_properties(cli.image_roundtrip PROPERTIES LABELS "cli")

# CLI test of `strapcal inspect`: JSON figures on a simulated session, text, plot, refusal.
add_test(NAME cli.inspect COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/inspect.sh $<TARGET_FILE:strapcal>)
set_tests_properties(cli.inspect PROPERTIES LABELS "cli")
# CLI regressions (outputs all-or-none, symlinks, argument and range checks, sizes).
add_test(NAME cli.issue13
         COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/issue13_cli.sh $<TARGET_FILE:strapcal>
                 ${CMAKE_SOURCE_DIR}/tests/data/params_example.json)
set_tests_properties(cli.issue13 PROPERTIES LABELS "cli" TIMEOUT 300)
# strapcal import on the real recordings of tests/data/real (the README's command lines).
add_test(NAME cli.import_real
         COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/import_real.sh $<TARGET_FILE:strapcal>
                 ${CMAKE_SOURCE_DIR}/tests/data/real)
set_tests_properties(cli.import_real PROPERTIES LABELS "cli")
# strapcal fit --thermal: joint fit checked on a third session, ramp alone, refusals, real ramp.
add_test(NAME cli.thermal
         COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/thermal.sh $<TARGET_FILE:strapcal>
                 ${CMAKE_SOURCE_DIR}/tests/data/real)
set_tests_properties(cli.thermal PROPERTIES LABELS "cli" TIMEOUT 300)
# K2 / G2 through simulate, fit, check and export (docs/fit.md, docs/export.md).
add_test(NAME cli.nonlinear COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/nonlinear.sh $<TARGET_FILE:strapcal>)
set_tests_properties(cli.nonlinear PROPERTIES LABELS "cli")
# The imu_tk pair as published (offset-binary counts): fit, inspect, check, import, no option.
add_test(NAME cli.imutk_pair COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/imutk_pair.sh $<TARGET_FILE:strapcal>)
set_tests_properties(cli.imutk_pair PROPERTIES LABELS "cli")
# export: QGroundControl ids, ArduPilot slots, OpenVINS and VINS-Fusion noise files.
add_test(NAME cli.export_targets
         COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/export_targets.sh $<TARGET_FILE:strapcal>)
set_tests_properties(cli.export_targets PROPERTIES LABELS "cli")
# Issue 27: outputs that are FIFOs or devices, deep JSON, memory bombs, control bytes in names.
add_test(NAME cli.issue27
         COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/issue27_cli.sh $<TARGET_FILE:strapcal>
                 ${CMAKE_SOURCE_DIR}/tests/data/params_example.json
                 ${CMAKE_SOURCE_DIR}/tests/fuzz/corpus)
set_tests_properties(cli.issue27 PROPERTIES LABELS "cli" TIMEOUT 300)
# Issue 27 items 6, 7, 9: fit on a rosbag2 directory, a cut log naming --allow-truncated, faces --truth.
add_test(NAME cli.defects27
         COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/defects27_cli.sh $<TARGET_FILE:strapcal>
                 ${CMAKE_SOURCE_DIR}/tests/data/real)
set_tests_properties(cli.defects27 PROPERTIES LABELS "cli" TIMEOUT 300)
# Issue 27 item 8: zero right after a flash, reversal prompts and abort reason, progress.
add_test(NAME cli.field_start
         COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/field_start.sh $<TARGET_FILE:strapcal>
                 $<TARGET_FILE:strapcal-device>)
set_tests_properties(cli.field_start PROPERTIES LABELS "cli" TIMEOUT 300)
