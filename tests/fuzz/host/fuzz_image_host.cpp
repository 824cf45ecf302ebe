// libFuzzer harness: `strapcal image decode` (host/src/cli/cmd_image.cpp): the image decoder of
// common/ and the parameter JSON written from what it decodes, read back by the JSON reader.
#include <cstdlib>

#include "fuzz_host.hpp"
#include "io/params_json.hpp"
#include "sc/image.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size) {
  sc_cal_t cal;
  if (sc_image_decode(data, size, &cal) != SC_OK) return 0;
  sc_params_t p;
  sc_cal_to_params(&cal, &p);
  return sc::fuzz::run_reader("image decode", [&] {
    const std::string text = sc::params_to_json(p).dump(2);
    const sc::ParamsFile f = sc::parse_params_text(text, "decoded.json");
    if (sc::params_to_json(f.params) != sc::params_to_json(p)) std::abort();
  });
}
