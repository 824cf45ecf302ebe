// strapcal host — ROS bags: detection, rosbag2 directories, the SQLite3 (.db3) storage
// (ros_bag.hpp; MCAP is in ros_mcap.cpp).
#include "importers/ros_bag.hpp"

#include <sqlite3.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "io/error.hpp"

namespace sc::ros {
namespace {

namespace fs = std::filesystem;

const char kSqliteMagic[] = "SQLite format 3";  // and its NUL: 16 bytes
const std::uint8_t kMcapMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

BagKind file_kind(const std::string &path) {
  std::ifstream f(path, std::ios::binary);
  std::uint8_t b[16] = {0};
  f.read(reinterpret_cast<char *>(b), sizeof b);
  const auto n = static_cast<std::size_t>(f.gcount());
  if (n == 16 && std::memcmp(b, kSqliteMagic, 16) == 0) return BagKind::Db3;
  if (n >= 8 && std::memcmp(b, kMcapMagic, 8) == 0) return BagKind::Mcap;
  if (has_ros1_magic(b, n)) return BagKind::Ros1;
  return BagKind::None;
}

// The storage files of a rosbag2 directory, in the order of their split index.
std::vector<std::string> dir_files(const std::string &dir, BagKind *kind) {
  std::vector<std::pair<long, std::string>> found;
  *kind = BagKind::None;
  std::error_code ec;
  for (const auto &e : fs::directory_iterator(dir, ec)) {
    const std::string ext = e.path().extension().string();
    if (ext != ".db3" && ext != ".mcap") continue;
    const BagKind k = ext == ".db3" ? BagKind::Db3 : BagKind::Mcap;
    if (*kind != BagKind::None && *kind != k)
      throw Error(dir + ": a rosbag2 directory with both .db3 and .mcap files");
    *kind = k;
    const std::string stem = e.path().stem().string();
    const std::size_t us = stem.find_last_of('_');
    long idx = 0;
    if (us != std::string::npos) idx = std::strtol(stem.c_str() + us + 1, nullptr, 10);
    found.emplace_back(idx, e.path().string());
  }
  std::sort(found.begin(), found.end());
  std::vector<std::string> out;
  out.reserve(found.size());
  for (auto &f : found) out.push_back(f.second);
  return out;
}

std::vector<std::uint8_t> read_bytes(const std::string &path) {
  std::FILE *f = std::fopen(path.c_str(), "rb");
  if (!f) throw Error(ErrorCode::Io, path + ": cannot open: " + std::strerror(errno));
  std::vector<std::uint8_t> data;
  if (std::fseek(f, 0, SEEK_END) == 0) {
    const long size = std::ftell(f);
    if (size > 0) data.resize(static_cast<std::size_t>(size));
    std::rewind(f);
  }
  const std::size_t got = data.empty() ? 0 : std::fread(data.data(), 1, data.size(), f);
  const bool bad = std::ferror(f) != 0 || got != data.size();
  std::fclose(f);
  if (bad) throw Error(ErrorCode::Io, path + ": read error");
  return data;
}

std::uint32_t be32(const std::uint8_t *p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         p[3];
}

// A cut .db3 is refused before SQLite sees it: the header (sqlite.org/fileformat.html, 1.3)
// has the page size at offset 16 and, valid when the change counter at 24 equals the
// version-valid-for number at 92, the page count at 28.
void check_db3_size(const std::string &path) {
  std::ifstream f(path, std::ios::binary | std::ios::ate);
  const auto size = static_cast<std::uint64_t>(f.tellg());
  f.seekg(0);
  std::uint8_t h[100] = {0};
  f.read(reinterpret_cast<char *>(h), sizeof h);
  if (static_cast<std::size_t>(f.gcount()) < sizeof h)
    throw Error(path + ": byte " + std::to_string(size) +
                ": SQLite header: truncated: the file has " + std::to_string(size) +
                " bytes, the header 100");
  std::uint64_t page = (std::uint32_t{h[16]} << 8) | h[17];
  if (page == 1) page = 65536;
  if (page < 512 || (page & (page - 1)) != 0)
    throw Error(path + ": byte 16: SQLite header: page size " + std::to_string(page) +
                " is not a power of two from 512 to 65536 (corrupt database?)");
  const std::uint64_t pages = be32(h + 28);
  const bool valid = pages != 0 && be32(h + 24) == be32(h + 92);
  if (size % page != 0 || (valid && pages * page > size))
    throw Error(path + ": byte " + std::to_string(size) + ": SQLite database: truncated: " +
                (valid ? "the header says " + std::to_string(pages) + " pages of " +
                             std::to_string(page) + " bytes (" + std::to_string(pages * page) +
                             " bytes)"
                       : "not a whole number of " + std::to_string(page) + "-byte pages") +
                ", the file has " + std::to_string(size));
}

// A file name as an SQLite URI (sqlite.org/uri.html): '%', '?' and '#' escaped.
std::string sqlite_uri(const std::string &path) {
  std::string u = "file:";
  for (char c : path) {
    if (c == '%' || c == '?' || c == '#') {
      char b[4];
      std::snprintf(b, sizeof b, "%%%02X", static_cast<unsigned char>(c));
      u += b;
    } else {
      u += c;
    }
  }
  return u + "?immutable=1";
}

class Db {
 public:
  explicit Db(const std::string &path) : path_(path) {
    const int rc = sqlite3_open_v2(sqlite_uri(path).c_str(), &db_,
                                   SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, nullptr);
    if (rc != SQLITE_OK) fail("open", rc);
  }
  ~Db() {
    if (st_) sqlite3_finalize(st_);
    sqlite3_close(db_);
  }
  Db(const Db &) = delete;
  Db &operator=(const Db &) = delete;

