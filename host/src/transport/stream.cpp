// strapcal host — sample stream decoder (transport/stream.hpp).
#include "transport/stream.hpp"

#include <cstring>

namespace sc::transport {

std::optional<StreamSet> StreamDecoder::feed(const CanFrame &f) {
  if (f.id < base_ || f.id >= base_ + SC_STREAM_FRAMES || f.dlc != 8) return std::nullopt;
  const unsigned k = f.id - base_;
  std::memcpy(data_[k], f.data, 8);
  if (k < SC_STREAM_FRAMES - 1) {
    have_ = static_cast<std::uint8_t>(have_ | (1u << k));
    return std::nullopt;
  }
  const bool complete = have_ == 0x7;
  have_ = 0;
  sc_stream_set_t w;
  if (!complete || sc_stream_set_decode(data_, &w) != SC_OK) {
    ++dropped_;
    return std::nullopt;
  }
  StreamSet s;
  for (int i = 0; i < 6; ++i) s.v[i] = w.v[i];
  s.temp_q16 = w.temp_degc;
  s.seq = w.seq;
  s.flags = w.flags;
  s.kind = w.kind;
  return s;
}

}  // namespace sc::transport
