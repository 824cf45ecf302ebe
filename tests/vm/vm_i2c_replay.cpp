// VM test tool: performs one transaction of an I2C trace (host/src/transport/i2c_trace.hpp)
// through the host's own i2c-dev backend (the code `strapcal ... --port i2c:` uses), so that
// tests/vm/i2c_check.py can check with i2cget/i2cset that it lands byte-exactly on i2c-stub.
//   vm_i2c_replay /dev/i2c-N ADDR TRACE K     -> does line K; for a read prints the bytes (hex)
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "transport/link.hpp"


int main(int argc, char **argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: %s /dev/i2c-N ADDR TRACE LINE\n", argv[0]);
    return 2;
  }
  try {
    std::ifstream in(argv[3]);
    std::string line;
    for (long k = std::stol(argv[4]); k >= 0 && std::getline(in, line); --k) {
      if (k > 0) continue;
      std::istringstream ls(line);
      char kind = 0;
      std::string reg_hex, a, b;
      ls >> kind >> reg_hex >> a >> b;
      const auto reg = static_cast<std::uint8_t>(std::stoul(reg_hex, nullptr, 16));
      const std::string hex = kind == 'W' ? a : b;
      std::vector<std::uint8_t> bytes;
      for (std::size_t i = 0; i + 1 < hex.size(); i += 2)
        bytes.push_back(static_cast<std::uint8_t>(std::stoul(hex.substr(i, 2), nullptr, 16)));
      auto bus = sc::transport::open_i2c_dev(
          argv[1], static_cast<std::uint8_t>(std::stoul(argv[2], nullptr, 0)));
      if (kind == 'W') {
        bus->write_block(reg, bytes.data(), bytes.size());
      } else {
        std::vector<std::uint8_t> got(std::stoul(a));
        bus->read_block(reg, got.data(), got.size());
        for (auto x : got) std::printf("%02x", x);
        std::printf("\n");
      }
      return 0;
    }
    std::fprintf(stderr, "no such trace line\n");
    return 2;
  } catch (const std::exception &e) {
    std::fprintf(stderr, "vm_i2c_replay: %s\n", e.what());
    return 1;
  }
}
