# Architecture rules (docs/architecture.md): the host's rooms include only what host/rooms.txt
# declares (and the page shows that table); the core's sources include no OS header; the core's
# libraries export only sc_/SC_ symbols; and the build itself refuses an include of a room that
# is not linked (host/CMakeLists.txt: one include root per room).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME arch.rooms COMMAND Python3::Interpreter ${CMAKE_CURRENT_LIST_DIR}/check_rooms.py
                                 ${CMAKE_SOURCE_DIR})
add_test(NAME arch.no_os_headers
         COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/check_core_headers.sh ${CMAKE_SOURCE_DIR})
set_tests_properties(arch.rooms arch.no_os_headers PROPERTIES LABELS "arch")
# The io room's include roots as the build gives them to sc_io's sources: its own, common/'s.
get_property(sc_room_root GLOBAL PROPERTY SC_ROOM_INCLUDE_ROOT)
set(sc_io_flags -fsyntax-only -I${sc_room_root}/io -I${CMAKE_SOURCE_DIR}/common/include)
add_test(NAME arch.build_rooms_own
         COMMAND ${CMAKE_CXX_COMPILER} ${sc_io_flags} ${CMAKE_CURRENT_LIST_DIR}/enforced/io_includes_io.cpp)
add_test(NAME arch.build_rooms_enforced
         COMMAND ${CMAKE_CXX_COMPILER} ${sc_io_flags} ${CMAKE_CURRENT_LIST_DIR}/enforced/io_includes_fit.cpp)
# Fails for the right reason only: the header not found (GCC "fit/fit.hpp: No such file", Clang
# "'fit/fit.hpp' file not found").
set_tests_properties(arch.build_rooms_enforced PROPERTIES
                     PASS_REGULAR_EXPRESSION "fit/fit\\.hpp(: No such file|' file not found)")
set_tests_properties(arch.build_rooms_own arch.build_rooms_enforced PROPERTIES LABELS "arch")
# Not under the sanitizers: their instrumentation adds external symbols of its own (ASan's ODR
# indicators); the plain host build checks the code.
if(NOT SC_SANITIZE)
  add_test(NAME arch.symbol_prefix
           COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/check_symbols.sh ${CMAKE_NM}
                   $<TARGET_FILE:sc_common> $<TARGET_FILE:sc_fw_core>)
  set_tests_properties(arch.symbol_prefix PROPERTIES LABELS "arch")
endif()
