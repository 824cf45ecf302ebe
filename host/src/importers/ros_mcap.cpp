// strapcal host — MCAP reader (ros_bag.hpp). Hand-written from the MCAP specification
// (mcap.dev/spec, format version 0): magic, then records of opcode (uint8), length (uint64 LE)
// and content; strings are uint32 length + bytes; the data section ends with DataEnd, the file
// with Footer and the magic again.
#include <lz4frame.h>
#include <zstd.h>

#include <array>
#include <cstring>
#include <functional>
#include <map>

#include "io/error.hpp"
#include "importers/ros_bag.hpp"

namespace sc::ros {
namespace {

const std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum Op : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kDataEnd = 0x0F,
};

const char *op_name(std::uint8_t op) {
  static const char *names[] = {"opcode 0x00", "Header",        "Footer",          "Schema",
                                "Channel",     "Message",       "Chunk",           "MessageIndex",
                                "ChunkIndex",  "Attachment",    "AttachmentIndex", "Statistics",
                                "Metadata",    "MetadataIndex", "SummaryOffset",   "DataEnd"};
  return op < 16 ? names[op] : "unknown opcode";
}

// CRC-32 (ISO-HDLC, reflected 0xEDB88320), as MCAP's CRC fields use.
std::uint32_t crc32(const std::uint8_t *d, std::size_t n) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) c = table[(c ^ d[i]) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

std::uint64_t le(const std::uint8_t *p, int k) {
  std::uint64_t v = 0;
  for (int i = 0; i < k; ++i) v |= std::uint64_t{p[i]} << (8 * i);
  return v;
}

// The fields of one record's content; `where` names the record for errors (made only then).
class Fields {
 public:
  Fields(const std::uint8_t *d, std::size_t n, const std::function<std::string()> &where)
      : d_(d), n_(n), where_(where) {}
  void need(std::size_t k, const char *what) const {
    if (n_ - pos_ < k)
      throw Error(where_() + ": " + what + " at byte " + std::to_string(pos_) +
                  " of the record runs past its end (" + std::to_string(n_) +
                  " bytes; corrupt record)");
  }
  std::uint64_t u(int k, const char *what) {
    need(static_cast<std::size_t>(k), what);
    const std::uint64_t v = le(d_ + pos_, k);
    pos_ += static_cast<std::size_t>(k);
    return v;
  }
  std::string str(const char *what) {
    const std::size_t len = u(4, what);
    need(len, what);
    std::string s(reinterpret_cast<const char *>(d_ + pos_), len);
    pos_ += len;
    return s;
  }
  void skip_bytes(int lenbytes, const char *what) {
    const std::size_t len = u(lenbytes, what);
    need(len, what);
    pos_ += len;
  }
  const std::uint8_t *here() const { return d_ + pos_; }
  std::size_t left() const { return n_ - pos_; }

 private:
  const std::uint8_t *d_;
  std::size_t n_, pos_ = 0;
  const std::function<std::string()> &where_;
};

struct State {
  Bag *bag;
  std::string name;
  std::map<std::uint16_t, std::pair<std::string, std::string>> schemas;  // name, encoding
  std::map<std::uint16_t, std::size_t> channels;                         // -> bag topic
  bool data_end = false, footer = false;
};

std::string at(const std::string &name, std::size_t off) {
  return name + ": byte " + std::to_string(off);
}

// The records of [d, d + n): the file's (base = 0, in_chunk empty) or a chunk's.
void records(State &s, const std::uint8_t *d, std::size_t n, std::size_t start,
             const std::string &in_chunk) {
  std::size_t pos = start;
  while (pos < n && !s.footer) {
    // Messages for errors, made only when one is thrown (a 100 MB bag has 300000 records).
    auto where0 = [&] {
      return in_chunk.empty() ? at(s.name, pos)
                              : in_chunk + ", byte " + std::to_string(pos) + " of its records";
    };
    if (n - pos < 9)
      throw Error(where0() + ": record header: truncated: 9 bytes needed, " +
                  std::to_string(n - pos) + " left");
    const std::uint8_t op = d[pos];
    const std::uint64_t len = le(d + pos + 1, 8);
    const std::function<std::string()> where_f = [&] { return where0() + ": " + op_name(op); };
    if (len > n - pos - 9)
      throw Error(where_f() + ": truncated: the record has " + std::to_string(len) +
                  " bytes, the " + (in_chunk.empty() ? "file " : "chunk ") +
                  std::to_string(n - pos - 9) + " more");
    const std::uint8_t *c = d + pos + 9;
    Fields f(c, static_cast<std::size_t>(len), where_f);
    if (!in_chunk.empty() && op != kSchema && op != kChannel && op != kMessage)
      throw Error(where_f() + ": not allowed inside a chunk (corrupt chunk?)");
    switch (op) {
      case kHeader: {
        const std::string profile = f.str("profile");
        s.bag->format = "MCAP" + (profile.empty() ? std::string() : " (profile " + profile + ")");
        break;
      }
      case kFooter: s.footer = true; break;
      case kDataEnd: s.data_end = true; break;
      case kSchema: {
        const auto id = static_cast<std::uint16_t>(f.u(2, "id"));
        const std::string name = f.str("name"), enc = f.str("encoding");
        f.skip_bytes(4, "data");
        s.schemas[id] = {name, enc};
        break;
      }
      case kChannel: {
        const auto id = static_cast<std::uint16_t>(f.u(2, "id"));
        const auto schema = static_cast<std::uint16_t>(f.u(2, "schema_id"));
        const std::string topic = f.str("topic"), enc = f.str("message_encoding");
        std::string type;
        if (schema != 0) {
          const auto it = s.schemas.find(schema);
          if (it == s.schemas.end())
            throw Error(where_f() + ": channel " + std::to_string(id) + " (" + topic +
                        "): schema " + std::to_string(schema) + " not defined before it");
          type = it->second.first;
        }
        s.channels[id] = topic_index(*s.bag, topic, type, enc);
        break;
      }
      case kMessage: {
        const auto ch = static_cast<std::uint16_t>(f.u(2, "channel_id"));
        f.u(4, "sequence");
        const std::uint64_t log_time = f.u(8, "log_time");
        f.u(8, "publish_time");
        const auto it = s.channels.find(ch);
        if (it == s.channels.end())
          throw Error(where_f() + ": channel " + std::to_string(ch) + " not defined before it");
        Topic &t = s.bag->topics[it->second];
        if (is_imu_type(t.type) || is_temperature_type(t.type))
          add_message(t, static_cast<std::int64_t>(log_time), f.here(), f.left(),
                      [&] { return where_f() + " (" + t.name + ")"; });
        else
          add_message(t, static_cast<std::int64_t>(log_time), nullptr, 0, nullptr);
        break;
      }
      case kChunk: {
        if (s.data_end) throw Error(where_f() + ": after DataEnd");
        f.u(8, "message_start_time");
        f.u(8, "message_end_time");
        const std::uint64_t usize = f.u(8, "uncompressed_size");
        const auto ucrc = static_cast<std::uint32_t>(f.u(4, "uncompressed_crc"));
        const std::string comp = f.str("compression");
        const std::uint64_t clen = f.u(8, "records length");
        f.need(static_cast<std::size_t>(clen), "records");
        const std::uint8_t *cd = f.here();
        std::vector<std::uint8_t> buf;
        const std::uint8_t *rd = cd;
        const std::string cw = at(s.name, pos) + ": Chunk";
        if (comp.empty()) {
          if (clen != usize)
            throw Error(cw + ": uncompressed chunk of " + std::to_string(clen) +
                        " bytes says uncompressed_size " + std::to_string(usize));
        } else if (comp == "zstd" || comp == "lz4") {
          check_chunk_size(usize, clen, cw);
          buf.resize(static_cast<std::size_t>(usize));
          if (comp == "zstd") {
            const std::size_t r = ZSTD_decompress(buf.data(), buf.size(), cd, clen);
            if (ZSTD_isError(r) || r != usize)
              throw Error(cw + ": zstd: " +
                          (ZSTD_isError(r)
                               ? std::string(ZSTD_getErrorName(r))
                               : std::to_string(r) + " bytes, not " + std::to_string(usize)));
          } else {
            LZ4F_dctx *dc = nullptr;
            if (LZ4F_isError(LZ4F_createDecompressionContext(&dc, LZ4F_VERSION)))
              throw Error(ErrorCode::Internal, cw + ": lz4: no decompression context");
            std::size_t out_n = buf.size(), in_n = clen;
            const std::size_t r = LZ4F_decompress(dc, buf.data(), &out_n, cd, &in_n, nullptr);
            LZ4F_freeDecompressionContext(dc);
            if (LZ4F_isError(r) || out_n != usize || r != 0)
              throw Error(cw + ": lz4: " +
                          (LZ4F_isError(r) ? std::string(LZ4F_getErrorName(r))
                                           : std::to_string(out_n) + " bytes of " +
                                                 std::to_string(usize) + " (cut frame?)"));
          }
          rd = buf.data();
        } else {
          throw Error(cw + ": compression \"" + comp + "\": only \"\", zstd and lz4 are read");
        }
        if (ucrc != 0 && crc32(rd, static_cast<std::size_t>(usize)) != ucrc)
          throw Error(cw + ": CRC of the uncompressed records does not match (corrupt chunk)");
        records(s, rd, static_cast<std::size_t>(usize), 0, cw);
        break;
      }
      default: break;  // indexes, attachments, metadata, statistics: not needed
    }
    pos += 9 + static_cast<std::size_t>(len);
  }
}

}  // namespace

void read_mcap_bytes(const std::uint8_t *data, std::size_t size, const std::string &name,
                     Bag &bag) {
  if (size < 8 || std::memcmp(data, kMagic, 8) != 0) throw Error(at(name, 0) + ": no MCAP magic");
  State s;
  s.bag = &bag;
  s.name = name;
  bag.format = "MCAP";
  records(s, data, size, 8, "");
  if (!s.footer)
    throw Error(at(name, size) + ": Footer: truncated: the file ends without a Footer record");
  if (size < 8 || std::memcmp(data + size - 8, kMagic, 8) != 0)
    throw Error(at(name, size - 8) + ": no closing MCAP magic after the Footer (truncated?)");
}

}  // namespace sc::ros
