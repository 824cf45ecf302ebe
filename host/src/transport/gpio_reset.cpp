// strapcal host — reset pulse through libgpiod 1.6 (v1 API: gpiod_chip_open_lookup,
// gpiod_chip_get_line, gpiod_line_request_output, gpiod_line_set_value, gpiod_line_release).
#include "transport/gpio_reset.hpp"

#include <gpiod.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <thread>

#include "transport/link.hpp"

namespace sc::transport {

GpioSpec parse_gpio_spec(const std::string &text) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size())
    throw sc::Error("--reset-gpio " + text + ": expected CHIP:LINE, e.g. gpiochip0:17");
  GpioSpec s;
  s.chip = text.substr(0, colon);
  char *end = nullptr;
  const unsigned long v = std::strtoul(text.c_str() + colon + 1, &end, 10);
  if (*end != '\0' || v > 4095)
    throw sc::Error("--reset-gpio " + text + ": bad line number '" + text.substr(colon + 1) + "'");
  s.line = static_cast<unsigned>(v);
  return s;
}

namespace {

// Opens the chip and looks the line up; throws TransportError (no such chip / line, permission).
// The caller closes *chip_out.
gpiod_line *open_line(const GpioSpec &spec, gpiod_chip **chip_out) {
  errno = 0;
  gpiod_chip *chip = ::gpiod_chip_open_lookup(spec.chip.c_str());
  if (chip == nullptr) {
    const int e = errno;
    if (e == EACCES || e == EPERM)
      throw TransportError("no permission to open GPIO chip " + spec.chip +
                           ": add yourself to the gpio group or run as root");
    throw TransportError("no GPIO chip " + spec.chip + " (see 'gpiodetect')" +
                         (e != 0 && e != ENOENT ? std::string(": ") + std::strerror(e) : ""));
  }
  const unsigned nlines = ::gpiod_chip_num_lines(chip);
  if (spec.line >= nlines) {
    ::gpiod_chip_close(chip);
    throw TransportError("GPIO chip " + spec.chip + " has no line " + std::to_string(spec.line) +
                         " (it has " + std::to_string(nlines) + "; see 'gpioinfo')");
  }
  gpiod_line *line = ::gpiod_chip_get_line(chip, spec.line);
  if (line == nullptr) {
    const int e = errno;
    ::gpiod_chip_close(chip);
    throw TransportError("GPIO " + spec.chip + ":" + std::to_string(spec.line) + ": " +
                         std::strerror(e));
  }
  *chip_out = chip;
  return line;
}

}  // namespace

void check_reset_line(const GpioSpec &spec) {
  gpiod_chip *chip = nullptr;
  (void)open_line(spec, &chip);
  ::gpiod_chip_close(chip);
}

void pulse_reset(const GpioSpec &spec, int pulse_ms, int settle_ms) {
  gpiod_chip *chip = nullptr;
  gpiod_line *line = open_line(spec, &chip);
  // Request the line at its released level, then assert: no glitch if it was already driven.
  const int released = spec.active_low ? 1 : 0;
  if (::gpiod_line_request_output(line, "strapcal-reset", released) != 0) {
    const int e = errno;
    ::gpiod_chip_close(chip);
    if (e == EBUSY)
      throw TransportError("GPIO " + spec.chip + ":" + std::to_string(spec.line) +
                           " is in use by another program or driver");
    if (e == EACCES || e == EPERM)
      throw TransportError("no permission to drive GPIO " + spec.chip + ":" +
                           std::to_string(spec.line));
    throw TransportError("cannot request GPIO " + spec.chip + ":" + std::to_string(spec.line) +
                         ": " + std::strerror(e));
  }
  const bool ok = ::gpiod_line_set_value(line, 1 - released) == 0;
  std::this_thread::sleep_for(std::chrono::milliseconds(pulse_ms));
  const bool ok2 = ::gpiod_line_set_value(line, released) == 0;
  const int e = errno;
  ::gpiod_line_release(line);
  ::gpiod_chip_close(chip);
  if (!ok || !ok2)
    throw TransportError("cannot set GPIO " + spec.chip + ":" + std::to_string(spec.line) + ": " +
                         std::strerror(e));
  std::this_thread::sleep_for(std::chrono::milliseconds(settle_ms));
}

}  // namespace sc::transport
