// `auger optimize`: the front of the design study. The study itself runs in the sibling
// executable auger-optimize (apps/optimize/), which links Ipopt but not deal.II/PETSc: Debian's
// Ipopt brings the sequential MUMPS, whose symbols would shadow PETSc's parallel MUMPS in one
// executable (optimize/README.md). This front checks the command line and the config (exit 2 on
// bad input, as every command), then replaces itself by auger-optimize with the same arguments.
#ifdef HAVE_AUGER_OPTIMIZER
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "apps/optimize_options.hpp"
#include "core/error.hpp"

namespace {

nlohmann::json hand_over(auger::app::RunContext& ctx, const auger::app::OptimizeOptions&) {
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw auger::RunError("optimize: cannot locate the running executable: " + ec.message());
  const std::filesystem::path exe = self.parent_path() / "auger-optimize";
  std::vector<std::string> args = auger::app::command_line();
  args.at(0) = exe.string();
  bool has_out = false;
  for (const auto& a : args) has_out = has_out || a == "--out" || a.rfind("--out=", 0) == 0;
  if (!has_out) args.insert(args.end(), {"--out", ctx.out_dir.string()});  // the folder made here
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::fflush(nullptr);
  execv(exe.c_str(), argv.data());
  throw auger::RunError("optimize: cannot start " + exe.string() + ": " + std::strerror(errno) +
                        " (it is built beside auger)");
}

}  // namespace

AUGER_COMMAND("optimize", auger::app::kOptimizeHelp, 60,
              [](CLI::App& sub, auger::app::Leaves& leaves) {
                auger::app::setup_optimize_command(sub, leaves, hand_over);
              });
#endif