  void prepare(const char *sql, const char *what) {
    if (st_) sqlite3_finalize(st_);
    st_ = nullptr;
    const int rc = sqlite3_prepare_v2(db_, sql, -1, &st_, nullptr);
    if (rc != SQLITE_OK) fail(what, rc);
  }
  // True while there is a row; throws on an error with `what` naming where.
  bool step(const std::string &what) {
    const int rc = sqlite3_step(st_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    fail(what, rc);
  }
  bool step_messages(std::int64_t last_row) {  // the message made only on an error
    const int rc = sqlite3_step(st_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    fail("table messages after row id " + std::to_string(last_row), rc);
  }
  sqlite3_stmt *st() { return st_; }
  std::string text(int col) {
    const unsigned char *t = sqlite3_column_text(st_, col);
    return t ? reinterpret_cast<const char *>(t) : "";
  }
  [[noreturn]] void fail(const std::string &what, int rc) {
    const std::string msg = db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
    throw Error(
        path_ + ": SQLite: " + what + ": " + msg +
        (rc == SQLITE_NOTADB || rc == SQLITE_CORRUPT ? " (corrupt or not a rosbag2 .db3)" : ""));
  }

 private:
  std::string path_;
  sqlite3 *db_ = nullptr;
  sqlite3_stmt *st_ = nullptr;
};

}  // namespace

BagKind detect_bag(const std::string &path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    if (!fs::exists(fs::path(path) / "metadata.yaml", ec)) return BagKind::None;
    BagKind k = BagKind::None;
    dir_files(path, &k);
    return k;
  }
  return file_kind(path);
}

void check_chunk_size(std::uint64_t uncompressed, std::uint64_t compressed,
                      const std::string &where) {
  const std::uint64_t cap = compressed * kMaxChunkRatio + kChunkSlack;
  if (uncompressed > cap)
    throw Error(where + ": uncompressed size " + std::to_string(uncompressed) + " bytes from " +
                std::to_string(compressed) + " compressed: more than " +
                std::to_string(kMaxChunkRatio) + " times as large (corrupt chunk?)");
}

std::size_t topic_index(Bag &bag, const std::string &name, const std::string &type,
                        const std::string &encoding) {
  for (std::size_t i = 0; i < bag.topics.size(); ++i)
    if (bag.topics[i].name == name && bag.topics[i].type == type) return i;
  Topic t;
  t.name = name;
  t.type = type;
  t.encoding = encoding;
  bag.topics.push_back(std::move(t));
  return bag.topics.size() - 1;
}

void add_message(Topic &t, std::int64_t recv_ns, const std::uint8_t *data, std::size_t size,
                 const std::function<std::string()> &where) {
  if (t.messages == 0 || recv_ns < t.first_ns) t.first_ns = recv_ns;
  if (t.messages == 0 || recv_ns > t.last_ns) t.last_ns = recv_ns;
  ++t.messages;
  const bool imu = is_imu_type(t.type), temp = is_temperature_type(t.type);
  if (!imu && !temp) return;
  const bool ros1 = t.encoding == "ros1";
  if (!ros1 && t.encoding != "cdr") return;  // counted only; refused if chosen (ros_import)
  // The decoders' messages start with ": CDR byte ..." when given no prefix.
  static const std::string none;
  try {
    if (imu) {
      t.imu.push_back(ros1 ? decode_imu_ros1(data, size, none) : decode_imu_cdr(data, size, none));
      t.imu.back().recv_ns = recv_ns;
    } else {
      t.temp.push_back(ros1 ? decode_temperature_ros1(data, size, none)
                            : decode_temperature_cdr(data, size, none));
      t.temp.back().recv_ns = recv_ns;
    }
  } catch (const Error &e) {
    throw Error(e.code(), where() + e.what());
  }
}

void read_db3_file(const std::string &path, Bag &bag) {
  check_db3_size(path);
  Db db(path);
  db.prepare("SELECT id, name, type, serialization_format FROM topics ORDER BY id", "table topics");
  std::vector<std::pair<std::int64_t, std::size_t>> ids;  // topics.id -> bag topic
  while (db.step("table topics")) {
    const std::int64_t id = sqlite3_column_int64(db.st(), 0);
    ids.emplace_back(id, topic_index(bag, db.text(1), db.text(2), db.text(3)));
  }
  std::sort(ids.begin(), ids.end());
  db.prepare("SELECT id, topic_id, timestamp, data FROM messages ORDER BY id", "table messages");
  std::int64_t last_row = 0;
  while (db.step_messages(last_row)) {
    last_row = sqlite3_column_int64(db.st(), 0);
    const std::int64_t tid = sqlite3_column_int64(db.st(), 1);
    const auto it = std::lower_bound(ids.begin(), ids.end(), std::make_pair(tid, std::size_t{0}));
    if (it == ids.end() || it->first != tid)
      throw Error(path + ": messages row id " + std::to_string(last_row) + ": topic_id " +
                  std::to_string(tid) + " is not in the topics table");
    Topic &t = bag.topics[it->second];
    const std::int64_t recv_ns = sqlite3_column_int64(db.st(), 2);
    if (!is_imu_type(t.type) && !is_temperature_type(t.type)) {
      add_message(t, recv_ns, nullptr, 0, nullptr);
      continue;
    }
    const auto *blob = static_cast<const std::uint8_t *>(sqlite3_column_blob(db.st(), 3));
    const auto n = static_cast<std::size_t>(sqlite3_column_bytes(db.st(), 3));
    add_message(t, recv_ns, blob, n, [&] {
      return path + ": messages row id " + std::to_string(last_row) + " (" + t.name + ")";
    });
  }
}

Bag read_bag(const std::string &path) {
  Bag bag;
  bag.name = path;
  BagKind kind = BagKind::None;
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    bag.files = dir_files(path, &kind);
    if (bag.files.empty() || !fs::exists(fs::path(path) / "metadata.yaml", ec))
      throw Error(path + ": not a rosbag2 directory (metadata.yaml and .db3 or .mcap files)");
  } else {
    kind = file_kind(path);
    bag.files.push_back(path);
  }
  for (const std::string &f : bag.files) {
    if (file_kind(f) != kind)
      throw Error(f + ": byte 0: no " + (kind == BagKind::Db3 ? "SQLite" : "MCAP") +
                  " magic (not a bag file, or corrupt)");
    if (kind == BagKind::Db3) {
      read_db3_file(f, bag);
    } else {
      const std::vector<std::uint8_t> bytes = read_bytes(f);
      if (kind == BagKind::Mcap)
        read_mcap_bytes(bytes.data(), bytes.size(), f, bag);
      else
        read_ros1_bytes(bytes.data(), bytes.size(), f, bag);
    }
  }
  bag.format = kind == BagKind::Db3 ? "ROS 2 bag (SQLite3 .db3)" : bag.format;
  if (bag.files.size() > 1) bag.format += ", " + std::to_string(bag.files.size()) + " files";
  // Each topic in receive-time order (the files' own order when they are already sorted).
  for (Topic &t : bag.topics) {
    auto by_recv = [](const auto &a, const auto &b) { return a.recv_ns < b.recv_ns; };
    if (!std::is_sorted(t.imu.begin(), t.imu.end(), by_recv))
      std::stable_sort(t.imu.begin(), t.imu.end(), by_recv);
    if (!std::is_sorted(t.temp.begin(), t.temp.end(), by_recv))
      std::stable_sort(t.temp.begin(), t.temp.end(), by_recv);
  }
  return bag;
}

}  // namespace sc::ros
