#include "io/files.hpp"

#include <fcntl.h>
#include <openssl/evp.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>

#include "io/error.hpp"
#include "io/read_digest.hpp"

namespace sc {
namespace {

struct Prepared {
  std::string tmp, path;
  bool in_place = false;  // a character device or FIFO: written at commit, never renamed over
  std::string data;       // what an in-place output receives
};

// The outputs prepared by the live transaction of this thread (files.hpp).
struct TxState {
  int depth = 0;
  std::vector<Prepared> files;
};
thread_local TxState g_tx;

std::string random_hex64() {
  std::uint8_t b[8];
  std::size_t got = 0;
  while (got < sizeof b) {
    const ssize_t n = ::getrandom(b + got, sizeof b - got, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0)
      throw Error(sc::ErrorCode::Io, std::string("getrandom failed: ") + std::strerror(errno));
    got += static_cast<std::size_t>(n);
  }
  static const char *hex = "0123456789abcdef";
  std::string s;
  for (std::uint8_t x : b) {
    s += hex[x >> 4];
    s += hex[x & 0xF];
  }
  return s;
}

void sync_dir_of(const std::string &path) {
  const auto slash = path.rfind('/');
  const std::string dir = slash == std::string::npos ? "."
                          : slash == 0               ? "/"
                                                     : path.substr(0, slash);
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;  // durability only: the rename has happened
  (void)::fsync(fd);
  ::close(fd);
}

// Writes every byte to fd; returns 0 or the errno of the failure.
int write_all(int fd, const void *data, std::size_t size) {
  const auto *p = static_cast<const char *>(data);
  std::size_t left = size;
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return n == 0 ? EIO : errno;
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  return 0;
}

// An existing target that is not a regular file: a character device or a FIFO (also through a
// symbolic link, e.g. /dev/stdout) is written in place (true); a directory, a block device, a
// socket, or a symbolic link to anything else is refused. A missing or regular target: false.
bool written_in_place(const std::string &path) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) {
    if (errno == ENOENT) return false;
    throw Error(sc::ErrorCode::Io, path + ": " + std::strerror(errno));
  }
  const bool link = S_ISLNK(st.st_mode);
  if (link && ::stat(path.c_str(), &st) != 0) st.st_mode = 0;  // dangling: refused below
  if (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode)) return true;
  if (link)
    throw Error(path +
                ": is a symbolic link; refusing to write through or replace it (name the "
                "file it points to)");
  if (S_ISDIR(st.st_mode)) throw Error(path + ": is a directory, not a file name");
  if (S_ISBLK(st.st_mode)) throw Error(path + ": is a block device; refusing to write to it");
  if (!S_ISREG(st.st_mode))
    throw Error(path + ": is neither a regular file, a character device nor a FIFO");
  return false;
}

// Writes data into an existing character device or FIFO (no temporary file, no rename).
void write_in_place(const std::string &path, const std::string &data) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) throw Error(sc::ErrorCode::Io, path + ": cannot open: " + std::strerror(errno));
  const int e = write_all(fd, data.data(), data.size());
  const int c = ::close(fd) != 0 ? errno : 0;
  if (e != 0 || c != 0)
    throw Error(sc::ErrorCode::Io, path + ": write failed: " + std::strerror(e != 0 ? e : c));
}

// Writes data to a new temporary file next to path (a missing or regular target, checked by
// written_in_place); returns its name. Throws (and leaves nothing behind) on any failure.
std::string prepare(const std::string &path, const void *data, std::size_t size) {
  const auto slash = path.rfind('/');
  const std::string dir = slash == std::string::npos ? "" : path.substr(0, slash + 1);
  const std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  if (base.empty()) throw Error(path + ": names a directory, not a file");
  std::string tmp;
  int fd = -1;
  for (int attempt = 0; attempt < 8 && fd < 0; ++attempt) {
    tmp = dir + "." + base + ".tmp-" + random_hex64();
    fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd < 0 && errno != EEXIST) break;
  }
  if (fd < 0) throw Error(sc::ErrorCode::Io, path + ": cannot create: " + std::strerror(errno));
  if (const int e = write_all(fd, data, size); e != 0) {
    ::close(fd);
    ::unlink(tmp.c_str());
    throw Error(sc::ErrorCode::Io, path + ": write failed: " + std::strerror(e));
  }
  if (::fsync(fd) != 0) {
    const int e = errno;
    ::close(fd);
    ::unlink(tmp.c_str());
    throw Error(sc::ErrorCode::Io, path + ": write failed: " + std::strerror(e));
  }
  if (::close(fd) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    throw Error(sc::ErrorCode::Io, path + ": write failed: " + std::strerror(e));
  }
  return tmp;
}

