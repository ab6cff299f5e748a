#include "optimize/store.hpp"

#include <fmt/format.h>

#include <cmath>

#include "core/error.hpp"
#include "core/files.hpp"

namespace auger::optimize {
namespace {
constexpr const char* kFormat = "auger-optimize-evaluations";
constexpr int kFormatVersion = 1;
constexpr double kKeyResolution = 1e-9;  // of each variable's range
}  // namespace

EvaluationStore::EvaluationStore(std::filesystem::path path, DesignSpace space,
                                 std::vector<ConstraintSpec> constraints)
    : path_(std::move(path)), space_(std::move(space)), constraints_(std::move(constraints)) {
  if (path_.empty() || !std::filesystem::exists(path_)) return;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_file(path_));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(fmt::format("{}: not an evaluation store ({})", path_.string(), e.what()));
  }
  if (j.value("format", "") != kFormat)
    throw InputError(fmt::format("{}: format = \"{}\": expected \"{}\"", path_.string(),
                                 j.value("format", ""), kFormat));
  if (j.at("variables").get<std::vector<std::string>>() != space_.names)
    throw InputError(fmt::format("{}: variables = {}: expected {} (the study's design variables)",
                                 path_.string(), j.at("variables").dump(),
                                 nlohmann::json(space_.names).dump()));
  std::vector<std::string> names;
  for (const auto& c : constraints_) names.push_back(c.name);
  if (j.at("constraints").get<std::vector<std::string>>() != names)
    throw InputError(fmt::format("{}: constraints = {}: expected {}", path_.string(),
                                 j.at("constraints").dump(), nlohmann::json(names).dump()));
  for (const auto& row : j.at("evaluations")) {
    Evaluation e = evaluation_from_json(row);
    index_[key(e.x)] = rows_.size();
    rows_.push_back(std::move(e));
  }
  resumed_ = rows_.size();
}

std::string EvaluationStore::key(const Eigen::VectorXd& x) const {
  std::string k;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double range = space_.upper(i) - space_.lower(i);
    const double step =
        range > 0.0 ? range * kKeyResolution : std::max(std::abs(x(i)), 1.0) * kKeyResolution;
    k += fmt::format("{},", std::llround((x(i) - space_.lower(i)) / step));
  }
  return k;
}

std::optional<Evaluation> EvaluationStore::find(const Eigen::VectorXd& x) const {
  std::lock_guard lock(mutex_);
  const auto it = index_.find(key(x));
  if (it == index_.end()) return std::nullopt;
  return rows_[it->second];
}

void EvaluationStore::add(const Evaluation& e) {
  std::lock_guard lock(mutex_);
  const std::string k = key(e.x);
  if (const auto it = index_.find(k); it != index_.end()) {
    rows_[it->second] = e;
  } else {
    index_[k] = rows_.size();
    rows_.push_back(e);
  }
  write_locked();
}

std::size_t EvaluationStore::size() const {
  std::lock_guard lock(mutex_);
  return rows_.size();
}

std::vector<Evaluation> EvaluationStore::all() const {
  std::lock_guard lock(mutex_);
  return rows_;
}

void EvaluationStore::write_locked() const {
  if (path_.empty()) return;
  nlohmann::json j;
  j["format"] = kFormat;
  j["version"] = kFormatVersion;
  j["variables"] = space_.names;
  nlohmann::json names = nlohmann::json::array(), limits = nlohmann::json::array();
  for (const auto& c : constraints_) {
    names.push_back(c.name);
    limits.push_back(c.limit);
  }
  j["constraints"] = names;
  j["constraint_limits"] = limits;
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& e : rows_) rows.push_back(to_json(e));
  j["evaluations"] = rows;
  write_json_atomic(path_, j);
}

}  // namespace auger::optimize
