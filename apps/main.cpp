// The `auger` executable: subcommands wired to the libraries, nothing else (ARCHITECTURE.md).
#include <fmt/format.h>
#include <omp.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <thread>

#include "apps/command.hpp"
#include "core/error.hpp"
#include "core/files.hpp"
#include "core/progress.hpp"
#include "core/version.hpp"

namespace auger::app {

namespace {
std::vector<std::string>& stored_command_line() {
  static std::vector<std::string> args;
  return args;
}
}  // namespace

const std::vector<std::string>& command_line() { return stored_command_line(); }

std::vector<CommandSpec>& command_specs() {
  static std::vector<CommandSpec> specs;
  return specs;
}

CommonOptions& Leaves::add(CLI::App* app, std::string name, Runner run, bool config_positional) {
  auto opts = std::make_shared<CommonOptions>();
  if (config_positional) {
    app->add_option("config", opts->config_file,
                    "TOML config (default: the built-in examples/default.toml)");
  }
  app->add_option("--set", opts->sets, "override one config entry: section.key=value (repeatable)");
  app->add_option("--out", opts->out, "output folder (default results/<command>-<timestamp>)");
  app->add_option("--threads", opts->threads, "threads (default: all cores)")
      ->check(CLI::Range(0, 4096));
  app->add_option("--seed", opts->seed, "random seed (default: run.seed of the config)")
      ->check(CLI::Range(std::int64_t{0}, std::int64_t{1} << 62));
  app->add_flag("--quiet", opts->quiet, "no progress output");
  app->add_flag("--json", opts->json, "print summary.json on stdout (the only stdout output)");
  leaves_.push_back({app, std::move(name), opts, std::move(run)});
  return *opts;
}

RunContext make_context(const CommonOptions& opts, const std::string& command) {
  RunContext ctx;
  ctx.command = command;
  ctx.config_file = opts.config_file;
  ctx.config = Config::load(opts.config_file.empty()
                                ? std::nullopt
                                : std::optional<std::filesystem::path>(opts.config_file),
                            opts.sets);
  ctx.quiet = opts.quiet || opts.json;
  ctx.json = opts.json;
  ctx.threads = opts.threads > 0
                    ? opts.threads
                    : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  omp_set_num_threads(ctx.threads);
  ctx.seed =
      opts.seed >= 0
          ? static_cast<std::uint64_t>(opts.seed)
          : static_cast<std::uint64_t>(ctx.config.integer("run.seed", 0, std::int64_t{1} << 62));
  if (!opts.out.empty()) {
    ctx.out_dir = opts.out;
  } else {
    std::time_t t = std::time(nullptr);
    char stamp[32];
    std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&t));
    std::string name = command;
    std::replace(name.begin(), name.end(), ' ', '-');
    ctx.out_dir = std::filesystem::path("results") / fmt::format("{}-{}", name, stamp);
  }
  ensure_directory(ctx.out_dir);
  return ctx;
}

}  // namespace auger::app

int main(int argc, char** argv) {
  using namespace auger;
  using namespace auger::app;
  for (int i = 0; i < argc; ++i) auger::app::stored_command_line().emplace_back(argv[i]);
  CLI::App cli{"auger: design soil augers by simulation (DEM soil, FEM blade, optimizer)"};
  cli.set_version_flag("--version", std::string(version()));
  cli.require_subcommand(1);
  auto& specs = command_specs();
  std::sort(specs.begin(), specs.end(), [](auto& a, auto& b) { return a.order < b.order; });
  Leaves leaves;
  for (auto& spec : specs) {
    CLI::App* sub = cli.add_subcommand(spec.name, spec.help);
    spec.setup(*sub, leaves);
  }
  try {
    cli.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return cli.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return cli.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return cli.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "auger: %s\n", e.what());
    return kExitBadInput;
  }
  const Leaves::Leaf* chosen = nullptr;
  for (const auto& leaf : leaves.all())
    if (leaf.app->parsed()) chosen = &leaf;
  if (!chosen) {
    std::fprintf(stderr, "auger: choose a subcommand; see auger --help\n");
    return kExitBadInput;
  }
  const auto t0 = std::chrono::steady_clock::now();
  try {
    RunContext ctx = make_context(*chosen->options, chosen->name);
    Progress::set_global_quiet(ctx.quiet);
    spdlog::set_default_logger(spdlog::stderr_color_mt("auger"));
    spdlog::set_pattern("%^%l%$: %v");
    const std::string level = ctx.config.choice("run.log_level", {"warn", "info", "debug"});
    spdlog::set_level(ctx.quiet || level == "warn" ? spdlog::level::warn
                      : level == "debug"           ? spdlog::level::debug
                                                   : spdlog::level::info);
    nlohmann::json summary = chosen->run(ctx);
    if (summary.is_discarded()) return kExitOk;  // a worker rank: rank 0 writes the summary
    if (!summary.is_object()) summary = nlohmann::json::object();
    if (!summary.contains("wall_s")) {
      summary["wall_s"] =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    summary["command"] = chosen->name;
    summary["version"] = std::string(version());
    summary["seed"] = ctx.seed;
    summary["threads"] = ctx.threads;
    summary["config_file"] = ctx.config_file.empty() ? "built-in default" : ctx.config_file;
    summary["out_dir"] = ctx.out_dir.string();
    write_json_atomic(ctx.out_dir / "summary.json", summary);
    if (ctx.json) {
      std::cout << summary.dump(2) << std::endl;
    } else if (!ctx.quiet) {
      std::fprintf(stderr, "results in %s\n", ctx.out_dir.c_str());
    }
    return kExitOk;
  } catch (const InputError& e) {
    std::fprintf(stderr, "auger: %s\n", e.what());
    return kExitBadInput;
  } catch (const RunError& e) {
    std::fprintf(stderr, "auger: run failed: %s\n", e.what());
    return kExitRunFailure;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "auger: internal error: %s\n", e.what());
    return kExitRunFailure;
  }
}
