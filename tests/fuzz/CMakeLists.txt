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
