// VM test tool: replays the transactions of an I2C trace (host/src/transport/i2c_trace.hpp)
// through the host's own i2c-dev backend (the code `strapcal ... --port i2c:` uses), one at a
// time on request, so that tests/vm/i2c_check.py can check each with i2cget / i2cset against
// i2c-stub before the next one overwrites it.
//   vm_i2c_replay /dev/i2c-N ADDR TRACE
// stdin: one transaction index per line; stdout: "ok" after a write, the hex bytes after a read.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "transport/link.hpp"

int main(int argc, char **argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s /dev/i2c-N ADDR TRACE\n", argv[0]);
    return 2;
  }
  try {
    std::vector<std::string> trace;
    std::ifstream in(argv[3]);
    for (std::string line; std::getline(in, line);) trace.push_back(line);
    auto bus = sc::transport::open_i2c_dev(
        argv[1], static_cast<std::uint8_t>(std::stoul(argv[2], nullptr, 0)));
    for (std::string req; std::getline(std::cin, req);) {
      const std::size_t k = std::stoul(req);
      if (k >= trace.size()) throw sc::Error("no trace line " + req);
      std::istringstream ls(trace[k]);
      char kind = 0;
      std::string reg_hex, a, b;
      ls >> kind >> reg_hex >> a >> b;
      const auto reg = static_cast<std::uint8_t>(std::stoul(reg_hex, nullptr, 16));
      const std::string hex = kind == 'W' ? a : b;
      std::vector<std::uint8_t> bytes;
      for (std::size_t i = 0; i + 1 < hex.size(); i += 2)
        bytes.push_back(static_cast<std::uint8_t>(std::stoul(hex.substr(i, 2), nullptr, 16)));
      if (kind == 'W') {
        bus->write_block(reg, bytes.data(), bytes.size());
        std::printf("ok\n");
      } else {
        std::vector<std::uint8_t> got(std::stoul(a));
        bus->read_block(reg, got.data(), got.size());
        for (auto x : got) std::printf("%02x", x);
        std::printf("\n");
      }
      std::fflush(stdout);
    }
    return 0;
  } catch (const std::exception &e) {
    std::fprintf(stderr, "vm_i2c_replay: %s\n", e.what());
    return 1;
  }
}
