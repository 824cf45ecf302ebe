// strapcal host — whole-file reads and atomic writes (temporary file + fsync + rename), so an
// interrupted write never leaves a half-written output behind.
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

}  // namespace sc
