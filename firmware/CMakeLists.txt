# firmware/: the core (C99, no OS, no malloc, no I/O) and its ports.
add_subdirectory(core)
if(CMAKE_CROSSCOMPILING)
  add_subdirectory(port/cortex-m4)
elseif(NOT SC_FUZZ)
  add_subdirectory(port/linux)
endif()
