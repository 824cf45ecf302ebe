/* Not run: compiled for the Cortex-M4 so that tests/m4/bench/dronecan_size.cmake can read, with
 * arm-none-eabi-nm -S, the RAM the DroneCAN node adds to sc_device_t (its fields come last). */
#include <stddef.h>

#include "sc/device.h"

unsigned char sc_dcan_ram_probe[sizeof(sc_device_t) - offsetof(sc_device_t, dcan)];
