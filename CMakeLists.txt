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

enable_testing()
add_subdirectory(common)
add_subdirectory(firmware)

if(CMAKE_CROSSCOMPILING)
  add_subdirectory(tests/m4)
elseif(SC_FUZZ)
  add_subdirectory(tests/fuzz)
else()
  add_subdirectory(host)
  add_subdirectory(tests)
endif()
