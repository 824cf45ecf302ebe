// strapcal host — an I2C transaction log: wraps any I2cBus and appends one line per
// transaction to a file, for debugging a bus and for the VM test that replays a flash onto
// i2c-stub. Enabled for every i2c:/sim-i2c: port by the environment variable SC_I2C_TRACE=FILE.
//   W <reg> <hex bytes>              a register write as sent
//   R <reg> <n> <hex bytes>          a register read and the bytes it returned
#pragma once

#include <memory>
#include <string>

#include "transport/link.hpp"

namespace sc::transport {

std::unique_ptr<I2cBus> wrap_i2c_trace(std::unique_ptr<I2cBus> bus, const std::string &path);
// wrap_i2c_trace(bus, $SC_I2C_TRACE) when the variable is set, else bus unchanged.
std::unique_ptr<I2cBus> maybe_trace_i2c(std::unique_ptr<I2cBus> bus);

}  // namespace sc::transport
