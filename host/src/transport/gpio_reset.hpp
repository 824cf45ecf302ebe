// strapcal host — the sensor's reset line through libgpiod 1.6 (v1 API).
#pragma once

#include <string>

namespace sc::transport {

struct GpioSpec {
  std::string chip;  // "gpiochip0", "0", "/dev/gpiochip0" or a label (gpiod_chip_open_lookup)
  unsigned line = 0;
  bool active_low = true;  // a reset input is normally active low (nRST)
};

// Parses "CHIP:LINE" (e.g. "gpiochip0:17"); throws sc::Error.
GpioSpec parse_gpio_spec(const std::string &text);

// Opens the chip and the line and closes them again: the errors of pulse_reset, before a flash
// changes anything on the device.
void check_reset_line(const GpioSpec &spec);

// Drives the line to its asserted level for pulse_ms, releases it, then waits settle_ms for the
// sensor to boot. Throws TransportError for no such chip / line, permission, or a busy line.
void pulse_reset(const GpioSpec &spec, int pulse_ms = 20, int settle_ms = 200);

}  // namespace sc::transport
