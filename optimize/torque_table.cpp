#include "optimize/torque_table.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/files.hpp"
#include "optimize/ipopt_adapter.hpp"
#include "optimize/smooth_problem.hpp"

namespace auger::optimize {
namespace {

constexpr double kSecondsPerMinute = 60.0;
constexpr double kPaperPowerDivisor = 9550.0;  // P[kW] = M[N·m] n[rpm] / 9550 (the paper's formula)

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) {
    while (!cell.empty() && (cell.back() == '\r' || cell.back() == ' ')) cell.pop_back();
    while (!cell.empty() && cell.front() == ' ') cell.erase(cell.begin());
    cells.push_back(cell);
  }
  return cells;
}

/// min P(u) = M^(u) 2π n(u) / 60  s.t.  depth / v(u) <= T,  u in [0,1]^2 (scaled n, v).
class TablePowerProblem final : public SmoothProblem {
 public:
  TablePowerProblem(const Surrogate& torque, Eigen::Vector2d lo, Eigen::Vector2d hi, double depth_m,
                    double max_time_s, Eigen::Vector2d start)
      : m_(torque), lo_(lo), hi_(hi), depth_m_(depth_m), max_time_s_(max_time_s), start_(start) {}
  int n() const override { return 2; }
  int m() const override { return 1; }
  Eigen::VectorXd x_lower() const override { return Eigen::Vector2d::Zero(); }
  Eigen::VectorXd x_upper() const override { return Eigen::Vector2d::Ones(); }
  Eigen::VectorXd g_lower() const override { return Eigen::VectorXd::Constant(1, -1e20); }
  Eigen::VectorXd g_upper() const override { return Eigen::VectorXd::Constant(1, max_time_s_); }
  Eigen::VectorXd start() const override { return start_; }
  SmoothValues evaluate(const Eigen::VectorXd& u) const override {
    const double speed = lo_(0) + u(0) * (hi_(0) - lo_(0)),
                 feed = lo_(1) + u(1) * (hi_(1) - lo_(1));
    const double omega_per_rpm = 2.0 * std::numbers::pi / kSecondsPerMinute;
    SmoothValues v;
    const double torque = m_.predict(u);
    const Eigen::VectorXd dtorque = m_.gradient(u);
    v.f = torque * speed * omega_per_rpm;
    v.grad_f = dtorque * speed * omega_per_rpm;
    v.grad_f(0) += torque * (hi_(0) - lo_(0)) * omega_per_rpm;
    v.g = Eigen::VectorXd::Constant(1, depth_m_ / feed);
    v.jacobian = Eigen::MatrixXd::Zero(1, 2);
    v.jacobian(0, 1) = -depth_m_ / (feed * feed) * (hi_(1) - lo_(1));
    return v;
  }

 private:
  const Surrogate& m_;
  Eigen::Vector2d lo_, hi_;
  double depth_m_, max_time_s_;
  Eigen::Vector2d start_;
};

}  // namespace

TorqueRuns read_torque_runs(const std::filesystem::path& csv) {
  std::stringstream in(read_file(csv));
  std::string line;
  if (!std::getline(in, line))
    throw InputError(fmt::format("{}: empty file: expected a header line", csv.string()));
  const auto header = split(line);
  auto column = [&](const std::string& name) {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return i;
    throw InputError(
        fmt::format("{}: header: no column {}: expected speed_rpm, feed_m_s, max_torque_nm",
                    csv.string(), name));
  };
  const std::size_t cn = column("speed_rpm"), cv = column("feed_m_s"), cm = column("max_torque_nm");
  std::vector<double> n, v, m;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \r\t") == std::string::npos) continue;
    const auto cells = split(line);
    auto num = [&](std::size_t c, const std::string& name) {
      try {
        std::size_t used = 0;
        if (c >= cells.size()) throw std::invalid_argument("missing");
        const double x = std::stod(cells[c], &used);
        if (used != cells[c].size() || !std::isfinite(x)) throw std::invalid_argument("trailing");
        return x;
      } catch (const std::exception&) {
        throw InputError(fmt::format("{}: line {}: {} = \"{}\": expected a number", csv.string(),
                                     line_no, name, c < cells.size() ? cells[c] : ""));
      }
    };
    n.push_back(num(cn, "speed_rpm"));
    v.push_back(num(cv, "feed_m_s"));
    m.push_back(num(cm, "max_torque_nm"));
  }
  TorqueRuns r;
  r.speed_rpm = Eigen::Map<Eigen::VectorXd>(n.data(), static_cast<Eigen::Index>(n.size()));
  r.feed_m_s = Eigen::Map<Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
  r.max_torque_nm = Eigen::Map<Eigen::VectorXd>(m.data(), static_cast<Eigen::Index>(m.size()));
  return r;
}

