// strapcal host — subcommand registry. Each cmd_*.cpp defines one static Registrar that adds its
// subcommand to the CLI11 app; main() builds the app from the registry, sorted by name.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace sc::cli {

struct Command {
  std::string name;
  // Adds the subcommand (options, callback) to `app`.
  std::function<void(CLI::App &app)> setup;
};

std::vector<Command> &registry();

struct Registrar {
  Registrar(std::string name, std::function<void(CLI::App &)> setup) {
    registry().push_back({std::move(name), std::move(setup)});
  }
};

// Exit status the callbacks report through (CLI11 callbacks return void).
int &exit_status();

}  // namespace sc::cli
