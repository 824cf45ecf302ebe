// strapcal host — ArduPilot DataFlash reader (dataflash.hpp).
#include "importers/dataflash.hpp"

#include <cmath>
#include <cstring>

#include "io/error.hpp"
#include "io/num_cast.hpp"

namespace sc::dataflash {
namespace {

constexpr std::uint8_t kH1 = 0xA3, kH2 = 0x95, kFmt = 128;

std::size_t char_size(char c) {
  switch (c) {
    case 'b':
    case 'B':
    case 'M': return 1;
    case 'h':
    case 'H':
    case 'c':
    case 'C': return 2;
    case 'i':
    case 'I':
    case 'f':
    case 'e':
    case 'E':
    case 'L':
    case 'n': return 4;
    case 'd':
    case 'q':
    case 'Q': return 8;
    case 'N': return 16;
    case 'Z':
    case 'a': return 64;
    default: return 0;
  }
}

double read_num(char c, const std::uint8_t *p) {
  switch (c) {
    case 'b': return static_cast<std::int8_t>(p[0]);
    case 'B':
    case 'M': return p[0];
    case 'h': {
      std::int16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case 'H': {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case 'c': {
      std::int16_t v;
      std::memcpy(&v, p, 2);
      return v * 0.01;
    }
    case 'C': {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return v * 0.01;
    }
    case 'i':
    case 'L': {
      std::int32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case 'I': {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case 'e': {
      std::int32_t v;
      std::memcpy(&v, p, 4);
      return v * 0.01;
    }
    case 'E': {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return v * 0.01;
    }
    case 'f': {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case 'd': {
      double v;
      std::memcpy(&v, p, 8);
      return v;
    }
    case 'q': {
      std::int64_t v;
      std::memcpy(&v, p, 8);
      return static_cast<double>(v);
    }
    case 'Q': {
      std::uint64_t v;
      std::memcpy(&v, p, 8);
      return static_cast<double>(v);
    }
    default: return 0;
  }
}

struct Field {
  char c = 0;
  std::size_t off = 0;
  bool ok() const { return c != 0; }
};

enum class Kind { Other, Imu, Isbh, Isbd };

struct Type {
  bool defined = false;
  std::string name;
  std::size_t len = 0;  // whole record, header included
  Kind kind = Kind::Other;
  int fixed_instance = 0;
  Field time, inst, g[3], a[3], temp;             // IMU
  Field seq, stype, mul, count, sample_us, rate;  // ISBH (seq also ISBD's N)
  Field dseq, x[3];                               // ISBD
};

std::string trim(const char *p, std::size_t n) {
  std::size_t k = 0;
  while (k < n && p[k]) ++k;
  return std::string(p, k);
}

struct Header {
  int instance = 0, gyro = 0;
  double mul = 1, rate = 0;
  std::uint64_t sample_us = 0;
  std::size_t count = 0;
};

class Parser {
 public:
  Parser(const std::uint8_t *d, std::size_t n, const std::string &name, bool allow)
      : d_(d), n_(n), allow_(allow) {
    log_.name = name;
  }
  Log run();

 private:
  [[noreturn]] void fail(std::size_t at, const std::string &rec, const std::string &what) const {
    throw Error(log_.name + ": byte " + std::to_string(at) + ": " + rec + ": " + what);
  }
  void on_fmt(std::size_t at, const std::uint8_t *p);
  void on_imu(const Type &t, const std::uint8_t *p);
  void on_isbh(const Type &t, const std::uint8_t *p);
  void on_isbd(std::size_t at, const Type &t, const std::uint8_t *p);
  BatchSamples &batch(int inst, bool gyro);

  const std::uint8_t *d_;
  std::size_t n_;
  bool allow_;
  Log log_;
  Type types_[256];
  std::map<int, std::size_t> imu_index_;
  std::map<int, Header> headers_;  // by ISBH seqno
};

void Parser::on_fmt(std::size_t at, const std::uint8_t *p) {
  const std::uint8_t id = p[0];
  Type t;
  t.defined = true;
  t.len = p[1];
  t.name = trim(reinterpret_cast<const char *>(p + 2), 4);
  const std::string format = trim(reinterpret_cast<const char *>(p + 6), 16);
  const std::string labels = trim(reinterpret_cast<const char *>(p + 22), 64);
  const std::string rec = "FMT of type " + std::to_string(id) + " (\"" + t.name + "\")";
  std::vector<std::string> names;
  std::size_t start = 0;
  while (start <= labels.size()) {
    const std::size_t comma = labels.find(',', start);
    names.push_back(
        labels.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (labels.empty()) names.clear();
  if (names.size() != format.size())
    fail(at, rec,
         std::to_string(format.size()) + " format characters but " + std::to_string(names.size()) +
             " labels");
  std::size_t off = 3;
  std::map<std::string, Field> by_name;
  for (std::size_t k = 0; k < format.size(); ++k) {
    const std::size_t sz = char_size(format[k]);
    if (!sz) fail(at, rec, std::string("unknown format character '") + format[k] + "'");
    if (!by_name.emplace(names[k], Field{format[k], off}).second)
      fail(at, rec, "label \"" + names[k] + "\" repeated");
    off += sz;
  }
  if (off != t.len)
    fail(at, rec,
         "length " + std::to_string(t.len) + " but the format \"" + format + "\" makes " +
             std::to_string(off));
  if (id == kFmt) {
    if (t.name != "FMT" || t.len != 89) fail(at, rec, "the FMT record's own FMT is not FMT/89");
    types_[id] = t;
    return;
  }
  auto get = [&](const char *nm) {
    auto it = by_name.find(nm);
    return it == by_name.end() ? Field{} : it->second;
  };
  if (t.name == "IMU" || t.name == "IMU2" || t.name == "IMU3") {
    t.kind = Kind::Imu;
    t.fixed_instance = t.name == "IMU" ? 0 : t.name[3] - '1';
    t.time = get("TimeUS");
    t.inst = get("I");
    const char *gn[3] = {"GyrX", "GyrY", "GyrZ"}, *an[3] = {"AccX", "AccY", "AccZ"};
    for (int k = 0; k < 3; ++k) {
      t.g[k] = get(gn[k]);
      t.a[k] = get(an[k]);
      if (!t.g[k].ok() || !t.a[k].ok()) fail(at, rec, "no GyrX/Y/Z and AccX/Y/Z fields");
    }
    if (!t.time.ok()) fail(at, rec, "no TimeUS field");
    t.temp = get("T");
  } else if (t.name == "ISBH") {
    t.kind = Kind::Isbh;
    t.seq = get("N");
    t.stype = get("type");
    t.inst = get("instance");
    t.mul = get("mul");
    t.count = get("smp_cnt");
    t.sample_us = get("SampleUS");
    t.rate = get("smp_rate");
    if (!t.seq.ok() || !t.stype.ok() || !t.inst.ok() || !t.mul.ok() || !t.sample_us.ok() ||
        !t.rate.ok())
      fail(at, rec, "missing one of N, type, instance, mul, SampleUS, smp_rate");
  } else if (t.name == "ISBD") {
    t.kind = Kind::Isbd;
    t.seq = get("N");
    t.dseq = get("seqno");
    const char *xn[3] = {"x", "y", "z"};
    for (int k = 0; k < 3; ++k) {
      t.x[k] = get(xn[k]);
      if (!t.x[k].ok() || t.x[k].c != 'a') fail(at, rec, "x, y, z are not int16[32] ('a')");
    }
    if (!t.seq.ok() || !t.dseq.ok()) fail(at, rec, "missing N or seqno");
  }
  types_[id] = t;
}

void Parser::on_imu(const Type &t, const std::uint8_t *p) {
  const int inst =
      t.inst.ok() ? saturate_cast<int>(read_num(t.inst.c, p + t.inst.off)) : t.fixed_instance;
  auto it = imu_index_.find(inst);
  if (it == imu_index_.end()) {
    it = imu_index_.emplace(inst, log_.imu.size()).first;
    ImuRecords r;
    r.instance = inst;
    r.name = t.name;
    log_.imu.push_back(std::move(r));
  }
  ImuRecords &r = log_.imu[it->second];
  r.t_us.push_back(saturate_cast<std::uint64_t>(read_num(t.time.c, p + t.time.off)));
  for (int k = 0; k < 3; ++k) {
    r.gyr[k].push_back(static_cast<float>(read_num(t.g[k].c, p + t.g[k].off)));
    r.acc[k].push_back(static_cast<float>(read_num(t.a[k].c, p + t.a[k].off)));
  }
  if (t.temp.ok()) r.temp_degc.push_back(static_cast<float>(read_num(t.temp.c, p + t.temp.off)));
}

BatchSamples &Parser::batch(int inst, bool gyro) {
  for (auto &b : log_.isb)
    if (b.instance == inst && b.gyro == gyro) return b;
  BatchSamples b;
  b.instance = inst;
  b.gyro = gyro;
  log_.isb.push_back(b);
  return log_.isb.back();
}

void Parser::on_isbh(const Type &t, const std::uint8_t *p) {
  Header h;
  h.instance = saturate_cast<int>(read_num(t.inst.c, p + t.inst.off));
  h.gyro = static_cast<int>(read_num(t.stype.c, p + t.stype.off));
  h.mul = read_num(t.mul.c, p + t.mul.off);
  h.rate = read_num(t.rate.c, p + t.rate.off);
  h.sample_us = saturate_cast<std::uint64_t>(read_num(t.sample_us.c, p + t.sample_us.off));
  h.count = t.count.ok() ? static_cast<std::size_t>(read_num(t.count.c, p + t.count.off)) : 0;
  headers_[static_cast<int>(read_num(t.seq.c, p + t.seq.off))] = h;
  BatchSamples &b = batch(h.instance, h.gyro == 1);
  b.rate_hz = h.rate;
  ++b.batches;
}

void Parser::on_isbd(std::size_t at, const Type &t, const std::uint8_t *p) {
  const int seq = static_cast<int>(read_num(t.seq.c, p + t.seq.off));
  auto it = headers_.find(seq);
  if (it == headers_.end()) return;  // its header is before the start of the log
  const Header &h = it->second;
  if (!(h.mul > 0) || !(h.rate > 0))
    fail(at, "ISBD",
         "its ISBH has multiplier " + std::to_string(h.mul) + ", rate " + std::to_string(h.rate));
  const auto dseq = static_cast<std::size_t>(read_num(t.dseq.c, p + t.dseq.off));
  BatchSamples &b = batch(h.instance, h.gyro == 1);
  for (std::size_t k = 0; k < 32; ++k) {
    const std::size_t idx = 32 * dseq + k;
    if (h.count && idx >= h.count) break;
    b.t_us.push_back(h.sample_us + static_cast<std::uint64_t>(std::llround(idx * 1e6 / h.rate)));
    for (int a = 0; a < 3; ++a) {
      std::int16_t v;
      std::memcpy(&v, p + t.x[a].off + 2 * k, 2);
      b.v[a].push_back(static_cast<float>(v / h.mul));
    }
  }
}

// A log cut by a power loss or a full card is common: say how to read what it holds.
constexpr const char *kTruncHint =
    " (a cut log: --allow-truncated reads it up to the last whole record)";

Log Parser::run() {
  // FMT's own definition is fixed; a log's first record is normally FMT of FMT.
  Type fmt;
  fmt.defined = true;
  fmt.name = "FMT";
  fmt.len = 89;
  types_[kFmt] = fmt;
  std::size_t pos = 0;
  while (pos < n_) {
    if (pos + 3 > n_) {
      if (allow_) {
        log_.truncated_bytes = n_ - pos;
        break;
      }
      fail(pos, "record header",
           "truncated: " + std::to_string(n_ - pos) + " bytes left" + kTruncHint);
    }
    if (d_[pos] != kH1 || d_[pos + 1] != kH2)
      fail(pos, "record header", "no A3 95 where a record starts (corrupt log?)");
    const std::uint8_t id = d_[pos + 2];
    const Type &t = types_[id];
    if (!t.defined) fail(pos, "type " + std::to_string(id), "no FMT record defines this type");
    if (pos + t.len > n_) {
      if (allow_) {
        log_.truncated_bytes = n_ - pos;
        break;
      }
      fail(pos, t.name,
           "truncated: the record has " + std::to_string(t.len) + " bytes, the file " +
               std::to_string(n_ - pos) + " left" + kTruncHint);
    }
    const std::uint8_t *p = d_ + pos;
    ++log_.counts[t.name];
    switch (t.kind) {
      case Kind::Imu: on_imu(t, p); break;
      case Kind::Isbh: on_isbh(t, p); break;
      case Kind::Isbd: on_isbd(pos, t, p); break;
      case Kind::Other:
        if (id == kFmt) on_fmt(pos, p + 3);
        break;
    }
    pos += t.len;
  }
  return std::move(log_);
}

}  // namespace

bool has_magic(const std::uint8_t *data, std::size_t size) {
  // A DataFlash log starts with a record: A3 95, then (in every ArduPilot log) FMT's own FMT.
  return size >= 3 && data[0] == kH1 && data[1] == kH2 && data[2] == kFmt;
}

Log parse(const std::uint8_t *data, std::size_t size, const std::string &name,
          bool allow_truncated) {
  return Parser(data, size, name, allow_truncated).run();
}

}  // namespace sc::dataflash