void rename_into_place(const Prepared &f) {
  if (f.in_place) {
    write_in_place(f.path, f.data);
    return;
  }
  struct stat st {};  // the target may have changed since it was prepared: never rename over
  if (::lstat(f.path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {  // anything but a file
    ::unlink(f.tmp.c_str());
    throw Error(sc::ErrorCode::Io, f.path + ": is no longer a regular file; not replaced");
  }
  if (::rename(f.tmp.c_str(), f.path.c_str()) != 0) {
    const int e = errno;
    ::unlink(f.tmp.c_str());
    throw Error(sc::ErrorCode::Io, f.path + ": cannot rename into place: " + std::strerror(e));
  }
  sync_dir_of(f.path);
}

}  // namespace

// One read() per chunk into a buffer sized from fstat (a pipe or a file that grows is read to
// its end all the same): a stream iterator costs a call per byte (issue 30).
std::vector<std::uint8_t> read_file_bytes(const std::string &path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw Error(sc::ErrorCode::Io, path + ": cannot open: " + std::strerror(errno));
  struct stat st {};
  const std::size_t hint =
      ::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) ? static_cast<std::size_t>(st.st_size) : 0;
  std::vector<std::uint8_t> data(hint + 1);
  std::size_t got = 0;
  for (;;) {
    if (got == data.size()) data.resize(2 * data.size() + 65536);
    const ssize_t k = ::read(fd, data.data() + got, data.size() - got);
    if (k == 0) break;
    if (k < 0) {
      if (errno == EINTR) continue;
      ::close(fd);
      throw Error(sc::ErrorCode::Io, path + ": read error");
    }
    got += static_cast<std::size_t>(k);
  }
  ::close(fd);
  data.resize(got);
  return data;
}

std::string read_file_text(const std::string &path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(sc::ErrorCode::Io, path + ": cannot open: " + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_file_atomic(const std::string &path, const void *data, std::size_t size) {
  if (path.empty()) throw Error("empty output file name");
  Prepared f;
  f.path = path;
  if (written_in_place(path)) {
    f.in_place = true;
    f.data.assign(static_cast<const char *>(data), size);
  } else {
    f.tmp = prepare(path, data, size);
  }
  if (g_tx.depth == 0) {
    rename_into_place(f);
    return;
  }
  // A second write of the same output within one transaction replaces the first.
  for (auto &old : g_tx.files)
    if (old.path == path) {
      if (!old.in_place) ::unlink(old.tmp.c_str());
      old = f;
      return;
    }
  g_tx.files.push_back(f);
}

OutputTransaction::OutputTransaction() : outer_(g_tx.depth == 0) { ++g_tx.depth; }

OutputTransaction::~OutputTransaction() {
  --g_tx.depth;
  if (!outer_ || done_) return;
  for (const auto &f : g_tx.files)
    if (!f.in_place) ::unlink(f.tmp.c_str());
  g_tx.files.clear();
}

std::size_t OutputTransaction::prepared() const { return g_tx.files.size(); }

void OutputTransaction::commit() {
  if (!outer_ || done_) return;
  done_ = true;
  std::vector<Prepared> files;
  files.swap(g_tx.files);
  std::string written;
  for (std::size_t i = 0; i < files.size(); ++i) {
    try {
      rename_into_place(files[i]);
    } catch (const Error &e) {
      for (std::size_t k = i + 1; k < files.size(); ++k)
        if (!files[k].in_place) ::unlink(files[k].tmp.c_str());
      throw Error(e.code(), std::string(e.what()) +
                                (written.empty()
                                     ? "; no output was written"
                                     : "; already written: " + written + "; the others were not"));
    }
    written += (written.empty() ? "" : ", ") + files[i].path;
  }
}

namespace {

std::string sha256_hex(const void *data, std::size_t size) {
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  if (EVP_Digest(data, size, md, &len, EVP_sha256(), nullptr) != 1)
    throw Error(sc::ErrorCode::Internal, "SHA-256 failed");
  static const char *hex = "0123456789abcdef";
  std::string out;
  for (unsigned i = 0; i < len; ++i) {
    out += hex[md[i] >> 4];
    out += hex[md[i] & 0xF];
  }
  return out;
}

struct ReadDigest {
  std::string path, hex;
  dev_t dev = 0;
  ino_t ino = 0;
  off_t size = 0;
  struct timespec mtime {};
};

struct ReadDigests {
  bool on = false;
  std::vector<ReadDigest> notes;
};

ReadDigests &read_digests() {
  static ReadDigests d;
  return d;
}

bool same_file(const ReadDigest &d, const struct stat &st) {
  return S_ISREG(st.st_mode) && st.st_dev == d.dev && st.st_ino == d.ino && st.st_size == d.size &&
         st.st_mtim.tv_sec == d.mtime.tv_sec && st.st_mtim.tv_nsec == d.mtime.tv_nsec;
}

}  // namespace

void keep_read_digests(bool on) {
  read_digests().on = on;
  if (!on) read_digests().notes.clear();
}

void note_read_digest(const std::string &path, const struct stat &before_read, const void *data,
                      std::size_t size) {
  auto &d = read_digests();
  if (!d.on || !S_ISREG(before_read.st_mode) || static_cast<off_t>(size) != before_read.st_size)
    return;  // not a regular file, or it changed size while it was read
  ReadDigest n;
  n.path = path;
  n.hex = sha256_hex(data, size);
  n.dev = before_read.st_dev;
  n.ino = before_read.st_ino;
  n.size = before_read.st_size;
  n.mtime = before_read.st_mtim;
  for (auto &old : d.notes)
    if (old.path == path) {
      old = n;
      return;
    }
  d.notes.push_back(n);
}

std::string sha256_file_hex(const std::string &path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0)
    for (const auto &n : read_digests().notes)
      if (n.path == path && same_file(n, st)) return n.hex;
  const auto data = read_file_bytes(path);
  return sha256_hex(data.data(), data.size());
}

}  // namespace sc
