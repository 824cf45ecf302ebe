// strapcal host — ROS 1 bag reader, format 2.0 (ros_bag.hpp). Hand-written from the format's
// documentation (wiki.ros.org/Bags/Format/2.0): no reader outside ROS itself (rosbag_storage,
// not in Debian bookworm) exists for C++. Magic "#ROSBAG V2.0\n", then records of
// header_len (uint32 LE), header (fields: uint32 length, "name=value"), data_len, data. The
// op field says what a record is: 0x03 bag header, 0x05 chunk (compression none / bz2 / lz4,
// size = uncompressed size; its data holds records), 0x07 connection (conn, topic; data: a
// header with type, md5sum, message_definition), 0x02 message data (conn, time = uint32 sec,
// uint32 nsec), 0x04 index data and 0x06 chunk info (skipped: the chunks are read in file
// order, and the connection records come again after the index; duplicates are merged).
#include <bzlib.h>
#include <lz4frame.h>

#include <cstdio>
#include <cstring>
#include <map>

#include "io/error.hpp"
#include "importers/ros_bag.hpp"

namespace sc::ros {
namespace {

const char kMagic[] = "#ROSBAG V2.0\n";
constexpr std::size_t kMagicLen = sizeof kMagic - 1;

std::string op_str(std::uint8_t op) {
  static const char *names[] = {"",      "",      "message data", "bag header",
                                "index", "chunk", "chunk info",   "connection"};
  char b[40];
  std::snprintf(b, sizeof b, "0x%02x%s%s%s", op, op < 8 && op > 1 ? " (" : "",
                op < 8 ? names[op] : "", op < 8 && op > 1 ? ")" : "");
  return b;
}

std::uint32_t le32(const std::uint8_t *p) {
  return std::uint32_t{p[0]} | (std::uint32_t{p[1]} << 8) | (std::uint32_t{p[2]} << 16) |
         (std::uint32_t{p[3]} << 24);
}

// The fields of a record header (or of a connection record's data).
std::map<std::string, std::string> fields(const std::uint8_t *d, std::size_t n,
                                          const std::string &where) {
  std::map<std::string, std::string> out;
  std::size_t pos = 0;
  while (pos < n) {
    if (n - pos < 4)
      throw Error(where + ": header field at byte " + std::to_string(pos) + ": truncated");
    const std::uint32_t len = le32(d + pos);
    pos += 4;
    if (len > n - pos)
      throw Error(where + ": header field at byte " + std::to_string(pos - 4) + " of " +
                  std::to_string(len) + " bytes runs past the header (" + std::to_string(n) +
                  " bytes; corrupt?)");
    const auto *b = reinterpret_cast<const char *>(d + pos);
    const void *eq = std::memchr(b, '=', len);
    if (!eq)
      throw Error(where + ": header field at byte " + std::to_string(pos - 4) +
                  ": no '=' (corrupt?)");
    const auto k = static_cast<std::size_t>(static_cast<const char *>(eq) - b);
    out[std::string(b, k)] = std::string(b + k + 1, len - k - 1);
    pos += len;
  }
  return out;
}

std::uint64_t field_uint(const std::map<std::string, std::string> &f, const char *name,
                         std::size_t size, const std::string &where) {
  const auto it = f.find(name);
  if (it == f.end() || it->second.size() != size)
    throw Error(where + ": no " + std::to_string(size) + "-byte field '" + name + "'");
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < size; ++i)
    v |= std::uint64_t{static_cast<std::uint8_t>(it->second[i])} << (8 * i);
  return v;
}

struct State {
  Bag *bag;
  std::string name;
  std::map<std::uint32_t, std::size_t> conns;  // conn -> bag topic
  std::uint64_t index_pos = 0;
};

void records(State &s, const std::uint8_t *d, std::size_t n, std::size_t start,
             const std::string &in_chunk) {
  std::size_t pos = start;
  while (pos < n) {
    const std::string where = in_chunk.empty()
                                  ? s.name + ": byte " + std::to_string(pos)
                                  : in_chunk + ", byte " + std::to_string(pos) + " of its records";
    const char *cut = in_chunk.empty() ? " more in the file" : " more in the chunk";
    if (n - pos < 4)
      throw Error(where + ": record: truncated: " + std::to_string(n - pos) + " bytes");
    const std::uint32_t hlen = le32(d + pos);
    if (hlen > n - pos - 4)
      throw Error(where + ": record header: truncated: " + std::to_string(hlen) + " bytes, " +
                  std::to_string(n - pos - 4) + cut);
    const auto h = fields(d + pos + 4, hlen, where + ": record header");
    const auto op_it = h.find("op");
    if (op_it == h.end() || op_it->second.size() != 1)
      throw Error(where + ": record header without a 1-byte op field (corrupt?)");
    const auto op = static_cast<std::uint8_t>(op_it->second[0]);
    const std::size_t dpos = pos + 4 + hlen;
    if (n - dpos < 4)
      throw Error(where + ": record data length: truncated: " + std::to_string(n - dpos) +
                  " bytes" + cut);
    const std::uint32_t dlen = le32(d + dpos);
    if (dlen > n - dpos - 4)
      throw Error(where + ": op " + op_str(op) + " record data: truncated: " +
                  std::to_string(dlen) + " bytes, " + std::to_string(n - dpos - 4) + cut);
    const std::uint8_t *data = d + dpos + 4;
    if (op == 0x07) {  // connection
      const auto conn =
          static_cast<std::uint32_t>(field_uint(h, "conn", 4, where + ": connection"));
      const auto c = fields(data, dlen, where + ": connection data");
      const auto t = h.find("topic"), ty = c.find("type");
      if (t == h.end() || ty == c.end())
        throw Error(where + ": connection " + std::to_string(conn) + " without topic or type");
      s.conns[conn] = topic_index(*s.bag, t->second, ty->second, "ros1");
    } else if (op == 0x02) {  // message data
      const auto conn = static_cast<std::uint32_t>(field_uint(h, "conn", 4, where + ": message"));
      const std::uint64_t tm = field_uint(h, "time", 8, where + ": message");
      const auto it = s.conns.find(conn);
      if (it == s.conns.end())
        throw Error(where + ": message of connection " + std::to_string(conn) +
                    " before its connection record");
      Topic &t = s.bag->topics[it->second];
      const std::int64_t ns = static_cast<std::int64_t>(tm & 0xFFFFFFFFu) * 1000000000LL +
                              static_cast<std::int64_t>(tm >> 32);
      if (is_imu_type(t.type) || is_temperature_type(t.type))
        add_message(t, ns, data, dlen, [&] { return where + ": message (" + t.name + ")"; });
      else
        add_message(t, ns, nullptr, 0, nullptr);
    } else if (op == 0x05) {  // chunk
      if (!in_chunk.empty()) throw Error(where + ": a chunk inside a chunk (corrupt?)");
      const auto c = h.find("compression");
      const std::uint64_t size = field_uint(h, "size", 4, where + ": chunk");
      const std::string cw = where + ": chunk";
      if (c == h.end()) throw Error(where + ": chunk without compression field");
      std::vector<std::uint8_t> buf;
      const std::uint8_t *rd = data;
      if (c->second == "none") {
        if (size != dlen)
          throw Error(cw + ": size " + std::to_string(size) + ", data " + std::to_string(dlen));
      } else if (c->second == "bz2") {
        check_chunk_size(size, dlen, cw);
        buf.resize(static_cast<std::size_t>(size));
        unsigned int out_n = static_cast<unsigned int>(size);
        const int rc = BZ2_bzBuffToBuffDecompress(
            reinterpret_cast<char *>(buf.data()), &out_n,
            const_cast<char *>(reinterpret_cast<const char *>(data)), dlen, 0, 0);
        if (rc != BZ_OK || out_n != size)
          throw Error(cw + ": bz2: " +
                      (rc != BZ_OK
                           ? "error " + std::to_string(rc) + " (corrupt data)"
                           : std::to_string(out_n) + " bytes, not " + std::to_string(size)));
        rd = buf.data();
      } else if (c->second == "lz4") {
        check_chunk_size(size, dlen, cw);
        buf.resize(static_cast<std::size_t>(size));
        LZ4F_dctx *dc = nullptr;
        if (LZ4F_isError(LZ4F_createDecompressionContext(&dc, LZ4F_VERSION)))
          throw Error(ErrorCode::Internal, cw + ": lz4: no decompression context");
        std::size_t out_n = buf.size(), in_n = dlen;
        const std::size_t r = LZ4F_decompress(dc, buf.data(), &out_n, data, &in_n, nullptr);
        LZ4F_freeDecompressionContext(dc);
        if (LZ4F_isError(r) || out_n != size)
          throw Error(cw + ": lz4: " +
                      (LZ4F_isError(r)
                           ? std::string(LZ4F_getErrorName(r))
                           : std::to_string(out_n) + " bytes of " + std::to_string(size)));
        rd = buf.data();
      } else {
        throw Error(cw + ": compression \"" + c->second + "\": only none, bz2 and lz4 are read");
      }
      records(s, rd, static_cast<std::size_t>(size), 0, cw);
    } else if (op == 0x03) {  // bag header: where the index starts (0: not indexed)
      s.index_pos = field_uint(h, "index_pos", 8, where + ": bag header");
    } else if (op != 0x04 && op != 0x06) {
      throw Error(where + ": unknown op " + op_str(op) + " (corrupt?)");
    }
    pos = dpos + 4 + dlen;
  }
}

}  // namespace

bool has_ros1_magic(const std::uint8_t *data, std::size_t size) {
  return size >= kMagicLen && std::memcmp(data, kMagic, kMagicLen) == 0;
}

void read_ros1_bytes(const std::uint8_t *data, std::size_t size, const std::string &name,
                     Bag &bag) {
  if (!has_ros1_magic(data, size)) throw Error(name + ": byte 0: no \"#ROSBAG V2.0\" magic");
  State s;
  s.bag = &bag;
  s.name = name;
  bag.format = "ROS 1 bag (format 2.0)";
  records(s, data, size, kMagicLen, "");
  // A bag cut between two records: the index the bag header points to is missing.
  if (s.index_pos > size)
    throw Error(name + ": byte " + std::to_string(size) +
                ": truncated: the bag header's index_pos is " + std::to_string(s.index_pos) +
                ", past the end of the file");
}

}  // namespace sc::ros
