// `auger verify`: every closed-form verification case of docs/PHYSICS.md, as a table.
#include <fmt/format.h>

#include "apps/command.hpp"
#include "core/error.hpp"
#include "core/files.hpp"
#include "core/verify.hpp"
#ifdef HAVE_AUGER_DEM
#include "dem/verification.hpp"
#endif
#ifdef HAVE_AUGER_FEM
#include "fem/verification.hpp"
#endif

namespace {
nlohmann::json verify(auger::app::RunContext& ctx) {
  auger::VerifyCases cases;
#ifdef HAVE_AUGER_DEM
  for (auto& c : auger::dem::verification_cases(ctx.threads)) cases.push_back(c);
#endif
#ifdef HAVE_AUGER_FEM
  for (auto& c : auger::fem::verification_cases()) cases.push_back(c);
#endif
  nlohmann::json list = nlohmann::json::array();
  int failed = 0;
  std::string table = fmt::format("{:<48} {:>14} {:>14} {:>10} {:>8}  {}\n", "case", "expected",
                                  "got", "rel.err", "tol", "");
  for (const auto& c : cases) {
    list.push_back({{"name", c.name},
                    {"expected", c.expected},
                    {"got", c.got},
                    {"rel_error", c.rel_error()},
                    {"tolerance", c.tolerance},
                    {"unit", c.unit},
                    {"pass", c.pass()}});
    failed += !c.pass();
    table += fmt::format("{:<48} {:>14.6g} {:>14.6g} {:>10.2e} {:>8.1e}  {}\n", c.name, c.expected,
                         c.got, c.rel_error(), c.tolerance, c.pass() ? "pass" : "FAIL");
  }
  table += fmt::format("{} passed, {} failed\n", cases.size() - failed, failed);
  if (!ctx.json) fmt::print("{}", table);
  nlohmann::json j{{"cases", list}, {"passed", cases.size() - failed}, {"failed", failed}};
  if (failed) {
    auger::write_json_atomic(ctx.out_dir / "summary.json", j);
    throw auger::RunError(fmt::format("{} of {} verification cases failed (see {})", failed,
                                      cases.size(), (ctx.out_dir / "summary.json").string()));
  }
  return j;
}
}  // namespace

AUGER_COMMAND("verify", "run the physics verification cases (PHYSICS.md) and print them as a table",
              80, [](CLI::App& sub, auger::app::Leaves& leaves) {
                leaves.add(&sub, "verify", verify);
              });
