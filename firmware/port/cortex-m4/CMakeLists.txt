# Cortex-M4 port: runtime for QEMU netduinoplus2 (STM32F405) and the firmware image.
add_library(sc_m4_rt STATIC sc_m4_rt.c)
target_include_directories(sc_m4_rt PUBLIC .)
target_compile_options(sc_m4_rt PRIVATE -O2 -ffreestanding ${SC_WARN_C} -Wno-pedantic)
target_link_options(sc_m4_rt INTERFACE -nostartfiles --specs=nano.specs
                    -T${CMAKE_CURRENT_SOURCE_DIR}/stm32f405.ld)

# sc_m4_executable(name sources...): a bare-metal ELF with the runtime.
function(sc_m4_executable name)
  add_executable(${name} ${ARGN})
  set_target_properties(${name} PROPERTIES SUFFIX ".elf")
  target_link_libraries(${name} PRIVATE sc_m4_rt)
  target_compile_options(${name} PRIVATE -O2 -ffreestanding)
endfunction()

sc_m4_executable(strapcal-fw fw_main.c)
target_link_libraries(strapcal-fw PRIVATE sc_fw_core sc_common)
sc_embedded_target(strapcal-fw)
# After each link: the sizes, checked against the budgets (the build fails when one is exceeded).
include(budgets)
add_custom_command(TARGET strapcal-fw POST_BUILD
                   COMMAND arm-none-eabi-size $<TARGET_FILE:strapcal-fw>
                   COMMAND ${CMAKE_COMMAND} -DSIZE=arm-none-eabi-size -DELF=$<TARGET_FILE:strapcal-fw>
                           -DFLASH_BUDGET=${SC_FW_FLASH_BUDGET_BYTES}
                           -DRAM_BUDGET=${SC_FW_RAM_BUDGET_BYTES}
                           -P ${PROJECT_SOURCE_DIR}/cmake/check_size.cmake
                   VERBATIM)
# The image boots the device core and answers one UDS request under QEMU (see fw_main.c).
add_test(NAME m4.fw_boot COMMAND strapcal-fw)
set_tests_properties(m4.fw_boot PROPERTIES LABELS "m4" TIMEOUT 120)
