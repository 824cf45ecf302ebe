// strapcal host — sample stream decoder (transport/stream.hpp).
#include "transport/stream.hpp"

#include "sc/le.h"

namespace sc::transport {

std::optional<StreamSet> StreamDecoder::feed(const CanFrame &f) {
  if (f.id < base_ || f.id >= base_ + 4 || f.dlc != 8) return std::nullopt;
  const unsigned k = f.id - base_;
  if (k < 3) {
    v_[2 * k] = sc_u32_to_i32(sc_le_get32(f.data));
    v_[2 * k + 1] = sc_u32_to_i32(sc_le_get32(f.data + 4));
    have_ = static_cast<std::uint8_t>(have_ | (1u << k));
    return std::nullopt;
  }
  const bool complete = have_ == 0x7;
  have_ = 0;
  if (!complete) {
    ++dropped_;
    return std::nullopt;
  }
  StreamSet s;
  for (int i = 0; i < 6; ++i) s.v[i] = v_[i];
  s.temp_q16 = sc_u32_to_i32(sc_le_get32(f.data));
  s.seq = sc_le_get16(f.data + 4);
  s.flags = f.data[6];
  s.kind = f.data[7];
  return s;
}

}  // namespace sc::transport
