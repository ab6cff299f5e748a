// DEM drilling runs as the gap diagnosis's simulator, with a run cache (see dem_simulator.hpp).
#include "gap/dem_simulator.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <sstream>

#include "core/error.hpp"
#include "core/files.hpp"
#include "dem/scenario_drill.hpp"
#include "gap/measured.hpp"

namespace auger::gap {
namespace {

constexpr const char* kAdhesionKey = "soil.adhesion.surface_energy_j_m2";
constexpr const char* kCompactionKey = "soil.layer.compaction_pressure_pa";
constexpr const char* kFrictionScaleKey = "model.friction_scale";

std::string signals_csv(const Signals& s) {
  std::string out = "t_s,depth_m,torque_nm,fx_n,fy_n,fz_n\n";
  for (std::size_t i = 0; i < s.t_s.size(); ++i)
    out += fmt::format("{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n", s.t_s[i], s.depth_m[i],
                       s.torque_nm[i], s.fx_n[i], s.fy_n[i], s.fz_n[i]);
  return out;
}

}  // namespace

DemCaseSimulator::DemCaseSimulator(Config base, std::filesystem::path cache_dir, int threads,
                                   std::uint64_t seed, bool quiet)
    : base_(std::move(base)),
      cache_dir_(std::move(cache_dir)),
      threads_(threads),
      seed_(seed),
      quiet_(quiet) {
  // The run cache's key: the config without [gap] (fit bounds, self-test and surrogate settings
  // do not change a DEM run), so a rediagnosis with other bounds reuses the runs.
  toml::table t = base_.table();
  t.erase("gap");
  t.erase("output");  // where and how results are written does not change a run
  std::ostringstream os;
  os << t;
  base_text_ = os.str();
}

Config DemCaseSimulator::case_config(const CaseConditions& c,
                                     const EffectSettings& settings) const {
  Config cfg = base_;
  cfg.set_number("drill.speed_rpm", c.speed_rpm, "gap case " + c.name);
  cfg.set_number("drill.feed_m_s", c.feed_m_s, "gap case " + c.name);
  for (const auto& [key, value] : settings.values) {
    if (key == kCompactionKey) continue;  // below, once the layer top is set
    if (key == kFrictionScaleKey) {
      // A mis-set model soil (the self-test's wrong baseline): the soil-soil friction scaled.
      const std::string k = "pairs." + cfg.string("soil.pair") + ".static_friction";
      cfg.set_number(k, cfg.number(k) * value, "gap mis-set soil");
      continue;
    }
    if (key.rfind("soil.", 0) != 0)
      throw InputError(fmt::format("gap DEM simulator: effect key '{}' is not a [soil] key", key));
    cfg.set_number(key, value, "gap effect");
  }
  if (settings.has(kCompactionKey)) {
    // The compacted layer's density: the bed is made in two lifts, the lower one (below the
    // layer top) pressed by a piston at the given pressure (dem/compaction.hpp), the upper one
    // loose. Its cohesion is soil.layer.surface_energy_ratio below soil.layer.top_depth_m.
    const double bed = cfg.positive("soil.bed_depth_m");
    const double top = cfg.number("soil.layer.top_depth_m");
    if (!(top > 0.0 && top < bed))
      throw InputError(fmt::format(
          "gap DEM simulator: soil.layer.top_depth_m = {} with a compacted layer: expected a "
          "depth within the bed (0, soil.bed_depth_m = {})",
          top, bed));
    cfg.set(fmt::format("soil.lifts.count=0"), "gap compacted layer");
    cfg.set(fmt::format("soil.lifts.thickness_m=[{:.17g}, {:.17g}]", bed - top, top),
            "gap compacted layer");
    cfg.set(
        fmt::format("soil.lifts.pressure_pa=[{:.17g}, 0.0]", settings.value(kCompactionKey, 0.0)),
        "gap compacted layer");
  }
  return cfg;
}

std::filesystem::path DemCaseSimulator::cache_file(const CaseConditions& c,
                                                   const EffectSettings& settings) const {
  // The key holds everything the run depends on; the case name does not (equal operating points
  // share one run).
  return runs_cache().path(cache_key(c, settings));
}

std::string DemCaseSimulator::cache_key(const CaseConditions& c,
                                        const EffectSettings& settings) const {
  std::string key = base_text_;
  key += fmt::format("\nspeed {:.17g} feed {:.17g} seed {} realisation {} threads {}\n",
                     c.speed_rpm, c.feed_m_s, seed_, settings.realisation, threads_);
  for (const auto& [k, v] : settings.values) key += fmt::format("{} {:.17g}\n", k, v);
  return key;
}

KeyedFiles DemCaseSimulator::runs_cache() const {
  return cache_dir_.empty() ? KeyedFiles() : KeyedFiles(cache_dir_, "dem_", ".csv");
}

Signals DemCaseSimulator::simulate(const CaseConditions& c, const EffectSettings& settings) {
  const KeyedFiles cache = runs_cache();
  const std::string key = cache_key(c, settings);
  if (const auto file = cache.find(key)) {
    ++hits_;
    return read_signals_csv(*file);
  }
  Config cfg = case_config(c, settings);
  dem::ScenarioOptions opt;
  opt.threads = threads_;
  // Another realisation is another bed seed (packing, clump orientations, stone positions).
  opt.seed = seed_ + 7919ull * settings.realisation;
  opt.quiet = true;
  const auto t0 = std::chrono::steady_clock::now();
  // The run's settings, read once from the config just made for it.
  dem::DrillSettings run = dem::read_drill(cfg);
  if (settings.has(kAdhesionKey) && run.bed_csv.empty() && !run.cache_dir.empty()) {
    // Soil-steel adhesion acts on the auger only, but the drill scenario's bed key hashes all of
    // [soil]: take the bed made without it (the same settled soil) so every adhesion value of a
    // fit drills one bed instead of settling a new one.
    Config bed_cfg = cfg;
    bed_cfg.set_number(kAdhesionKey, base_.number(kAdhesionKey), "gap bed");
    double made_s = 0.0;
    bool cached = false;
    const auto bed =
        dem::prepare_bed(dem::read_drill(bed_cfg), opt.seed, threads_, true, made_s, cached);
    cfg.set_string("drill.bed_csv", bed.string(), "gap bed");
    run = dem::read_drill(cfg);  // the config the run's result file stores names the bed
  }
  const dem::DrillResult r = dem::simulate_drill(run, opt);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  wall_s_ += wall;
  ++runs_;
  if (!quiet_)
    spdlog::info("gap DEM: {} ({} rpm, {} m/s){} in {:.1f} s", c.name, c.speed_rpm, c.feed_m_s,
                 settings.values.empty()
                     ? std::string()
                     : fmt::format(", {} soil settings", settings.values.size()),
                 wall);
  Signals s;
  for (const auto& smp : r.samples) {
    s.t_s.push_back(smp.t_s);
    s.depth_m.push_back(smp.depth_m);
    s.torque_nm.push_back(smp.torque_nm);
    s.fx_n.push_back(smp.blade.fx_n);
    s.fy_n.push_back(smp.blade.fy_n);
    s.fz_n.push_back(smp.blade.fz_n);
  }
  cache.store(key, signals_csv(s));
  return s;
}

}  // namespace auger::gap
