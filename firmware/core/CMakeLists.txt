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
