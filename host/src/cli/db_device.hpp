// strapcal host — the records of the device operations (flash, read, zero, reversal) in the
// calibration database: what the device holds after the operation, as read back from it (its
// serial, the image in hex, the image sequence and calibration id, the field bias), plus what
// the operation itself reported. db_record.hpp: a record, not a gate.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "cli/db_record.hpp"
#include "transport/ops.hpp"

namespace sc::cli {

// Records kind ("flash", "read", "zero", "reversal") for the device at port as read in d.
void record_device(const DbOptions &o, const std::string &kind, const std::string &port_text,
                   const sc::transport::DeviceInfo &d, const nlohmann::json &stats);

// Reads the device again (one more session) and records it, when a database is given.
void record_device_read_back(const DbOptions &o, const std::string &kind,
                             const sc::transport::PortUri &port, const nlohmann::json &stats);

// The routine's result in rad/s (the Q10.22 fields of the record).
nlohmann::json routine_json(const sc::transport::RoutineRecord &r);

}  // namespace sc::cli
