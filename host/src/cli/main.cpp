// strapcal — calibrate MEMS inertial sensors and compensate them on the sensor.
#include <algorithm>
#include <cstdio>
#include <exception>

#include "cli/command.hpp"
#include "io/error.hpp"
#include "sc/host_version.hpp"

namespace sc::cli {
std::vector<Command> &registry() {
  static std::vector<Command> r;
  return r;
}
int &exit_status() {
  static int s = 0;
  return s;
}
}  // namespace sc::cli

int main(int argc, char **argv) {
  CLI::App app{"strapcal: calibrate MEMS IMUs and compensate them on the sensor"};
  app.set_version_flag("--version", std::string("strapcal ") + sc::kToolVersion);
  app.require_subcommand(1);
  auto &cmds = sc::cli::registry();
  std::sort(cmds.begin(), cmds.end(),
            [](const sc::cli::Command &a, const sc::cli::Command &b) { return a.name < b.name; });
  for (auto &c : cmds) c.setup(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError &e) {
    return app.exit(e);
  } catch (const sc::Error &e) {
    std::fprintf(stderr, "strapcal: %s\n", e.what());
    return 1;
  } catch (const std::exception &e) {
    std::fprintf(stderr, "strapcal: internal error: %s\n", e.what());
    return 2;
  }
  return sc::cli::exit_status();
}
