// strapcal host — decoder of the device's periodic sample stream (docs/protocol.md, "Sample
// stream"): 4 classic CAN frames per set at base..base+3, the last one carrying the temperature,
// a 16-bit sequence number, the flags and the kind (raw or compensated). The byte layout is
// sc/wire.h's (sc_stream_set_decode), the one the device encodes with.
#pragma once

#include <cstdint>
#include <optional>

#include "sc/wire.h"
#include "transport/link.hpp"

namespace sc::transport {

struct StreamSet {
  std::uint8_t kind = 0;      // SC_STREAM_KIND_RAW or SC_STREAM_KIND_COMP
  std::uint8_t flags = 0;     // SC_FLAG_* | SC_STREAM_FLAG_* | epoch (sc/wire.h)
  std::uint16_t seq = 0;      // per sample, shared by the raw and compensated set of it
  std::int32_t v[6] = {0};    // acc x,y,z then gyro x,y,z: counts, or Q12.20 m/s^2 / Q10.22 rad/s
  std::int32_t temp_q16 = 0;  // Q16.16 degC
};

class StreamDecoder {
 public:
  explicit StreamDecoder(std::uint32_t base_id) : base_(base_id) {}
  // Feeds one frame; returns a set when the frame completed one. A set whose first three
  // frames did not all arrive since the previous set, or of an unknown kind, is dropped
  // (counted).
  std::optional<StreamSet> feed(const CanFrame &f);
  std::uint64_t dropped() const { return dropped_; }

 private:
  std::uint32_t base_;
  std::uint8_t have_ = 0;  // bit k: frame base+k seen since the last set
  std::uint8_t data_[SC_STREAM_FRAMES][8] = {};
  std::uint64_t dropped_ = 0;
};

// Tells a restart of the device's stream (power-on, reset: the sequence starts again at 0)
// from lost frames or a sequence wrap: the epoch bits changed, or the
// restart flag appeared on a stream that did not carry it (sc/wire.h, SC_STREAM_FLAG_RESTART).
class StreamRestartDetector {
 public:
  // True when this set belongs to a new stream.
  bool restarted(const StreamSet &s) {
    const bool flag = (s.flags & SC_STREAM_FLAG_RESTART) != 0;
    const unsigned epoch = (s.flags & SC_STREAM_EPOCH_MASK) >> SC_STREAM_EPOCH_SHIFT;
    const bool r = seen_ && (epoch != epoch_ || (flag && !flag_));
    seen_ = true;
    epoch_ = epoch;
    flag_ = flag;
    return r;
  }

 private:
  bool seen_ = false, flag_ = false;
  unsigned epoch_ = 0;
};

}  // namespace sc::transport
