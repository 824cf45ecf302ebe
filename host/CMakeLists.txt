# host/: the strapcal tool (C++17). Modules: io (files, JSON, CSV), sim (simulator),
# fit (estimation), noise (Allan deviation), report (HTML), export (autopilots),
# transport (CAN, I2C, GPIO, simulator bus, UDS client), cli (commands).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(GPIOD REQUIRED IMPORTED_TARGET libgpiod)

configure_file(src/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/gen/sc/host_version.hpp @ONLY)

# Everything except the CLI is a library, so tests link the same code the tool runs.
file(GLOB SC_HOST_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/src/io/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/sim/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/src/fit/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/transport/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/src/report/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/export/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/src/noise/*.cpp)
add_library(sc_host STATIC ${SC_HOST_SOURCES})
target_include_directories(sc_host PUBLIC src ${CMAKE_CURRENT_BINARY_DIR}/gen)
target_link_libraries(sc_host PUBLIC sc_common sc_fw_core Eigen3::Eigen NLopt::nlopt
                      nlohmann_json::nlohmann_json OpenSSL::Crypto PkgConfig::GPIOD)
sc_host_target(sc_host)

# Commands register themselves (cli/command.hpp); they are compiled into the executable
# directly so that no registrar is dropped by the linker.
file(GLOB SC_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/cli/*.cpp)
add_executable(strapcal ${SC_CLI_SOURCES})
target_link_libraries(strapcal PRIVATE sc_host CLI11::CLI11)
sc_host_target(strapcal)
install(TARGETS strapcal RUNTIME DESTINATION bin)
