// strapcal host — PX4 ULog reader (ulog.hpp).
#include "importers/ulog.hpp"

#include <cstring>
#include <limits>
#include <unordered_map>

#include "io/error.hpp"
#include "io/num_cast.hpp"

namespace sc::ulog {
namespace {

const std::uint8_t kMagic[7] = {0x55, 0x4c, 0x6f, 0x67, 0x01, 0x12, 0x35};
const std::uint8_t kSync[8] = {0x2F, 0x73, 0x13, 0x20, 0x25, 0x0C, 0xBB, 0x12};
constexpr std::size_t kHeader = 16;

std::uint16_t u16(const std::uint8_t *p) { return static_cast<std::uint16_t>(p[0] | (p[1] << 8)); }
std::uint32_t u32(const std::uint8_t *p) {
  std::uint32_t v;
  std::memcpy(&v, p, 4);  // little endian host (x86-64, arm64)
  return v;
}
std::uint64_t u64(const std::uint8_t *p) {
  std::uint64_t v;
  std::memcpy(&v, p, 8);
  return v;
}

std::string type_name(std::uint8_t t) {
  switch (t) {
    case 'B': return "FLAG_BITS";
    case 'F': return "FORMAT";
    case 'I': return "INFO";
    case 'M': return "INFO_MULTIPLE";
    case 'P': return "PARAMETER";
    case 'Q': return "PARAMETER_DEFAULT";
    case 'A': return "ADD_LOGGED_MSG";
    case 'R': return "REMOVE_LOGGED_MSG";
    case 'D': return "DATA";
    case 'L': return "LOGGING";
    case 'C': return "LOGGING_TAGGED";
    case 'S': return "SYNC";
    case 'O': return "DROPOUT";
    default: {
      char b[32];
      std::snprintf(b, sizeof b, "message type 0x%02x", t);
      return b;
    }
  }
}

// A field of a FORMAT: base type (a basic type or another format's name), array length, name.
struct FieldDef {
  std::string type, name;
  std::size_t count = 1;
};
struct Format {
  std::vector<FieldDef> fields;
  std::size_t size = 0;          // bytes, nested formats included (0: not computed yet)
  std::size_t trailing_pad = 0;  // bytes of a last _padding field (may be left out of DATA)
};

std::size_t basic_size(const std::string &t) {
  if (t == "int8_t" || t == "uint8_t" || t == "bool" || t == "char") return 1;
  if (t == "int16_t" || t == "uint16_t") return 2;
  if (t == "int32_t" || t == "uint32_t" || t == "float") return 4;
  if (t == "int64_t" || t == "uint64_t" || t == "double") return 8;
  return 0;
}

// Numeric field reader resolved once per subscription.
enum class Num { None, F32, F64, I8, U8, I16, U16, I32, U32, I64, U64 };
Num num_of(const std::string &t) {
  if (t == "float") return Num::F32;
  if (t == "double") return Num::F64;
  if (t == "int8_t") return Num::I8;
  if (t == "uint8_t" || t == "bool") return Num::U8;
  if (t == "int16_t") return Num::I16;
  if (t == "uint16_t") return Num::U16;
  if (t == "int32_t") return Num::I32;
  if (t == "uint32_t") return Num::U32;
  if (t == "int64_t") return Num::I64;
  if (t == "uint64_t") return Num::U64;
  return Num::None;
}
double read_num(Num n, const std::uint8_t *p) {
  switch (n) {
    case Num::F32: {
      float f;
      std::memcpy(&f, p, 4);
      return f;
    }
    case Num::F64: {
      double d;
      std::memcpy(&d, p, 8);
      return d;
    }
    case Num::I8: return static_cast<std::int8_t>(p[0]);
    case Num::U8: return p[0];
    case Num::I16: return static_cast<std::int16_t>(u16(p));
    case Num::U16: return u16(p);
    case Num::I32: return static_cast<std::int32_t>(u32(p));
    case Num::U32: return u32(p);
    case Num::I64: return static_cast<double>(static_cast<std::int64_t>(u64(p)));
    case Num::U64: return static_cast<double>(u64(p));
    case Num::None: break;
  }
  return 0;
}

// Where one top-level field of a format lies.
struct Slot {
  Num num = Num::None;
  std::size_t offset = 0, count = 0, elem = 0;
  bool ok() const { return num != Num::None; }
};

struct Sub {
  std::string topic;
  int instance = 0;
  std::size_t fmt_size = 0, min_size = 0, need = 0;  // need: bytes the decoded slots reach
  std::size_t count_index = 0;
  long imu_index = -1;  // into Log::imu
  Slot ts;              // timestamp (first field, for the listing and the IMU time)
  Slot ts_sample, dev, v[3], temp, acc, acc_rel;
  bool combined = false;
};

class Parser {
 public:
  Parser(const std::uint8_t *d, std::size_t n, const std::string &name, bool allow_trunc)
      : d_(d), n_(n), allow_trunc_(allow_trunc) {
    log_.name = name;
  }
  Log run();

