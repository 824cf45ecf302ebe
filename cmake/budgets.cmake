# The firmware's memory budgets, checked after every link of the Cortex-M4 image
# (cmake/check_size.cmake: the build fails when a budget is exceeded and prints the difference).
# Flash = .isr_vector + .text + .ARM.exidx + .data (its load image); RAM = .data + .bss (static
# RAM; the stack grows down from the top of RAM and is not part of it).
# Measured on the image of 2026-12-17 (arm-none-eabi-gcc 12.2, -O2): flash 35144 B, RAM 35448 B.
# Budgets: those figures plus about 16 %, rounded up to 40 KiB each: room for the work planned,
# small enough that an accidental doubling (a table, a debug buffer) fails the build.
set(SC_FW_FLASH_BUDGET_BYTES 40960)
set(SC_FW_RAM_BUDGET_BYTES 40960)

# The compensation's own budgets (tests/m4/bench, `--target bench` fails beyond them): instructions
# of the whole per-sample path (compensation + overload check and hold, every term incl. K2 and
# G2, the usual sample: temperature code unchanged) on both entry points, int16
# (fw_sample_path_insns) and int32 with a 16-bit-class weight (fw_sample_path_insns_int32); and
# the flash of comp.c's object (text + data). A sample with a new temperature code costs ~130
# more (printed as *_temp_change, not held to the budget: docs/compensation.md).
set(SC_FW_COMP_INSNS_BUDGET 500)
set(SC_FW_CORE_FLASH_BUDGET_BYTES 4096)
