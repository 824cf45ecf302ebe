# Linux port: the device simulator strapcal-device (firmware core + Linux time, flash file,
# SocketCAN and simulator-bus transports). Added by the protocol work.
file(GLOB SC_LINUX_PORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
if(SC_LINUX_PORT_SOURCES)
  add_executable(strapcal-device ${SC_LINUX_PORT_SOURCES})
  target_link_libraries(strapcal-device PRIVATE sc_fw_core sc_common m)
  target_include_directories(strapcal-device PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(strapcal-device PRIVATE ${SC_WARN_C})
  target_compile_definitions(strapcal-device PRIVATE _GNU_SOURCE)
  install(TARGETS strapcal-device RUNTIME DESTINATION bin)
endif()
