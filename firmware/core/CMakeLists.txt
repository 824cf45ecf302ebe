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

# The DroneCAN node (sc/dronecan.h, device_dcan.c). On by default for the Linux device simulator.
# Off by default in the Cortex-M4 image: with it the image needs 45016 B of flash, over the
# 40960 B budget of cmake/budgets.cmake (the node's four objects: ~8.6 KB at -O2); the lead
# decides between a larger budget and a smaller node (issue 29). Off, the device ignores
# cfg.dcan_enable (sc_device_init refuses it: SC_ERR_UNSUPPORTED) and the linker drops the node.
if(CMAKE_CROSSCOMPILING)
  option(SC_FW_DRONECAN "Build the DroneCAN node into the firmware core" OFF)
else()
  option(SC_FW_DRONECAN "Build the DroneCAN node into the firmware core" ON)
endif()
if(SC_FW_DRONECAN)
  target_compile_definitions(sc_fw_core PRIVATE SC_FW_DRONECAN=1) # read by device_dcan.c only
endif()
