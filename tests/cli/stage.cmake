# CLI tests of `strapcal image`: encode/decode round trip and the refusal of a bad image.
add_test(NAME cli.image_roundtrip
         COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/image_roundtrip.sh $<TARGET_FILE:strapcal>
                 ${CMAKE_SOURCE_DIR}/tests/data/params_example.json)
set_tests_properties(cli.image_roundtrip PROPERTIES LABELS "cli")

# strapcal import on the real recordings of tests/data/real (the README's command lines).
add_test(NAME cli.import_real
         COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/import_real.sh $<TARGET_FILE:strapcal>
                 ${CMAKE_SOURCE_DIR}/tests/data/real)
set_tests_properties(cli.import_real PROPERTIES LABELS "cli")
