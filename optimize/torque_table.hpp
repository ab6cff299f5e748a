#pragma once
// The seed paper's own optimisation as a surrogate study on its data (Liu et al. 2024, Table 11:
// 17 DEM drilling runs, speed n in rpm, feed v in m/s, peak torque M in N·m).
//
// A surrogate of M(n, v) is fitted to the runs (model chosen by leave-one-out error) and Ipopt
// minimises the drive power P = M ω = M · 2π n / 60 (W; the paper's P[kW] = M n / 9550 is the
// same to 0.01 %) over the tested ranges subject to a productivity limit: the time to drill one
// hole, depth / v, must not exceed `max_time_per_hole_s` (default 80 mm in 1.6 s, i.e. v >= 0.05
// m/s, the paper's chosen feed). The paper's optimum is n = 100 rpm, v = 0.05 m/s, M = 30 N·m,
// P = 0.314 kW. For a later `auger optimize --table CSV`.
#include <Eigen/Dense>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "optimize/surrogate.hpp"

namespace auger::optimize {

struct TorqueTableOptions {
  double depth_m = 0.080;            // drilling depth of the paper's runs
  double max_time_per_hole_s = 1.6;  // productivity limit: 80 mm at 0.05 m/s
  SurrogateKind surrogate = SurrogateKind::automatic;
};

struct TorqueRuns {
  Eigen::VectorXd speed_rpm, feed_m_s, max_torque_nm;
};

/// Columns speed_rpm, feed_m_s, max_torque_nm (others ignored). InputError naming the file,
/// line and column on a missing column or a bad number.
TorqueRuns read_torque_runs(const std::filesystem::path& csv);

/// Summary keys as `auger optimize`: optimum {speed_rpm, feed_m_s}, power_w, constraints
/// {time_per_hole_s: {value, limit, active}}, evaluations (the runs), ipopt_status; and
/// max_torque_nm (surrogate at the optimum), power_paper_kw (M n / 9550), surrogate (chosen
/// model and leave-one-out RMSE of each, N·m), multipliers.
nlohmann::json optimize_torque_table(const TorqueRuns& runs,
                                     const TorqueTableOptions& options = {});
nlohmann::json optimize_torque_table(const std::filesystem::path& csv,
                                     const TorqueTableOptions& options = {});

}  // namespace auger::optimize
