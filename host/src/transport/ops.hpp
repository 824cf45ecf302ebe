// strapcal host — the sensor operations behind the CLI commands flash, read, zero, reversal
// and record (cli/cmd_*.cpp), as library functions so that tests and the bench run the same
// code. Every failure is an sc::Error with one line saying what to do.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "io/session.hpp"
#include "sc/image.h"
#include "transport/gpio_reset.hpp"
#include "transport/link.hpp"
#include "transport/sensor_client.hpp"

namespace sc::transport {

// Reads a parameter source for flashing: a binary image (validated with sc_image_decode) or a
// parameter JSON (quantised and encoded as `strapcal image encode` does).
std::vector<std::uint8_t> load_image_or_params(const std::string &path);

struct FlashOptions {
  std::vector<std::uint8_t> secret;
  std::optional<GpioSpec> reset_gpio;  // pulse this line instead of ECUReset after the commit
  bool reset = true;                   // commit by a reset and verify again after it
  bool any_serial = false;             // allow an image whose serial differs from the device's
  std::function<void(const std::string &stage, std::size_t done, std::size_t total)> progress;
};

struct FlashResult {
  bool verified = false;         // read-back (and, with reset, the read after it) matched
  std::uint32_t image_seq = 0;   // store sequence of the new image (status after commit)
  FrameStats frames;             // CAN frames on the request/response ids (CAN-like ports)
  std::uint64_t frames_min = 0;  // ISO-TP minimum for the same UDS messages
  double seconds = 0;
};

// session, unlock, write, read back, compare, commit (reset), read again, compare.
FlashResult flash_image(const PortUri &port, const std::vector<std::uint8_t> &image,
                        const FlashOptions &opt);

struct DeviceInfo {
  std::string serial, fw_version;
  DeviceStatus status;
  std::int32_t field_bias_q22[3] = {0, 0, 0};
  std::vector<std::uint8_t> image;  // empty when none is stored
  std::uint8_t stream_mode = 0;
  std::uint16_t stream_rate_hz = 0, stream_base_id = 0;
};
DeviceInfo read_device(const PortUri &port);

struct RoutineOptions {
  std::vector<std::uint8_t> secret;
  double lat_deg = 0;
  double duration_s = 30;
  int positions = 2;  // reversal
  // Called between reversal poses (pose index of the next pose, 1-based; total); returns when
  // the operator is ready. Null: do not wait.
  std::function<void(int next_pose, int total)> prompt;
  std::function<void(const std::string &line)> info;
  // Progress of a measuring window, called once a second from a second thread while the
  // device measures (pose 1-based of total; 1 of 1 for zero-rate; elapsed wall-clock seconds
  // of the window); elapsed_s < 0 once when the window has ended. Null: none.
  std::function<void(int pose, int total, double elapsed_s)> progress;
  // After a power-up, a reset or a flash the device's motion detector starts from "moving"
  // (it needs a quarter second of still samples): wait up to this long for it, and say so.
  double settle_wait_s = 5;
};
// Runs zero-rate (positions 0) or reversal; returns the final record (committed on success).
// Throws sc::Error naming the reason when the routine was refused, aborted or rejected.
RoutineRecord run_field_routine(const PortUri &port, bool reversal, const RoutineOptions &opt);

struct RecordOptions {
  double duration_s = 10;
  bool compensated = true;
  std::string also_raw_path;  // compensated: also write the raw samples of the same sequence
  // Called with every sample appended to the main session (in order); returning false ends the
  // recording there (the guided view stops when its target is met). Null: record duration_s.
  std::function<bool(const Sample &)> on_sample;
};
// Records the stream into sessions (compensated: mps2/rad_s; raw: lsb). The raw session is
// filled when also_raw_path is set or !compensated.
struct Recording {
  Session main, raw;
  std::uint64_t dropped = 0;  // incomplete sets (a frame missing)
  std::uint64_t missed = 0;   // sequence numbers never seen (gaps in the recording)
  std::uint16_t rate_hz = 0;
  // The device's stream restarted (reset, power cycle: sc/wire.h SC_STREAM_FLAG_RESTART): the
  // recording ended at the last sample before it (not read as a sequence wrap).
  bool restarted = false;
  double restarted_after_s = 0;  // wall time into the recording
};
Recording record_stream(const PortUri &port, const RecordOptions &opt);

}  // namespace sc::transport
