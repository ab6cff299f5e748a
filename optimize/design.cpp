#include "optimize/design.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "core/config.hpp"
#include "core/error.hpp"

namespace auger::optimize {

int DesignSpace::free_count() const {
  int d = 0;
  for (bool f : fixed) d += f ? 0 : 1;
  return d;
}

std::vector<int> DesignSpace::free_indices() const {
  std::vector<int> idx;
  for (std::size_t i = 0; i < fixed.size(); ++i)
    if (!fixed[i]) idx.push_back(static_cast<int>(i));
  return idx;
}

Eigen::VectorXd DesignSpace::to_physical(const Eigen::VectorXd& u) const {
  const auto idx = free_indices();
  if (u.size() != static_cast<Eigen::Index>(idx.size()))
    throw std::invalid_argument(fmt::format(
        "design space: {} scaled coordinates for {} free variables", u.size(), idx.size()));
  Eigen::VectorXd x = fixed_value;
  for (std::size_t k = 0; k < idx.size(); ++k) {
    const int i = idx[k];
    x(i) = lower(i) + u(static_cast<Eigen::Index>(k)) * (upper(i) - lower(i));
  }
  return x;
}

Eigen::VectorXd DesignSpace::to_scaled(const Eigen::VectorXd& x) const {
  const auto idx = free_indices();
  if (x.size() != static_cast<Eigen::Index>(size()))
    throw std::invalid_argument(
        fmt::format("design space: vector of {} for {} variables", x.size(), size()));
  Eigen::VectorXd u(static_cast<Eigen::Index>(idx.size()));
  for (std::size_t k = 0; k < idx.size(); ++k) {
    const int i = idx[k];
    u(static_cast<Eigen::Index>(k)) = (x(i) - lower(i)) / (upper(i) - lower(i));
  }
  return u;
}

void DesignSpace::check() const {
  const auto n = static_cast<Eigen::Index>(names.size());
  if (lower.size() != n || upper.size() != n || fixed_value.size() != n ||
      fixed.size() != names.size())
    throw std::invalid_argument(
        "design space: names, bounds, fixed flags and values differ in size");
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& name = names[static_cast<std::size_t>(i)];
    if (fixed[static_cast<std::size_t>(i)]) {
      if (fixed_value(i) < lower(i) || fixed_value(i) > upper(i))
        throw std::invalid_argument(fmt::format("design space: fixed {} = {} outside [{}, {}]",
                                                name, fixed_value(i), lower(i), upper(i)));
    } else if (!(lower(i) < upper(i))) {
      throw std::invalid_argument(
          fmt::format("design space: {} has lower {} >= upper {}", name, lower(i), upper(i)));
    }
  }
}

const std::vector<std::string>& auger_design_variable_names() {
  static const std::vector<std::string> names{"speed_rpm", "feed_m_s", "pitch_m",
                                              "blade_thickness_m", "outer_diameter_m"};
  return names;
}

DesignSpace design_space_from_config(const Config& cfg) {
  DesignSpace s;
  s.names = auger_design_variable_names();
  const auto n = static_cast<Eigen::Index>(s.names.size());
  s.lower.resize(n);
  s.upper.resize(n);
  s.fixed_value.resize(n);
  s.fixed.resize(s.names.size());
  for (Eigen::Index i = 0; i < n; ++i) {
    const std::string base = "optimize." + s.names[static_cast<std::size_t>(i)];
    s.lower(i) = cfg.positive(base + ".lower");
    s.upper(i) = cfg.positive(base + ".upper");
    s.fixed[static_cast<std::size_t>(i)] = cfg.boolean(base + ".fixed");
    s.fixed_value(i) = cfg.positive(base + ".value");
    if (!(s.lower(i) < s.upper(i)))
      cfg.fail(base + ".upper", fmt::format("a value above {}.lower = {}", base, s.lower(i)));
    if (s.fixed_value(i) < s.lower(i) || s.fixed_value(i) > s.upper(i))
      cfg.fail(base + ".value", fmt::format("a value within [{}, {}]", s.lower(i), s.upper(i)));
  }
  if (s.free_count() == 0)
    cfg.fail("optimize.speed_rpm.fixed", "at least one free design variable");
  return s;
}

double ConstraintSpec::effective_scale() const {
  if (scale > 0.0) return scale;
  return std::abs(limit) > 0.0 ? std::abs(limit) : 1.0;
}

Evaluator::~Evaluator() = default;

namespace {
nlohmann::json vec_json(const Eigen::VectorXd& v) {
  return nlohmann::json(std::vector<double>(v.data(), v.data() + v.size()));
}
Eigen::VectorXd json_vec(const nlohmann::json& j) {
  const auto v = j.get<std::vector<double>>();
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}
}  // namespace

nlohmann::json to_json(const Evaluation& e) {
  nlohmann::json j;
  j["x"] = vec_json(e.x);
  // NaN is not JSON: a failed evaluation stores null for its numbers.
  j["objective"] = std::isfinite(e.objective) ? nlohmann::json(e.objective) : nlohmann::json();
  nlohmann::json g = nlohmann::json::array();
  for (Eigen::Index i = 0; i < e.constraints.size(); ++i)
    g.push_back(std::isfinite(e.constraints(i)) ? nlohmann::json(e.constraints(i))
                                                : nlohmann::json());
  j["constraints"] = g;
  j["ok"] = e.ok;
  j["error"] = e.error;
  j["extra"] = e.extra;
  return j;
}

Evaluation evaluation_from_json(const nlohmann::json& j) {
  Evaluation e;
  e.x = json_vec(j.at("x"));
  e.objective = j.at("objective").is_null() ? std::nan("") : j.at("objective").get<double>();
  const auto& g = j.at("constraints");
  e.constraints.resize(static_cast<Eigen::Index>(g.size()));
  for (std::size_t i = 0; i < g.size(); ++i)
    e.constraints(static_cast<Eigen::Index>(i)) =
        g[i].is_null() ? std::nan("") : g[i].get<double>();
  e.ok = j.at("ok").get<bool>();
  e.error = j.value("error", std::string());
  e.extra = j.value("extra", nlohmann::json::object());
  return e;
}

}  // namespace auger::optimize
