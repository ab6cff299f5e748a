#pragma once
// A cheap surrogate of a soil-effect simulator (the DEM drilling scenario): for each soil
// effect, the simulator is run once per operating point at every node of a grid of its
// parameters (`levels` evenly spaced values per parameter between its fit bounds, realisation
// 0), and a query between the nodes gets the multilinear interpolation of the node records,
// sample by sample (each node record resampled in time onto the first corner's samples). An
// effect fit then costs (levels^k) runs per case instead of one run per least-squares
// evaluation.
//
// What goes to the wrapped simulator unchanged (exact runs): the baseline (no settings),
// settings of another realisation than 0 (another soil: the self-test's "measured" records are
// genuine runs, not surrogate output), and settings that are not exactly one soil effect's keys.
// Interpolating records sample by sample keeps means exact for a response linear between the
// nodes; peaks and fluctuations of the interpolated record are those of a blend of the corner
// records (the corners share the bed seed, so their fluctuations are correlated, not averaged
// away), an approximation the surrogate's error check in the tests bounds on the analytic double.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "gap/effects.hpp"

namespace auger::gap {

class SurrogateSimulator final : public CaseSimulator {
 public:
  /// `inner`: the exact simulator (not owned, must outlive this); `effects`: the candidates
  /// whose soil effects get a grid (post-processing ones are ignored); `levels` >= 2.
  SurrogateSimulator(CaseSimulator& inner,
                     const std::vector<std::shared_ptr<const Effect>>& effects, int levels);

  Signals simulate(const CaseConditions& conditions, const EffectSettings& settings) override;

  std::size_t node_runs() const { return node_runs_; }  // distinct node records fetched from inner
  std::size_t exact_runs() const { return exact_runs_; }  // calls passed through to inner
  std::size_t interpolations() const { return interpolations_; }
  int levels() const { return levels_; }

 private:
  struct Grid {
    std::vector<std::string> keys;  // config keys of the effect's parameters, in parameter order
    std::vector<double> lower, upper;
  };
  const Signals& node(const CaseConditions& c, const Grid& g, const std::vector<int>& index);

  CaseSimulator& inner_;
  int levels_;
  std::vector<Grid> grids_;
  std::map<std::string, Signals> nodes_;  // keyed by operating point and node values
  std::size_t node_runs_ = 0, exact_runs_ = 0, interpolations_ = 0;
};

}  // namespace auger::gap
