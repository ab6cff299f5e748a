// `auger info`: the build's version, modules and machine facts, as JSON too.
#include <fmt/format.h>
#include <omp.h>

#include <thread>

#include "apps/command.hpp"
#include "core/version.hpp"

namespace {
nlohmann::json info(auger::app::RunContext& ctx) {
  nlohmann::json modules = nlohmann::json::array();
#ifdef HAVE_AUGER_DEM
  modules.push_back("dem");
#endif
#ifdef HAVE_AUGER_MESHES
  modules.push_back("meshes");
#endif
#ifdef HAVE_AUGER_IO
  modules.push_back("io");
#endif
#ifdef HAVE_AUGER_CALIBRATE
  modules.push_back("calibrate");
#endif
#ifdef HAVE_AUGER_FEM
  modules.push_back("fem");
#endif
#ifdef HAVE_AUGER_COUPLING
  modules.push_back("coupling");
#endif
#ifdef HAVE_AUGER_OPTIMIZE
  modules.push_back("optimize");
#endif
#ifdef HAVE_AUGER_GAP
  modules.push_back("gap");
#endif
  nlohmann::json j{{"version", std::string(auger::version())},
                   {"modules", modules},
                   {"hardware_threads", std::thread::hardware_concurrency()},
                   {"omp_max_threads", omp_get_max_threads()}};
  if (!ctx.json) fmt::print("auger {}\nmodules: {}\n", auger::version(), modules.dump());
  return j;
}
}  // namespace

AUGER_COMMAND("info", "version, built modules and machine facts", 90,
              [](CLI::App& sub, auger::app::Leaves& leaves) {
                leaves.add(&sub, "info", info, false);
              });
