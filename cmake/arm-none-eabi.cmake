# Toolchain: bare-metal Cortex-M4 with arm-none-eabi-gcc (Debian gcc-arm-none-eabi).
# The firmware core assumes no FPU (soft-float ABI); the float32 yardstick build of the
# compensation benchmark adds -mfloat-abi=hard -mfpu=fpv4-sp-d16 on its own target.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)
set(SC_M4_FLAGS "-mcpu=cortex-m4 -mthumb -mfloat-abi=soft -ffunction-sections -fdata-sections")
set(CMAKE_C_FLAGS_INIT "${SC_M4_FLAGS}")
set(CMAKE_CXX_FLAGS_INIT "${SC_M4_FLAGS}")
set(CMAKE_ASM_FLAGS_INIT "${SC_M4_FLAGS}")
set(CMAKE_EXE_LINKER_FLAGS_INIT "-Wl,--gc-sections")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
# ctest runs each test ELF on an emulated STM32F405 (see cmake/qemu-m4.sh).
set(CMAKE_CROSSCOMPILING_EMULATOR "${CMAKE_CURRENT_LIST_DIR}/qemu-m4.sh")
