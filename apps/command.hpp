#pragma once
// Subcommand registry of the `auger` executable. Each apps/cmd_<name>.cpp registers itself with
// AUGER_COMMAND; main() parses the command line, builds the RunContext (config, output folder,
// threads, seed), runs the chosen leaf and writes its summary.json atomically.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/config.hpp"

namespace auger::app {

/// Flags every subcommand takes (CLI.md).
struct CommonOptions {
  std::string config_file;           // optional positional CONFIG
  std::vector<std::string> sets;     // --set section.key=value
  std::string out;                   // --out DIR
  int threads = 0;                   // --threads N (0: all cores)
  std::int64_t seed = -1;            // --seed N (-1: run.seed of the config)
  bool quiet = false, json = false;  // --quiet, --json
};

/// What a subcommand gets to run with.
struct RunContext {
  Config config = Config::defaults();
  std::string config_file;        // empty: built-in default
  std::filesystem::path out_dir;  // created before the run
  int threads = 1;
  std::uint64_t seed = 1;
  bool quiet = false, json = false;
  std::string command;  // "run", "doe analyze", ...
};

/// A leaf returns its summary object; main adds the common keys and writes DIR/summary.json.
/// A leaf that returns a discarded value (nlohmann::json::value_t::discarded) writes nothing:
/// a worker rank of an MPI study, whose rank 0 writes the summary.
using Runner = std::function<nlohmann::json(RunContext&)>;

class Leaves {
 public:
  /// Register `app` as a runnable leaf named `name` (used for the default output folder name).
  /// Adds the common flags, and the optional CONFIG positional when `config_positional`.
  CommonOptions& add(CLI::App* app, std::string name, Runner run, bool config_positional = true);

  struct Leaf {
    CLI::App* app;
    std::string name;
    std::shared_ptr<CommonOptions> options;
    Runner run;
  };
  const std::vector<Leaf>& all() const { return leaves_; }

 private:
  std::vector<Leaf> leaves_;
};

using Setup = std::function<void(CLI::App& sub, Leaves& leaves)>;

struct CommandSpec {
  std::string name, help;
  int order;  // position in --help
  Setup setup;
};

std::vector<CommandSpec>& command_specs();

struct Registrar {
  Registrar(std::string name, std::string help, int order, Setup setup) {
    command_specs().push_back({std::move(name), std::move(help), order, std::move(setup)});
  }
};

/// The command line main() was called with (argv[0] first).
const std::vector<std::string>& command_line();

/// Build the context: load and check the config, apply --set, create the output folder.
RunContext make_context(const CommonOptions& opts, const std::string& command);

}  // namespace auger::app

#define AUGER_CONCAT_INNER(a, b) a##b
#define AUGER_CONCAT(a, b) AUGER_CONCAT_INNER(a, b)
/// AUGER_COMMAND("name", "help", order, [](CLI::App& sub, auger::app::Leaves& leaves) {...});
#define AUGER_COMMAND(name, help, order, setup)                                   \
  static const ::auger::app::Registrar AUGER_CONCAT(auger_registrar_, __LINE__) { \
    name, help, order, setup                                                      \
  }
