# common/: the model, defined once (C99, no OS headers, no malloc).
add_library(sc_common STATIC
  src/status.c
  src/crc32c.c
  src/fixed.c
  src/geo.c
  src/image.c
  src/params.c
  src/quantise.c
  src/wire.c)
target_include_directories(sc_common PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                     $<INSTALL_INTERFACE:include>)
sc_embedded_target(sc_common)
