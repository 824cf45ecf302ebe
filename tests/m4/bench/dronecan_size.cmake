# BENCH dronecan_flash_bytes / dronecan_ram_bytes (issue 29): the Cortex-M4 cost of the DroneCAN
# node. Flash = text + data of its four objects in sc_fw_core (dronecan.c, dronecan_node.c,
# dronecan_dsdl.c, and device_dcan.c built with SC_FW_DRONECAN as in GLUE_OBJ); RAM = the node's part of sc_device_t (a statically allocated
# device: dcan_ram_probe.c's array has exactly that size). Arguments: OBJ_DIR, GLUE_OBJ, PROBE_OBJ, FW_ELF.
set(flash 0)
foreach(obj ${OBJ_DIR}/dronecan.c.obj ${OBJ_DIR}/dronecan_node.c.obj ${OBJ_DIR}/dronecan_dsdl.c.obj
            ${GLUE_OBJ})
  execute_process(COMMAND arm-none-eabi-size ${obj} OUTPUT_VARIABLE sz RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "bench: arm-none-eabi-size ${obj} failed: ${sz}")
  endif()
  string(REGEX MATCH "\n *([0-9]+)[ \t]+([0-9]+)" m "${sz}")
  math(EXPR flash "${flash} + ${CMAKE_MATCH_1} + ${CMAKE_MATCH_2}")
endforeach()
execute_process(COMMAND arm-none-eabi-nm -S ${PROBE_OBJ} OUTPUT_VARIABLE nm RESULT_VARIABLE rc)
string(REGEX MATCH "([0-9a-f]+) [BbCcDd] sc_dcan_ram_probe" m "${nm}")
if(NOT rc EQUAL 0 OR NOT m)
  message(FATAL_ERROR "bench: no sc_dcan_ram_probe in ${PROBE_OBJ}: ${nm}")
endif()
math(EXPR ram "0x${CMAKE_MATCH_1}")
execute_process(COMMAND arm-none-eabi-size ${FW_ELF} OUTPUT_VARIABLE fw)
message("BENCH dronecan_flash_bytes ${flash} bytes")
message("BENCH dronecan_ram_bytes ${ram} bytes")
message("the image as built (SC_FW_DRONECAN on by default; the objects' sizes above include\n"
        "functions the linker drops from the image, e.g. the host client's DSDL directions):\n${fw}")
