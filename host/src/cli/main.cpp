// strapcal — calibrate MEMS inertial sensors and compensate them on the sensor.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <string>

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
  {
    std::string table = "Exit status: 0 success";
    for (int c = 1; c <= 7; ++c) {
      const auto code = static_cast<sc::ErrorCode>(c);
      table += ", " + std::to_string(sc::exit_status(code)) + " " + sc::error_code_name(code);
    }
    app.footer(table + " (README.md, \"Exit status\").");
  }
  auto &cmds = sc::cli::registry();
  std::sort(cmds.begin(), cmds.end(),
            [](const sc::cli::Command &a, const sc::cli::Command &b) { return a.name < b.name; });
  // A run that names a subcommand builds that one's options only (issue 30: building all of
  // them cost a few ms of every run); anything else (help, a typo) builds them all.
  const sc::cli::Command *chosen = nullptr;
  for (const auto &c : cmds)
    if (argc > 1 && c.name == argv[1]) chosen = &c;
  if (chosen)
    chosen->setup(app);
  else
    for (auto &c : cmds) c.setup(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError &e) {
    // --help and --version exit 0; a usage error is bad input (CLI11's own codes are not
    // part of strapcal's exit-status table).
    return app.exit(e) == 0 ? 0 : sc::exit_status(sc::ErrorCode::BadInput);
  } catch (const sc::Error &e) {
    std::fprintf(stderr, "strapcal: %s\n", sc::printable(e.what()).c_str());
    return sc::exit_status(e.code());
  } catch (const std::exception &e) {
    std::fprintf(stderr, "strapcal: internal error: %s\n", sc::printable(e.what()).c_str());
    return sc::exit_status(sc::ErrorCode::Internal);
  }
  return sc::cli::exit_status();
}
