// strapcal host — whole-file reads and atomic writes, so an interrupted write never leaves a
// half-written output behind, and a failed command leaves none of its outputs behind.
//
// A write goes to a new temporary file in the target's directory, named .<name>.tmp-<64 random
// bits>, created with O_CREAT|O_EXCL|O_NOFOLLOW (a planted file or symlink of that name makes
// the creation fail, it is never followed or truncated), written, fsync'ed, then renamed over
// the target. A target that exists and is not a regular file is never renamed over: a character
// device or a FIFO (also through a symbolic link: /dev/null, /dev/stdout, a named pipe) is
// opened and written in place, without a temporary file; any other symbolic link is refused (the
// link is neither followed nor replaced: name the file it points to instead), and so are a
// directory, a block device and a socket. In a transaction an in-place output is written at
// commit, after the renames before it.
//
// Output transactions (a command writes all its outputs or none): while an OutputTransaction
// is alive, every
// write_file_atomic of this thread (also those made by library code such as the CSV and
// report writers) is only prepared: the temporary file is complete and fsync'ed, but not
// renamed. commit() renames them all; destroying the transaction without commit (an exception
// on the way) deletes every prepared file, so no target is touched. All checks that can fail
// (directory exists and is writable, target not a directory or symlink, disk space) happen
// while preparing; the renames at commit are within one directory each and do not fail in
// practice. If one still fails, the remaining outputs are not renamed and the error names
// the outputs already written.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace sc {

std::vector<std::uint8_t> read_file_bytes(const std::string &path);
std::string read_file_text(const std::string &path);
void write_file_atomic(const std::string &path, const void *data, std::size_t size);
inline void write_file_atomic(const std::string &path, const std::string &text) {
  write_file_atomic(path, text.data(), text.size());
}
// Lowercase hex SHA-256 of a file's content (OpenSSL EVP), for provenance.
std::string sha256_file_hex(const std::string &path);

class OutputTransaction {
 public:
  // Starts collecting this thread's writes. A transaction started while another one is alive
  // joins it: only the outermost commit renames.
  OutputTransaction();
  ~OutputTransaction();
  OutputTransaction(const OutputTransaction &) = delete;
  OutputTransaction &operator=(const OutputTransaction &) = delete;
  // Renames every prepared output into place (outermost transaction only).
  void commit();
  // Number of outputs prepared so far (for tests).
  std::size_t prepared() const;

 private:
  bool outer_;
  bool done_ = false;
};

}  // namespace sc
