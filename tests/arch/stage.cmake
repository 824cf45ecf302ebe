# Architecture rules (docs/architecture.md): the host's rooms include only what host/rooms.txt
# declares (and the page shows that table); the core's sources include no OS header; the core's
# libraries export only sc_/SC_ symbols.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME arch.rooms COMMAND Python3::Interpreter ${CMAKE_CURRENT_LIST_DIR}/check_rooms.py
                                 ${CMAKE_SOURCE_DIR})
add_test(NAME arch.no_os_headers
         COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/check_core_headers.sh ${CMAKE_SOURCE_DIR})
set_tests_properties(arch.rooms arch.no_os_headers PROPERTIES LABELS "arch")
# Not under the sanitizers: their instrumentation adds external symbols of its own (ASan's ODR
# indicators); the plain host build checks the code.
if(NOT SC_SANITIZE)
  add_test(NAME arch.symbol_prefix
           COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/check_symbols.sh ${CMAKE_NM}
                   $<TARGET_FILE:sc_common> $<TARGET_FILE:sc_fw_core>)
  set_tests_properties(arch.symbol_prefix PROPERTIES LABELS "arch")
endif()
