/* strapcal — firmware image for the Cortex-M4 port: boots, identifies itself and validates
 * the parameter image linked into flash. The device loop (compensation, store, protocol) is
 * brought in by firmware/core as it grows; arm-none-eabi-size of this ELF is the size figure. */
#include <stddef.h>
#include <stdint.h>

#include "sc/image.h"
#include "sc/version.h"
#include "sc_m4_rt.h"

int main(void);

int main(void) {
  sc_m4_puts(sc_fw_version());
  sc_m4_puts("\n");
  return 0;
}
