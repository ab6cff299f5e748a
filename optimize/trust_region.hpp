#pragma once
// Trust-region surrogate optimisation of an expensive, noisy evaluator (Alexandrov, Dennis,
// Lewis & Torczon 1998; Conn, Gould & Toint 2000, ch. 6 for the radius update), in the scaled
// [0,1]^d coordinates of the free variables:
//
//   1. a maximin Latin hypercube of `initial_points` is evaluated;
//   2. each round fits one surrogate per output (objective and each constraint, the model
//      chosen by leave-one-out error), takes as centre c the evaluated point of best merit
//        merit = f / f_scale + penalty * sum_j max(0, (g_j - limit_j) / scale_j)
//      (f_scale: mean |f| of the initial design), and solves with Ipopt
//        min f^(u)  s.t.  g^_j(u) <= limit_j,  max(0, c - r) <= u <= min(1, c + r);
//   3. the candidate and batch_size - 1 maximin infill points inside the region are evaluated
//      together (in parallel); rho = actual / predicted merit reduction at the candidate;
//      rho < ratio_poor shrinks r, rho > ratio_good with the step on the region's edge expands r;
//   4. it stops when prediction and evaluation agree at the candidate within `tolerance`
//      (relative, objective and every constraint), the candidate lies within `tolerance` (scaled
//      units) of the centre and is no worse than it, and it is not held back by the trust region
//      (an interior point of the region, or on the design bounds); or when r < trust_radius_min;
//      or when the budget is spent.
//
// Every evaluation goes through the store (cache by design vector, written as it finishes), so a
// resumed study replays the same rounds from the store without re-evaluating a finished point.
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "optimize/design.hpp"
#include "optimize/ipopt_adapter.hpp"
#include "optimize/surrogate.hpp"

namespace auger {
class Config;
}

namespace auger::optimize {

struct TrustRegionSettings {
  int budget = 40;
  int initial_points = 0;  // 0: auto (see default_initial_points)
  int batch_size = 2;
  SurrogateKind surrogate = SurrogateKind::automatic;
  double radius = 0.25, radius_min = 0.01, radius_max = 0.5;
  double shrink = 0.5, expand = 2.0;
  double ratio_poor = 0.25, ratio_good = 0.75;
  double tolerance = 0.02;
  double penalty = 10.0;
  std::uint64_t seed = 1;
};

/// [optimize] of the config (InputError on a bad value); `run_seed` replaces optimize.seed = -1.
TrustRegionSettings trust_region_settings_from_config(const Config& cfg, std::uint64_t run_seed);

/// max(2d + 1, (d + 1)(d + 2)/2 + 1): enough for a full quadratic surface with one spare point.
int default_initial_points(int d);

struct StudyOptions {
  int threads = 1;              // parallel evaluations on this machine
  std::uint64_t seed = 1;       // the run seed (--seed / run.seed)
  std::filesystem::path store;  // evaluation store file; empty: in memory only
  bool quiet = true;            // no progress output
};

struct StudyResult {
  bool converged = false;
  std::string stop_reason;  // "converged", "trust_region_collapsed", "budget", "no_feasible_model"
  Evaluation optimum;       // evaluated (true) values at the reported optimum
  Eigen::VectorXd optimum_scaled;
  double predicted_objective = 0.0;  // the surrogates at the optimum
  Eigen::VectorXd predicted_constraints;
  IpoptResult last_ipopt;      // the last surrogate solve
  int evaluations = 0;         // distinct points of this study (cached ones included)
  int evaluations_new = 0;     // evaluated by this run
  int evaluations_cached = 0;  // found in the store
  int evaluations_failed = 0;
  int rounds = 0;
  double final_radius = 0.0;
  nlohmann::json surrogates;  // output name -> {chosen, loo_rmse_quadratic, loo_rmse_gp}
  nlohmann::json history = nlohmann::json::array();  // one entry per round
};

StudyResult run_trust_region(const DesignSpace& space, Evaluator& evaluator,
                             const TrustRegionSettings& settings, const StudyOptions& options);

}  // namespace auger::optimize
