# Portable C tests: every test_*.c here builds natively (from tests/) and for the Cortex-M4
# (from tests/m4, run under qemu-system-arm), with the same source and the same expectations.
file(GLOB SC_PORTABLE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/test_*.c)
