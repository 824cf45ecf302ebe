# firmware/core: every file in src/ is part of the core; none may include an OS header.
file(GLOB SC_FW_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.c)
add_library(sc_fw_core STATIC ${SC_FW_CORE_SOURCES})
target_include_directories(sc_fw_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                     $<INSTALL_INTERFACE:include>)
target_link_libraries(sc_fw_core PUBLIC sc_common)
sc_embedded_target(sc_fw_core)
if(CMAKE_CROSSCOMPILING)
  # -fstack-usage: the M4 benchmark reads comp.c's stack figures from comp.c.su.
  target_compile_options(sc_fw_core PRIVATE -O2 -ffreestanding -fstack-usage)
endif()

# Cold code on the Cortex-M4 (protocol handlers, the store, the DroneCAN node: none of it on the
# compensation's sample path, and never comp.c) is built for size: -Os after the -O2 above.
if(CMAKE_CROSSCOMPILING)
  set(SC_FW_COLD_SOURCES uds.c isotp.c store.c i2c_target.c sha256.c hmac.c dronecan.c dronecan_dsdl.c
                         dronecan_node.c device_dcan.c)
  list(TRANSFORM SC_FW_COLD_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/src/)
  set_source_files_properties(${SC_FW_COLD_SOURCES} TARGET_DIRECTORY sc_fw_core
                              PROPERTIES COMPILE_OPTIONS -Os)
endif()

# The DroneCAN node (sc/dronecan.h, device_dcan.c): on by default, in the Linux device simulator
# and in the Cortex-M4 image. On the M4 it fits the 40960 B flash budget of cmake/budgets.cmake
# only with the cold code above built with -Os (2026-12-24: 40796 B with the node, 164 B left;
# at -O2 it needed 46232 B). Off, the device refuses cfg.dcan_enable (sc_device_init:
# SC_ERR_UNSUPPORTED) and the linker drops the node.
option(SC_FW_DRONECAN "Build the DroneCAN node into the firmware core" ON)
if(SC_FW_DRONECAN)
  target_compile_definitions(sc_fw_core PRIVATE SC_FW_DRONECAN=1) # read by device_dcan.c only
endif()
