// strapcal host — ArduPilot DataFlash (.bin) reader (docs/formats.md, "Autopilot logs").
// Hand-written: no DataFlash reader is packaged for C++ in Debian (pymavlink is Python), and the
// format is self-describing and small.
//
// A log is a sequence of records: 0xA3 0x95, a type byte, then the payload of the FMT record that
// defined the type. FMT (type 128) carries type, total length, name (4 chars), format (16 chars)
// and labels (64 chars, comma separated). Format characters and sizes: b B M 1, h H c C 2,
// i I f e E L n 4, d q Q 8, N 16, Z 64, a 64 (int16[32]). A FMT is checked: known characters,
// one label per character, no repeated label, and its length equal to 3 + the payload size.
//
// Decoded: IMU, IMU2, IMU3 (instances 0, 1, 2; an IMU record with an `I` field gives the
// instance itself): TimeUS (us), GyrX/Y/Z (rad/s), AccX/Y/Z (m/s^2), T (degC, when present);
// ISBH/ISBD (the batch sampler): per header the sensor type (0 accel, 1 gyro), instance,
// multiplier, sample count, SampleUS and sample rate; the ISBD records of that header carry
// int16[32] x, y, z, divided by the multiplier, sample k of ISBD seqno s timed at
// SampleUS + (32 s + k) / rate. Every other record is only counted.
//
// Errors: one sc::Error "<file>: byte <offset>: <record>: <problem>": no A3 95 where a record
// starts, a type without FMT, a bad FMT, a record running past the end (truncated; with
// allow_truncated the records before it are read and the summary says what was dropped).
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace sc::dataflash {

bool has_magic(const std::uint8_t *data, std::size_t size);

struct ImuRecords {
  int instance = 0;
  std::string name;  // IMU, IMU2, IMU3
  std::vector<std::uint64_t> t_us;
  std::vector<float> gyr[3], acc[3], temp_degc;  // temp empty: no T field
};

// The batch sampler's samples of one sensor (accel or gyro) of one instance.
struct BatchSamples {
  int instance = 0;
  bool gyro = false;
  std::vector<std::uint64_t> t_us;
  std::vector<float> v[3];
  double rate_hz = 0;  // of the last header
  std::size_t batches = 0;
};

struct Log {
  std::string name;
  std::vector<ImuRecords> imu;                // in order of first appearance
  std::vector<BatchSamples> isb;              // in order of first appearance
  std::map<std::string, std::size_t> counts;  // records per name
  std::size_t truncated_bytes = 0;
};

Log parse(const std::uint8_t *data, std::size_t size, const std::string &name,
          bool allow_truncated);

}  // namespace sc::dataflash