nlohmann::json optimize_torque_table(const TorqueRuns& runs, const TorqueTableOptions& options) {
  const auto count = runs.speed_rpm.size();
  if (count < 6)
    throw InputError(
        fmt::format("torque table: {} runs: expected at least 6 (a quadratic in n, v)", count));
  const Eigen::Vector2d lo(runs.speed_rpm.minCoeff(), runs.feed_m_s.minCoeff());
  const Eigen::Vector2d hi(runs.speed_rpm.maxCoeff(), runs.feed_m_s.maxCoeff());
  if (!(lo(0) < hi(0)) || !(lo(1) < hi(1)))
    throw InputError("torque table: speed_rpm and feed_m_s must each take at least two values");
  Eigen::MatrixXd u(count, 2);
  u.col(0) = (runs.speed_rpm.array() - lo(0)) / (hi(0) - lo(0));
  u.col(1) = (runs.feed_m_s.array() - lo(1)) / (hi(1) - lo(1));
  const SurrogateFit fit = fit_surrogate(u, runs.max_torque_nm, options.surrogate);

  // Several starts (corners and centre); the best successful local solution is kept.
  IpoptResult best;
  bool have = false;
  for (const Eigen::Vector2d& start :
       {Eigen::Vector2d(0.5, 0.5), Eigen::Vector2d(0.1, 0.1), Eigen::Vector2d(0.9, 0.1),
        Eigen::Vector2d(0.1, 0.9), Eigen::Vector2d(0.9, 0.9)}) {
    const TablePowerProblem problem(*fit.model, lo, hi, options.depth_m,
                                    options.max_time_per_hole_s, start);
    IpoptResult r = solve_with_ipopt(problem);
    if (!r.success) continue;
    if (!have || r.objective < best.objective) {
      best = r;
      have = true;
    }
  }
  nlohmann::json s;
  s["evaluations"] = count;
  s["surrogate"] = {{"chosen", fit.chosen},
                    {"loo_rmse_quadratic_nm", fit.loo_rmse_quadratic},
                    {"loo_rmse_gp_nm", fit.loo_rmse_gp}};
  if (!have) {
    s["ipopt_status"] = best.status.empty() ? "no_solution" : best.status;
    s["optimum"] = nullptr;
    return s;
  }
  const double speed = lo(0) + best.x(0) * (hi(0) - lo(0)),
               feed = lo(1) + best.x(1) * (hi(1) - lo(1));
  const double torque = fit.model->predict(best.x);
  const double time_s = options.depth_m / feed;
  s["optimum"] = {{"speed_rpm", speed}, {"feed_m_s", feed}};
  s["max_torque_nm"] = torque;
  s["power_w"] = best.objective;
  s["power_paper_kw"] = torque * speed / kPaperPowerDivisor;
  constexpr double kActiveRelativeSlack = 1e-4;
  s["constraints"] = {{"time_per_hole_s",
                       {{"value", time_s},
                        {"limit", options.max_time_per_hole_s},
                        {"active", options.max_time_per_hole_s - time_s <=
                                       kActiveRelativeSlack * options.max_time_per_hole_s},
                        {"multiplier_w_per_s", best.lambda(0)}}}};
  s["bound_multipliers_w_per_scaled_unit"] = {{"speed_rpm_lower", best.z_lower(0)},
                                              {"feed_m_s_lower", best.z_lower(1)},
                                              {"speed_rpm_upper", best.z_upper(0)},
                                              {"feed_m_s_upper", best.z_upper(1)}};
  s["ipopt_status"] = best.status;
  s["ipopt_iterations"] = best.iterations;
  return s;
}

nlohmann::json optimize_torque_table(const std::filesystem::path& csv,
                                     const TorqueTableOptions& options) {
  nlohmann::json s = optimize_torque_table(read_torque_runs(csv), options);
  s["table"] = csv.string();
  return s;
}

}  // namespace auger::optimize
