#!/bin/sh
# Run a bare-metal Cortex-M4 ELF on QEMU's netduinoplus2 (STM32F405) with semihosting.
# The program's exit code (SYS_EXIT_EXTENDED) becomes ours; -icount shift=0 makes the run
# deterministic (SysTick advances with the instruction count). A hang is cut at 120 s.
elf="$1"; shift
exec timeout 120 qemu-system-arm -M netduinoplus2 -nographic -monitor none -serial none \
  -icount shift=0 -semihosting-config enable=on,target=native -kernel "$elf" "$@"
