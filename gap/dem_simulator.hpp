#pragma once
// The DEM drilling scenario (dem/scenario_drill.hpp) as the gap diagnosis's CaseSimulator: one
// case's speed and feed become drill.speed_rpm and drill.feed_m_s, the soil-effect settings
// (soil.stones.*, soil.layer.*, soil.psd.log_sd, soil.adhesion.surface_energy_j_m2) become config
// overrides of [soil], and EffectSettings::realisation shifts the seed of the bed (another random
// packing and stone placement). Two settings are translated: soil.layer.compaction_pressure_pa
// makes the bed in two lifts, the lower one (below soil.layer.top_depth_m) pressed at that
// pressure (a denser layer), and model.friction_scale scales the soil-soil static friction (the
// self-test's mis-set model soil). Post-processing effects stay in gap/ (effects.cpp).
//
// Every run is cached as a CSV in `cache_dir` (gap.run_cache_dir: one folder per model, shared by
// every data set of the same rig), keyed by a hash of the base config without its [gap] section
// (which no run reads) and [output], the operating point, the seed, the realisation and the
// settings, so that a rerun, a resumed diagnosis or a second data set does not redo it. Files are
// written atomically (a temporary file per process, then a rename), so two diagnoses may share
// the folder: the worst case is that both make the same run and one rename wins. The drill
// scenario's own bed cache (drill.bed_cache_dir) means each bed (per soil-effect setting and
// realisation) is made once and drilled at every speed and feed.
#include <cstdint>
#include <filesystem>
#include <string>

#include "core/config.hpp"
#include "core/keyed_files.hpp"
#include "gap/effects.hpp"

namespace auger::gap {

class DemCaseSimulator final : public CaseSimulator {
 public:
  /// `base`: the full config (with [drill], [soil], [auger]); `cache_dir`: "" = no run cache.
  DemCaseSimulator(Config base, std::filesystem::path cache_dir, int threads, std::uint64_t seed,
                   bool quiet);

  Signals simulate(const CaseConditions& conditions, const EffectSettings& settings) override;

  /// The config one run uses (base + case + settings); exposed for tests and the report.
  Config case_config(const CaseConditions& conditions, const EffectSettings& settings) const;
  /// Cache file of one run.
  std::filesystem::path cache_file(const CaseConditions& conditions,
                                   const EffectSettings& settings) const;

  std::size_t runs() const { return runs_; }        // DEM runs done by this object
  std::size_t cache_hits() const { return hits_; }  // runs taken from the cache
  double dem_wall_s() const { return wall_s_; }     // wall time in DEM runs

 private:
  /// The run cache's key text: everything one run depends on (the case name is not in it).
  std::string cache_key(const CaseConditions& conditions, const EffectSettings& settings) const;
  KeyedFiles runs_cache() const;  // disabled when cache_dir is ""

  Config base_;
  std::filesystem::path cache_dir_;
  int threads_;
  std::uint64_t seed_;
  bool quiet_;
  std::string base_text_;
  std::size_t runs_ = 0, hits_ = 0;
  double wall_s_ = 0.0;
};

}  // namespace auger::gap
