// Outputs that are not regular files (host/src/io/files.cpp, issue 27 item 1): a character
// device or a FIFO is written in place, never replaced by a rename (`-o /dev/null` run as root
// used to replace /dev/null with a regular file for the whole machine). The FIFO in a temporary
// directory is the safe stand-in: the old code renamed a regular file over it.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <string>

#include "io/error.hpp"
#include "io/files.hpp"
#include "io/read_digest.hpp"
#include "io/text_scan.hpp"

namespace {

struct TempDir {
  std::string path;
  TempDir() {
    std::string t = "/tmp/sc-files-XXXXXX";
    path = ::mkdtemp(t.data());
  }
  ~TempDir() { (void)std::system(("rm -rf '" + path + "'").c_str()); }
};

mode_t mode_of(const std::string &p) {
  struct stat st {};
  EXPECT_EQ(::lstat(p.c_str(), &st), 0) << p;
  return st.st_mode;
}

// A FIFO made and held open at both ends (non-blocking), so that a write to it never blocks
// and a test never hangs, whether the code under test writes into it or renames over it.
struct Fifo {
  std::string path;
  int rfd = -1, wfd = -1;
  explicit Fifo(const std::string &p) : path(p) {
    EXPECT_EQ(::mkfifo(p.c_str(), 0600), 0);
    rfd = ::open(p.c_str(), O_RDONLY | O_NONBLOCK);
    wfd = ::open(p.c_str(), O_WRONLY | O_NONBLOCK);
  }
  ~Fifo() {
    if (rfd >= 0) ::close(rfd);
    if (wfd >= 0) ::close(wfd);
  }
  // What was written into the FIFO (small: within the pipe's buffer).
  std::string drain() {
    std::string got;
    char b[256];
    for (ssize_t n; (n = ::read(rfd, b, sizeof b)) > 0;) got.append(b, static_cast<size_t>(n));
    return got;
  }
};

TEST(FilesSpecial, FifoIsWrittenInPlaceNotReplaced) {
  TempDir d;
  const std::string fifo = d.path + "/out.fifo";
  Fifo f(fifo);
  sc::write_file_atomic(fifo, "hello fifo\n");
  EXPECT_TRUE(S_ISFIFO(mode_of(fifo))) << "the FIFO was replaced";
  EXPECT_EQ(f.drain(), "hello fifo\n");
}

TEST(FilesSpecial, FifoInATransactionIsWrittenAtCommit) {
  TempDir d;
  const std::string fifo = d.path + "/tx.fifo", file = d.path + "/f.txt";
  Fifo f(fifo);
  {
    sc::OutputTransaction tx;
    sc::write_file_atomic(file, "a");
    sc::write_file_atomic(fifo, "first");
    sc::write_file_atomic(fifo, "second");  // replaces the first, as for a file
    EXPECT_EQ(tx.prepared(), 2u);
    tx.commit();
  }
  EXPECT_TRUE(S_ISFIFO(mode_of(fifo)));
  EXPECT_EQ(f.drain(), "second");
  EXPECT_TRUE(S_ISREG(mode_of(file)));
}

TEST(FilesSpecial, SymlinkToAFifoIsWrittenThrough) {
  TempDir d;
  const std::string fifo = d.path + "/p.fifo", link = d.path + "/stdout";
  Fifo f(fifo);
  ASSERT_EQ(::symlink(fifo.c_str(), link.c_str()), 0);
  sc::write_file_atomic(link, "through");
  EXPECT_EQ(f.drain(), "through");
  struct stat st {};
  ASSERT_EQ(::lstat(link.c_str(), &st), 0);
  EXPECT_TRUE(S_ISLNK(st.st_mode));
  EXPECT_TRUE(S_ISFIFO(mode_of(fifo)));
}

// /dev/null itself is written only once the stand-in showed that a FIFO is kept: a build that
// renames over special files (run as root) would otherwise destroy the machine's /dev/null.
TEST(FilesSpecial, DevNullStaysACharacterDevice) {
  ASSERT_TRUE(S_ISCHR(mode_of("/dev/null")));
  {
    TempDir d;
    const std::string fifo = d.path + "/standin.fifo";
    Fifo f(fifo);
    try {
      sc::write_file_atomic(fifo, "x");
    } catch (...) {
    }
    struct stat st {};
    ASSERT_TRUE(::lstat(fifo.c_str(), &st) == 0 && S_ISFIFO(st.st_mode))
        << "the FIFO stand-in was replaced: /dev/null is not tried";
  }
  sc::write_file_atomic("/dev/null", "discarded\n");
  EXPECT_TRUE(S_ISCHR(mode_of("/dev/null"))) << "/dev/null was replaced";
}

TEST(FilesSpecial, SymlinkToARegularFileIsStillRefused) {
  TempDir d;
  const std::string file = d.path + "/f", link = d.path + "/l";
  sc::write_file_atomic(file, "x");
  ASSERT_EQ(::symlink(file.c_str(), link.c_str()), 0);
  EXPECT_THROW(sc::write_file_atomic(link, "y"), sc::Error);
  struct stat st {};
  ASSERT_EQ(::lstat(link.c_str(), &st), 0);
  EXPECT_TRUE(S_ISLNK(st.st_mode));
}

// The provenance hash of a file already read (io/read_digest.hpp, issue 30): the digest of the
// bytes read while the file's identity (inode, size, mtime) is that of the read, the file read
// again once it is not.
TEST(FilesSpecial, ReadDigestIsOfTheBytesReadWhileTheFileIsUnchanged) {
  TempDir d;
  const std::string f = d.path + "/s.csv";
  const std::string abc = "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad";
  const std::string abd = "a52d159f262b2c6ddb724a61840befc36eb30c88877a4030b65cbe86298449c9";
  sc::write_file_atomic(f, "abc");
  EXPECT_EQ(sc::sha256_file_hex(f), abc);  // nothing noted: read from the file
  sc::keep_read_digests(true);
  EXPECT_EQ(sc::text::slurp(f), "abc");
  // Overwritten in place with the same size and its mtime put back: still the note's file, so
  // the answer is the note's (the bytes read), which shows the file was not read again.
  struct stat st {};
  ASSERT_EQ(::stat(f.c_str(), &st), 0);
  {
    const int fd = ::open(f.c_str(), O_WRONLY);
    ASSERT_GE(fd, 0);
    ASSERT_EQ(::write(fd, "abd", 3), 3);
    const struct timespec times[2] = {st.st_atim, st.st_mtim};
    ASSERT_EQ(::futimens(fd, times), 0);
    ::close(fd);
  }
  EXPECT_EQ(sc::sha256_file_hex(f), abc);
  // Replaced (a new inode and mtime): read again.
  sc::write_file_atomic(f, "abd");
  EXPECT_EQ(sc::sha256_file_hex(f), abd);
  sc::keep_read_digests(false);
  EXPECT_EQ(sc::sha256_file_hex(f), abd);
}

}  // namespace
