// libFuzzer harness: the parameter JSON reader (host/src/io/params_json.cpp, as
// load_params_file reads a file); a parameter set that reads must write and read back to the
// same JSON.
#include <cstdlib>

#include "fuzz_host.hpp"
#include "io/params_json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size) {
  return sc::fuzz::run_reader("params json", [&] {
    const sc::ParamsFile f = sc::parse_params_text(sc::fuzz::as_text(data, size), "p.json");
    const nlohmann::json j = sc::params_to_json(f.params);
    if (sc::params_to_json(sc::params_from_json(j)) != j) std::abort();
  });
}
