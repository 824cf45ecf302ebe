# libFuzzer harnesses (clang, ASan + UBSan): `cmake --preset fuzz && cmake --build --preset fuzz`,
# then `tests/fuzz/run.sh build/fuzz [seconds]`. Added by the top-level CMakeLists when SC_FUZZ=ON.
if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SC_FUZZ=ON needs clang (the `fuzz` preset sets CMAKE_C_COMPILER=clang)")
endif()

# -O1 as libFuzzer recommends (the preset is Debug, i.e. -O0, which makes SHA-256 slow).
set(SC_FUZZ_SAN -O1 -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)

# The code under test is instrumented for coverage and the sanitizers, not only the harnesses.
foreach(lib sc_fw_core sc_common)
  target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link ${SC_FUZZ_SAN})
endforeach()

set(SC_FUZZ_HARNESSES fuzz_isotp_rx fuzz_uds fuzz_i2c fuzz_image fuzz_wire fuzz_dronecan)
foreach(h ${SC_FUZZ_HARNESSES})
  add_executable(${h} ${h}.c)
  if(h STREQUAL "fuzz_uds" OR h STREQUAL "fuzz_i2c")
    target_sources(${h} PRIVATE fuzz_fake.c)
  endif()
  target_link_libraries(${h} PRIVATE sc_fw_core sc_common)
  target_compile_options(${h} PRIVATE -fsanitize=fuzzer ${SC_FUZZ_SAN} ${SC_WARN_C})
  target_link_options(${h} PRIVATE -fsanitize=fuzzer ${SC_FUZZ_SAN})
endforeach()
add_custom_target(fuzz ALL DEPENDS ${SC_FUZZ_HARNESSES})

# The host's file readers (host/src/io and host/src/importers, the io and importers rooms of
# host/rooms.txt), built here with the
# same instrumentation, and one harness per reader (tests/fuzz/host). The harness names are
# listed in run.sh (SC_FUZZ_HOST there) as well.
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(BZip2 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
file(GLOB SC_FUZZ_IO_SRC CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/host/src/io/*.cpp
     ${PROJECT_SOURCE_DIR}/host/src/importers/*.cpp)
configure_file(${PROJECT_SOURCE_DIR}/host/src/version.hpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/gen/sc/host_version.hpp @ONLY)
add_library(sc_fuzz_io STATIC ${SC_FUZZ_IO_SRC})
target_include_directories(sc_fuzz_io PUBLIC ${PROJECT_SOURCE_DIR}/host/src
                                             ${CMAKE_CURRENT_BINARY_DIR}/gen)
target_link_libraries(sc_fuzz_io PUBLIC sc_common nlohmann_json::nlohmann_json OpenSSL::Crypto
                                        SQLite::SQLite3 PkgConfig::ZSTD PkgConfig::LZ4 BZip2::BZip2)
target_compile_options(sc_fuzz_io PRIVATE -fsanitize=fuzzer-no-link ${SC_FUZZ_SAN} ${SC_WARN_CXX})

set(SC_FUZZ_HOST_HARNESSES fuzz_ulog fuzz_dataflash fuzz_mcap fuzz_ros1 fuzz_cdr fuzz_db3
    fuzz_session_csv fuzz_columns fuzz_imutk fuzz_params_json fuzz_image_host)
foreach(h ${SC_FUZZ_HOST_HARNESSES})
  add_executable(${h} host/${h}.cpp)
  target_link_libraries(${h} PRIVATE sc_fuzz_io)
  target_compile_options(${h} PRIVATE -fsanitize=fuzzer ${SC_FUZZ_SAN} ${SC_WARN_CXX})
  target_link_options(${h} PRIVATE -fsanitize=fuzzer ${SC_FUZZ_SAN})
endforeach()
add_custom_target(fuzz_host ALL DEPENDS ${SC_FUZZ_HOST_HARNESSES})

# A campaign over the host harnesses (docs/fuzz.md): one process at nice 19, one harness after
# the other, SC_FUZZ_HOST_SECONDS each (default here 900 s).
set(SC_FUZZ_LONG_SECONDS 900 CACHE STRING "seconds per host harness in the fuzz-long campaign")
add_custom_target(fuzz-long
                  COMMAND ${CMAKE_COMMAND} -E env SC_FUZZ_SET=host SC_FUZZ_JOBS=1
                          SC_FUZZ_HOST_SECONDS=${SC_FUZZ_LONG_SECONDS}
                          nice -n 19 sh ${CMAKE_CURRENT_SOURCE_DIR}/run.sh ${CMAKE_BINARY_DIR}
                  DEPENDS fuzz_host USES_TERMINAL VERBATIM)
