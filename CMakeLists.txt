cmake_minimum_required(VERSION 3.25)
project(strapcal VERSION 0.1.0 DESCRIPTION "MEMS IMU calibration and on-sensor compensation"
        LANGUAGES C CXX)

set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

option(SC_SANITIZE "Build everything with ASan + UBSan (-fno-sanitize-recover)" OFF)
option(SC_FUZZ "Build the libFuzzer harnesses only (needs clang)" OFF)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(ScHelpers)

# `bench` prints BENCH lines of the benchmarks of this build; each module adds to it with
# sc_add_bench().
add_custom_target(bench COMMENT "strapcal benchmarks")

# clang-tidy while the code compiles (the host-asan preset turns it on, so it runs once, in that
# build); tests are not checked; a finding fails the build. SC_CLANG_TIDY: C (common/, firmware/;
# the top .clang-tidy). SC_CLANG_TIDY_CXX: the host's C++ as well (host/.clang-tidy).
option(SC_CLANG_TIDY "Run clang-tidy on the C of common/ and firmware/ as it compiles" OFF)
option(SC_CLANG_TIDY_CXX "Also run clang-tidy on the host's C++ (host/.clang-tidy)" OFF)
if(SC_CLANG_TIDY)
  find_program(SC_CLANG_TIDY_EXE NAMES clang-tidy clang-tidy-14 REQUIRED)
  set(CMAKE_C_CLANG_TIDY ${SC_CLANG_TIDY_EXE} --quiet)
  if(SC_CLANG_TIDY_CXX)
    set(CMAKE_CXX_CLANG_TIDY ${SC_CLANG_TIDY_EXE} --quiet)
  endif()
endif()

enable_testing()
add_subdirectory(common)
add_subdirectory(firmware)

if(CMAKE_CROSSCOMPILING)
  add_subdirectory(tests/m4)
elseif(SC_FUZZ)
  add_subdirectory(tests/fuzz)
else()
  add_subdirectory(host)
  unset(CMAKE_C_CLANG_TIDY)
  unset(CMAKE_CXX_CLANG_TIDY)
  add_subdirectory(tests)
endif()
include(ScInstall)
