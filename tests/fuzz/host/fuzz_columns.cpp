// libFuzzer harness: `strapcal import` of a text file (host/src/importers/import.cpp): the first
// line of the input is the --columns list (empty: detected from the file), its first byte also
// picks --rate and --bits; the rest is the file.
#include <cstring>

#include "fuzz_host.hpp"
#include "importers/import.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size) {
  const auto *text = reinterpret_cast<const char *>(data);
  const void *nl = std::memchr(text, '\n', size);
  if (!nl || size < 1) return 0;
  const auto line = static_cast<std::size_t>(static_cast<const char *>(nl) - text);
  return sc::fuzz::run_reader("columns", [&] {
    sc::ImportOptions o;
    if (line > 1) o.columns = sc::parse_column_list(std::string(text + 1, line - 1));
    if (line > 0 && (text[0] & 1)) o.rate_hz = 100.0;
    if (line > 0 && (text[0] & 2)) o.bits = 16;
    sc::ImportReport rep;
    const sc::Session s = sc::import_session(text + line + 1, size - line - 1, "f.txt", o, &rep);
    (void)sc::describe_import(s, rep);
  });
}