 private:
  [[noreturn]] void fail(std::size_t at, std::uint8_t type, const std::string &what) const {
    throw Error(log_.name + ": byte " + std::to_string(at) + ": " + type_name(type) + ": " + what);
  }
  void on_format(std::size_t at, const std::uint8_t *p, std::size_t len);
  std::size_t format_size(const std::string &name, int depth, std::size_t at);
  void on_add(std::size_t at, const std::uint8_t *p, std::size_t len);
  void on_data(std::size_t at, const std::uint8_t *p, std::size_t len);
  void on_info(std::size_t at, std::uint8_t type, const std::uint8_t *p, std::size_t len);
  Slot slot(const Format &f, const std::string &field, std::size_t at) const;

  const std::uint8_t *d_;
  std::size_t n_;
  bool allow_trunc_;
  Log log_;
  std::unordered_map<std::string, Format> formats_;
  std::unordered_map<std::uint16_t, Sub> subs_;
  std::map<std::pair<std::string, int>, std::size_t> imu_index_;
};

void Parser::on_format(std::size_t at, const std::uint8_t *p, std::size_t len) {
  const std::string s(reinterpret_cast<const char *>(p), len);
  const std::size_t colon = s.find(':');
  if (colon == std::string::npos || colon == 0) fail(at, 'F', "no \"name:\" in \"" + s + "\"");
  const std::string name = s.substr(0, colon);
  Format f;
  std::size_t i = colon + 1;
  while (i < s.size()) {
    const std::size_t semi = s.find(';', i);
    if (semi == std::string::npos) fail(at, 'F', name + ": field without ';' in \"" + s + "\"");
    const std::string item = s.substr(i, semi - i);
    i = semi + 1;
    const std::size_t sp = item.find(' ');
    if (sp == std::string::npos || sp == 0 || sp + 1 == item.size())
      fail(at, 'F', name + ": field \"" + item + "\" is not \"type name\"");
    FieldDef fd;
    fd.type = item.substr(0, sp);
    fd.name = item.substr(sp + 1);
    const std::size_t br = fd.type.find('[');
    if (br != std::string::npos) {
      const std::size_t end = fd.type.find(']', br);
      const std::string num = fd.type.substr(br + 1, end == std::string::npos ? 0 : end - br - 1);
      char *e = nullptr;
      const long c = std::strtol(num.c_str(), &e, 10);
      if (end != fd.type.size() - 1 || num.empty() || *e != '\0' || c <= 0 || c > 65535)
        fail(at, 'F', name + ": bad array type \"" + fd.type + "\"");
      fd.count = static_cast<std::size_t>(c);
      fd.type = fd.type.substr(0, br);
    }
    f.fields.push_back(fd);
  }
  if (f.fields.empty()) fail(at, 'F', name + ": no fields");
  if (!formats_.emplace(name, f).second) fail(at, 'F', "format \"" + name + "\" defined twice");
}

std::size_t Parser::format_size(const std::string &name, int depth, std::size_t at) {
  auto it = formats_.find(name);
  if (it == formats_.end()) fail(at, 'A', "no FORMAT for \"" + name + "\"");
  if (it->second.size) return it->second.size;
  if (depth > 16) fail(at, 'A', "formats nested too deep (a cycle?) at \"" + name + "\"");
  std::size_t total = 0, last = 0;
  for (const FieldDef &fd : it->second.fields) {
    std::size_t es = basic_size(fd.type);
    if (!es) es = format_size(fd.type, depth + 1, at);  // nested format (throws if unknown)
    last = es * fd.count;
    total += last;
  }
  Format &f = formats_.at(name);
  f.size = total;
  f.trailing_pad = f.fields.back().name.rfind("_padding", 0) == 0 ? last : 0;
  return total;
}

Slot Parser::slot(const Format &f, const std::string &field, std::size_t at) const {
  Slot s;
  std::size_t off = 0;
  for (const FieldDef &fd : f.fields) {
    std::size_t es = basic_size(fd.type);
    if (!es) es = formats_.at(fd.type).size;
    if (fd.name == field) {
      s.num = num_of(fd.type);
      if (s.num == Num::None) fail(at, 'A', "field \"" + field + "\" is not a number");
      s.offset = off;
      s.count = fd.count;
      s.elem = es;
      return s;
    }
    off += es * fd.count;
  }
  return s;
}

void Parser::on_add(std::size_t at, const std::uint8_t *p, std::size_t len) {
  if (len < 4) fail(at, 'A', "message of " + std::to_string(len) + " bytes");
  Sub sub;
  sub.instance = p[0];
  const std::uint16_t id = u16(p + 1);
  sub.topic.assign(reinterpret_cast<const char *>(p + 3), len - 3);
  sub.fmt_size = format_size(sub.topic, 0, at);
  const Format &f = formats_.at(sub.topic);
  sub.min_size = sub.fmt_size - f.trailing_pad;
  sub.ts = slot(f, "timestamp", at);
  if (sub.ts.ok() && (sub.ts.num != Num::U64 || sub.ts.count != 1)) sub.ts = Slot{};
  const bool per_axis = sub.topic == "sensor_accel" || sub.topic == "sensor_gyro";
  sub.combined = sub.topic == "sensor_combined";
  auto reach = [&](const Slot &s, std::size_t n) {
    if (s.ok()) sub.need = std::max(sub.need, s.offset + s.elem * n);
  };
  if (per_axis || sub.combined) {
    if (!sub.ts.ok()) fail(at, 'A', sub.topic + ": no uint64_t timestamp field");
    reach(sub.ts, 1);
    if (per_axis) {
      const char *ax[3] = {"x", "y", "z"};
      for (int k = 0; k < 3; ++k) {
        sub.v[k] = slot(f, ax[k], at);
        if (!sub.v[k].ok()) fail(at, 'A', sub.topic + ": no field \"" + ax[k] + "\"");
        reach(sub.v[k], 1);
      }
      sub.ts_sample = slot(f, "timestamp_sample", at);
      sub.dev = slot(f, "device_id", at);
      sub.temp = slot(f, "temperature", at);
      reach(sub.ts_sample, 1);
      reach(sub.dev, 1);
      reach(sub.temp, 1);
    } else {
      sub.v[0] = slot(f, "gyro_rad", at);
      sub.acc = slot(f, "accelerometer_m_s2", at);
      sub.acc_rel = slot(f, "accelerometer_timestamp_relative", at);
      if (!sub.v[0].ok() || sub.v[0].count != 3 || !sub.acc.ok() || sub.acc.count != 3)
        fail(at, 'A', "sensor_combined: no gyro_rad[3] / accelerometer_m_s2[3]");
      reach(sub.v[0], 3);
      reach(sub.acc, 3);
      reach(sub.acc_rel, 1);
    }
    const auto key = std::make_pair(sub.topic, sub.instance);
    auto it = imu_index_.find(key);
    if (it == imu_index_.end()) {
      it = imu_index_.emplace(key, log_.imu.size()).first;
      ImuSeries s;
      s.topic = sub.topic;
      s.instance = sub.instance;
      log_.imu.push_back(std::move(s));
    }
    sub.imu_index = static_cast<long>(it->second);
  }
  if (sub.need > sub.min_size) fail(at, 'A', sub.topic + ": fields beyond the logged size");
  sub.count_index = log_.topics.size();
  TopicCount tc;
  tc.topic = sub.topic;
  tc.instance = sub.instance;
  log_.topics.push_back(tc);
  subs_[id] = sub;  // a msg_id may be reused after REMOVE_LOGGED_MSG
}

void Parser::on_data(std::size_t at, const std::uint8_t *p, std::size_t len) {
  if (len < 2) fail(at, 'D', "message of " + std::to_string(len) + " bytes");
  const std::uint16_t id = u16(p);
  auto it = subs_.find(id);
  if (it == subs_.end()) fail(at, 'D', "msg_id " + std::to_string(id) + " was never subscribed");
  const Sub &sub = it->second;
  const std::uint8_t *q = p + 2;
  const std::size_t n = len - 2;
  if (n < sub.min_size || n > sub.fmt_size)
    fail(at, 'D',
         sub.topic + ": " + std::to_string(n) + " data bytes, its format has " +
             std::to_string(sub.fmt_size));
  TopicCount &tc = log_.topics[sub.count_index];
  if (sub.ts.ok()) {
    const std::uint64_t t = u64(q + sub.ts.offset);
    if (tc.messages == 0) tc.first_us = t;
    tc.last_us = t;
  }
  ++tc.messages;
  if (sub.imu_index < 0) return;
  ImuSeries &s = log_.imu[static_cast<std::size_t>(sub.imu_index)];
  const std::uint64_t t = sub.ts_sample.ok() && sub.ts_sample.num == Num::U64
                              ? u64(q + sub.ts_sample.offset)
                              : u64(q + sub.ts.offset);
  s.t_us.push_back(t);
  if (sub.combined) {
    for (int k = 0; k < 3; ++k) {
      s.a[k].push_back(static_cast<float>(read_num(sub.v[0].num, q + sub.v[0].offset + 4 * k)));
      s.b[k].push_back(static_cast<float>(read_num(sub.acc.num, q + sub.acc.offset + 4 * k)));
    }
    s.tb_us.push_back(sub.acc_rel.ok() ? static_cast<std::int64_t>(
                                             read_num(sub.acc_rel.num, q + sub.acc_rel.offset))
                                       : 0);
    return;
  }
  for (int k = 0; k < 3; ++k)
    s.a[k].push_back(static_cast<float>(read_num(sub.v[k].num, q + sub.v[k].offset)));
  if (sub.temp.ok())
    s.temp_degc.push_back(static_cast<float>(read_num(sub.temp.num, q + sub.temp.offset)));
  if (sub.dev.ok()) {
    const auto dev = saturate_cast<std::uint32_t>(read_num(sub.dev.num, q + sub.dev.offset));
    if (s.t_us.size() > 1 && dev != s.device_id) s.device_id_changed = true;
    s.device_id = dev;
  }
}

void Parser::on_info(std::size_t at, std::uint8_t type, const std::uint8_t *p, std::size_t len) {
  const std::size_t skip = type == 'M' || type == 'Q' ? 1 : 0;  // is_continued / default_types
  if (len < skip + 1 || p[skip] + skip + 1 > len)
    fail(at, type, "key length beyond the message (" + std::to_string(len) + " bytes)");
  const std::size_t klen = p[skip];
  const std::string key(reinterpret_cast<const char *>(p + skip + 1), klen);
  if (type != 'I') return;
  const std::size_t sp = key.find(' ');
  if (key.rfind("char[", 0) == 0 && sp != std::string::npos)
    log_.info[key.substr(sp + 1)].assign(reinterpret_cast<const char *>(p + skip + 1 + klen),
                                         len - skip - 1 - klen);
}

// A log cut by a power loss or a full card is common: say how to read what it holds.
constexpr const char *kTruncHint =
    " (a cut log: --allow-truncated reads it up to the last whole message)";

Log Parser::run() {
  if (!has_magic(d_, n_))
    throw Error(log_.name + ": byte 0: header: not a ULog (magic \"ULog\" 01 12 35 missing)");
  if (n_ < kHeader)
    throw Error(log_.name + ": byte 0: header: truncated: " + std::to_string(n_) +
                " bytes, the header has 16");
  log_.version = d_[7];
  log_.start_us = u64(d_ + 8);
  std::vector<std::uint64_t> appended;
  std::size_t next_app = 0, pos = kHeader;
  bool first = true;
  while (pos < n_) {
    if (next_app < appended.size() && pos == appended[next_app]) ++next_app;
    if (pos + 3 > n_) {
      if (allow_trunc_) {
        log_.truncated_bytes = n_ - pos;
        break;
      }
      throw Error(log_.name + ": byte " + std::to_string(pos) + ": truncated: " +
                  std::to_string(n_ - pos) + " bytes left, a message header has 3" + kTruncHint);
    }
    const std::size_t len = u16(d_ + pos);
    const std::uint8_t type = d_[pos + 2];
    // The logger may have stopped inside a message where appended data begins: skip to it.
    if (next_app < appended.size() && pos + 3 + len > appended[next_app]) {
      pos = static_cast<std::size_t>(appended[next_app]);
      ++next_app;
      ++log_.appended_parts;
      continue;
    }
    if (pos + 3 + len > n_) {
      if (allow_trunc_) {
        log_.truncated_bytes = n_ - pos;
        break;
      }
      fail(pos, type,
           "truncated: the message has " + std::to_string(len) + " bytes, the file " +
               std::to_string(n_ - pos - 3) + " more" + kTruncHint);
    }
    const std::uint8_t *p = d_ + pos + 3;
    switch (type) {
      case 'B': {
        if (!first) fail(pos, type, "not the first message");
        if (len < 40) fail(pos, type, "message of " + std::to_string(len) + " bytes (40 needed)");
        if (p[8] & ~1u) fail(pos, type, "unknown incompatible flags: the log cannot be read");
        for (int k = 9; k < 16; ++k)
          if (p[k]) fail(pos, type, "unknown incompatible flags: the log cannot be read");
        if (p[8] & 1u)
          for (int k = 0; k < 3; ++k) {
            const std::uint64_t off = u64(p + 16 + 8 * k);
            if (!off) continue;
            if (off <= pos || off > n_ || (!appended.empty() && off <= appended.back()))
              fail(pos, type, "appended offset " + std::to_string(off) + " outside the file");
            appended.push_back(off);
          }
        break;
      }
      case 'F': on_format(pos, p, len); break;
      case 'I':
      case 'M':
      case 'P':
      case 'Q': on_info(pos, type, p, len); break;
      case 'A': on_add(pos, p, len); break;
      case 'R':
        if (len < 2) fail(pos, type, "message of " + std::to_string(len) + " bytes");
        subs_.erase(u16(p));
        break;
      case 'D': on_data(pos, p, len); break;
      case 'L':
        if (len < 9) fail(pos, type, "message of " + std::to_string(len) + " bytes");
        break;
      case 'C':
        if (len < 11) fail(pos, type, "message of " + std::to_string(len) + " bytes");
        break;
      case 'S':
        if (len < 8 || std::memcmp(p, kSync, 8) != 0) fail(pos, type, "bad sync magic");
        break;
      case 'O':
        if (len < 2) fail(pos, type, "message of " + std::to_string(len) + " bytes");
        ++log_.dropouts;
        log_.dropout_s += u16(p) * 1e-3;
        break;
      default: fail(pos, type, "unknown message type (corrupt log?)");
    }
    first = false;
    pos += 3 + len;
  }
  return std::move(log_);
}

}  // namespace

bool has_magic(const std::uint8_t *data, std::size_t size) {
  return size >= 7 && std::memcmp(data, kMagic, 7) == 0;
}

Log parse(const std::uint8_t *data, std::size_t size, const std::string &name,
          bool allow_truncated) {
  return Parser(data, size, name, allow_truncated).run();
}

}  // namespace sc::ulog
