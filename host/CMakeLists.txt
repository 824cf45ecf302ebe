# host/: the strapcal tool (C++17), one library per room (host/rooms.txt: sources, the rooms each
# may include, its outside libraries; docs/architecture.md draws them). A room links only what it
# declares, so e.g. NLopt comes with fit and libgpiod with transport, not with every test.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(GPIOD REQUIRED IMPORTED_TARGET libgpiod)
# SQLite: ROS 2 bags (.db3) and the calibration database; libpq: the database's PostgreSQL
# back end (host/src/db, docs/db.md).
find_package(SQLite3 REQUIRED)
pkg_check_modules(PQ REQUIRED IMPORTED_TARGET libpq)
# libpq is loaded at run time by db/pg_conn.cpp (dlopen, only for a postgresql:// database):
# linked, its twenty-odd dependencies were most of every command's start-up (issue 30).
add_library(sc_libpq_headers INTERFACE)
target_include_directories(sc_libpq_headers SYSTEM INTERFACE ${PQ_INCLUDE_DIRS})
target_link_libraries(sc_libpq_headers INTERFACE ${CMAKE_DL_LIBS})
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)  # MCAP chunks
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
find_package(BZip2 REQUIRED)  # ROS 1 bag chunks

configure_file(src/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/gen/sc/host_version.hpp @ONLY)

# Read the table: one row per room, columns separated by '|'.
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/rooms.txt sc_room_lines REGEX "^[a-z_]+ *\\|")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS rooms.txt)
set(SC_ROOMS)
set(sc_claimed)
# The rooms' include roots: rooms/<room>/<path under src> is a link to each header of the room,
# made afresh at every configure (a header that moved leaves no stale link). A room's sources and
# the rooms that link it see these headers; no target gets src itself, so an include of a room
# that is not linked does not compile.
set(SC_ROOM_INCLUDE_ROOT ${CMAKE_CURRENT_BINARY_DIR}/rooms)
set_property(GLOBAL PROPERTY SC_ROOM_INCLUDE_ROOT ${SC_ROOM_INCLUDE_ROOT})
file(REMOVE_RECURSE ${SC_ROOM_INCLUDE_ROOT})
foreach(line ${sc_room_lines})
  string(REPLACE "|" ";" cols "${line}")
  list(LENGTH cols ncols)
  if(ncols LESS 3)
    message(FATAL_ERROR "host/rooms.txt: bad row '${line}'")
  endif()
  list(GET cols 0 room)
  list(GET cols 1 globs)
  list(GET cols 2 deps)
  set(libs "")
  if(ncols GREATER 3)
    list(GET cols 3 libs)
  endif()
  string(STRIP "${room}" room)
  separate_arguments(globs UNIX_COMMAND "${globs}")
  separate_arguments(deps UNIX_COMMAND "${deps}")
  separate_arguments(libs UNIX_COMMAND "${libs}")
  if(globs STREQUAL "-")  # a C library of common/ or firmware/core, or an interface over one
    if(room STREQUAL "geo")
      add_library(sc_geo INTERFACE)  # sc/geo.h and geo.c are in common/: the firmware needs them
      target_link_libraries(sc_geo INTERFACE sc_common)
    endif()
    continue()
  endif()
  # Each file goes to the first row whose globs match it: sources into the room's library,
  # headers as links into its include root.
  set(srcs)
  foreach(g ${globs})
    file(GLOB found CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${g})
    foreach(f ${found})
      if(f IN_LIST sc_claimed OR NOT f MATCHES "\\.(cpp|hpp|h)$")
        continue()
      endif()
      list(APPEND sc_claimed ${f})
      if(f MATCHES "\\.cpp$")
        list(APPEND srcs ${f})
        continue()
      endif()
      file(RELATIVE_PATH rel ${CMAKE_CURRENT_SOURCE_DIR}/src ${f})
      get_filename_component(dir ${SC_ROOM_INCLUDE_ROOT}/${room}/${rel} DIRECTORY)
      file(MAKE_DIRECTORY ${dir})
      file(CREATE_LINK ${f} ${SC_ROOM_INCLUDE_ROOT}/${room}/${rel} SYMBOLIC)
      # Which room a header is of, for the tests (tests/CMakeLists.txt, sc_test_rooms).
      set_property(GLOBAL PROPERTY "SC_HEADER_ROOM:${rel}" ${room})
    endforeach()
  endforeach()
  set(rooms_used)
  foreach(d ${deps})
    if(NOT d STREQUAL "-")
      list(APPEND rooms_used sc_${d})
    endif()
  endforeach()
  if(room STREQUAL "cli")
    # The commands register themselves (cli/command.hpp): an object library keeps every
    # registrar in the executable, where a static library would let the linker drop them.
    add_library(sc_cli OBJECT ${srcs})
  else()
    add_library(sc_${room} STATIC ${srcs})
    list(APPEND SC_ROOMS sc_${room})
  endif()
  target_include_directories(sc_${room} PUBLIC ${SC_ROOM_INCLUDE_ROOT}/${room})
  target_link_libraries(sc_${room} PUBLIC ${rooms_used} ${libs})
  sc_host_target(sc_${room})
endforeach()
target_include_directories(sc_io PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/gen)  # sc/host_version.hpp

# Every room but the CLI, for programs that use most of them.
add_library(sc_host INTERFACE)
target_link_libraries(sc_host INTERFACE ${SC_ROOMS})
set(SC_ROOMS ${SC_ROOMS} PARENT_SCOPE)

add_executable(strapcal)  # its objects: those of sc_cli
target_link_libraries(strapcal PRIVATE sc_cli)
sc_host_target(strapcal)
# Start-up is part of every command's cost (issue 30): the C++ runtime linked in saves loading
# and relocating libstdc++.so (about 1 ms of the 4-5 ms of `strapcal --version`). GCC builds
# only: the sanitizer and fuzzing builds keep the shared runtime their tools expect.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND NOT SC_SANITIZE)
  target_link_options(strapcal PRIVATE -static-libstdc++ -static-libgcc)
endif()
install(TARGETS strapcal RUNTIME DESTINATION bin)

# The documentation installed with the tool (cmake/ScInstall.cmake): every command's --help.
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/strapcal-help.txt
                   COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:strapcal>
                           -DOUT=${CMAKE_CURRENT_BINARY_DIR}/strapcal-help.txt
                           -P ${PROJECT_SOURCE_DIR}/cmake/help_text.cmake
                   DEPENDS strapcal ${PROJECT_SOURCE_DIR}/cmake/help_text.cmake VERBATIM)
add_custom_target(strapcal_help ALL DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/strapcal-help.txt)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/strapcal-help.txt DESTINATION share/doc/strapcal)
