// Shared by the host libFuzzer harnesses (tests/fuzz/host/fuzz_*.cpp): run one reader on the
// input. A refusal (sc::Error) is the expected answer to a bad file; any other exception
// (std::bad_alloc, std::out_of_range, a JSON library error) would reach the user as "internal
// error" (exit 2) and is a finding: the harness aborts so that libFuzzer keeps the input.
// ASan/UBSan report memory errors, -rss_limit_mb a memory bomb, -timeout a hang.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "io/error.hpp"
#include "importers/log_import.hpp"

namespace sc::fuzz {

template <class F>
int run_reader(const char *what, F &&reader) {
  try {
    reader();
  } catch (const sc::Error &) {  // a refusal: fine
  } catch (const std::exception &e) {
    std::fprintf(stderr, "%s: not an sc::Error: %s\n", what, e.what());
    std::abort();
  }
  return 0;
}

// The input as text (the text readers take char buffers).
inline std::string as_text(const std::uint8_t *data, std::size_t size) {
  return std::string(reinterpret_cast<const char *>(data), size);
}

// An autopilot log through the import path (importers/log_import.hpp: the --list text and the
// session): the first byte picks the options (bit 0 --allow-truncated, bit 1 --instance 1,
// bit 2 --topic alt_topic), the rest is the log.
inline int run_log(const std::uint8_t *data, std::size_t size, const char *name,
                   const char *alt_topic) {
  if (size < 1) return 0;
  sc::LogOptions o;
  o.allow_truncated = (data[0] & 1) != 0;
  o.instance = (data[0] >> 1) & 1;
  if (data[0] & 4) o.topic = alt_topic;
  const std::vector<std::uint8_t> log(data + 1, data + size);
  run_reader("log --list", [&] { (void)sc::list_log_bytes(log, name, o); });
  return run_reader("log session", [&] {
    std::string summary;
    (void)sc::read_log_session_bytes(log, name, o, &summary);
  });
}

}  // namespace sc::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size);
