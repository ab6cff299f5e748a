#include "optimize/drill_chain.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <stdexcept>

#include "core/config.hpp"
#include "core/error.hpp"
#include "core/files.hpp"
#include "core/keyed_files.hpp"
#include "optimize/child_process.hpp"

namespace auger::optimize {

namespace {

std::vector<std::string> string_array(const Config& cfg, std::string_view key) {
  const toml::node* node = cfg.table().at_path(key).node();
  if (node == nullptr || !node->is_array())
    cfg.fail(key, "an array of strings \"section.key=value\"");
  std::vector<std::string> out;
  for (const auto& e : *node->as_array()) {
    const auto* s = e.as_string();
    if (s == nullptr) cfg.fail(key, "an array of strings \"section.key=value\"");
    out.push_back(s->get());
  }
  return out;
}

/// The summary.json in `dir`; messages name `named` (where the folder will be when read).
nlohmann::json read_summary(const std::filesystem::path& dir, const std::filesystem::path& named) {
  std::ifstream in(dir / "summary.json");
  if (!in) throw std::runtime_error("no summary.json in " + named.string());
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(
        fmt::format("{}: summary.json is not JSON ({})", named.string(), e.what()));
  }
}

double number_at(const nlohmann::json& j, const char* key, const std::filesystem::path& where) {
  if (!j.contains(key) || !j[key].is_number())
    throw std::runtime_error(
        fmt::format("{}: summary.json has no number '{}'", where.string(), key));
  return j[key].get<double>();
}

}  // namespace

DrillChainSettings drill_chain_settings_from_config(const Config& cfg) {
  DrillChainSettings s;
  s.objective = cfg.choice("optimize.objective", {"mean_power", "peak_power", "energy_per_hole"});
  if (cfg.string("scenario.kind") != "drill" && cfg.origin("scenario.kind") != "built-in default")
    cfg.fail("scenario.kind", "\"drill\" (auger optimize evaluates drilling runs) or left out");
  s.hole_depth_m = cfg.positive("drill.depth_m");
  const double yield = cfg.positive("fem.yield_strength_pa");
  const double sf = cfg.number("fem.required_safety_factor", 1.0, 100.0);
  s.stress_limit_pa = yield / sf;
  const double required_holes = cfg.number("optimize.required_holes", 1.0, 1e12);
  s.wear_limit_m = cfg.positive("coupling.wear_allowance_m") / required_holes;
  s.time_limit_s = cfg.positive("optimize.max_time_per_hole_s");
  // A hole also takes the dwell at depth and the way back up (from the depth to the start height).
  const double withdraw = cfg.number("drill.withdraw_m_s", 0.0, 100.0);
  s.extra_time_per_hole_s =
      cfg.number("drill.dwell_s", 0.0, 1e3) +
      (withdraw > 0 ? (s.hole_depth_m + cfg.number("drill.start_clearance_m", 0.0, 10.0)) / withdraw
                    : 0.0);
  const double hole_d = cfg.positive("optimize.hole_diameter_m");
  if (cfg.number("optimize.outer_diameter_m.lower") < hole_d)
    cfg.fail("optimize.outer_diameter_m.lower",
             fmt::format("at least optimize.hole_diameter_m = {} m (the auger must cut the hole)",
                         hole_d));
  s.evaluation_sets = string_array(cfg, "optimize.evaluation.set");
  // The overrides must make a valid config (each is checked like a --set; exit 2 otherwise).
  Config reduced = Config::from_string(cfg.to_toml(), "optimize.evaluation.set", s.evaluation_sets);
  // The design variables are set per point: an override of one would silently be lost.
  for (const auto& a : s.evaluation_sets) {
    for (const char* k : {"drill.speed_rpm", "drill.feed_m_s", "auger.pitch_m",
                          "auger.blade_thickness_m", "auger.outer_diameter_m"})
      if (a.rfind(k, 0) == 0 && a.size() > std::string(k).size() &&
          (a[std::string(k).size()] == '=' || a[std::string(k).size()] == ' '))
        cfg.fail("optimize.evaluation.set",
                 fmt::format("no override of the design variable {} (set its bounds "
                             "in [optimize.*] or fix it there)",
                             k));
  }
  s.evaluation_depth_m = reduced.positive("drill.depth_m");
  if (s.evaluation_depth_m > s.hole_depth_m * (1 + 1e-12))
    cfg.fail("optimize.evaluation.set",
             fmt::format("an evaluation depth (drill.depth_m = {}) not beyond the hole depth {}",
                         s.evaluation_depth_m, s.hole_depth_m));
  return s;
}

DrillChainEvaluator::DrillChainEvaluator(DrillChainSettings s) : settings_(std::move(s)) {}

std::vector<ConstraintSpec> DrillChainEvaluator::constraints() const {
  return {{"stress_pa", settings_.stress_limit_pa, settings_.stress_limit_pa},
          {"wear_depth_per_hole_m", settings_.wear_limit_m, settings_.wear_limit_m},
          {"time_per_hole_s", settings_.time_limit_s, settings_.time_limit_s}};
}

std::vector<std::string> DrillChainEvaluator::design_sets(const Eigen::VectorXd& x) {
  if (x.size() != 5) throw std::invalid_argument("drill chain: a design vector has 5 entries");
  return {fmt::format("drill.speed_rpm={:.17g}", x(0)), fmt::format("drill.feed_m_s={:.17g}", x(1)),
          fmt::format("auger.pitch_m={:.17g}", x(2)),
          fmt::format("auger.blade_thickness_m={:.17g}", x(3)),
          fmt::format("auger.outer_diameter_m={:.17g}", x(4))};
}

std::filesystem::path DrillChainEvaluator::point_dir(const Eigen::VectorXd& x) const {
  std::string all;
  for (const auto& a : design_sets(x)) all += a + ";";
  for (const auto& a : settings_.evaluation_sets) all += a + ";";
  // A readable name, then the last 6 hex digits of the run-cache hash of everything set.
  return settings_.work_dir / fmt::format("n{:.0f}_v{:.4f}_p{:.1f}_t{:.2f}_d{:.1f}_{}", x(0), x(1),
                                          x(2) * 1e3, x(3) * 1e3, x(4) * 1e3,
                                          key_hash_hex(all).substr(10));
}

Evaluation DrillChainEvaluator::evaluate(const Eigen::VectorXd& x) {
  const auto t0 = std::chrono::steady_clock::now();
  const DrillChainSettings& s = settings_;
  Evaluation e;
  e.x = x;
  // The runs write into <dir>.partial; it becomes <dir> when they have ended (also when one
  // failed, so that the logs the error names are there), never while a run still writes.
  const std::filesystem::path dir = point_dir(x);
  std::filesystem::path work = dir;
  work += ".partial";
  std::filesystem::remove_all(work);  // left by a killed study
  ensure_directory(work);
  struct Publish {
    std::filesystem::path from, to;
    ~Publish() {
      std::error_code ec;
      std::filesystem::remove_all(to, ec);
      std::filesystem::rename(from, to, ec);
    }
  } publish{work, dir};
  const std::filesystem::path dem_dir = work / "dem", fem_dir = work / "fem";
  const std::filesystem::path dem_named = dir / "dem", fem_named = dir / "fem";  // in messages
  const std::string exe = s.auger_exe.string(), config = s.config_file.string();
  const std::string threads = std::to_string(std::max(1, s.dem_threads));

  // DEM drilling run.
  std::vector<std::string> dem_args{exe, "run", config};
  for (const auto& a : s.evaluation_sets) dem_args.insert(dem_args.end(), {"--set", a});
  for (const auto& a : s.extra_dem_sets) dem_args.insert(dem_args.end(), {"--set", a});
  for (const auto& a : design_sets(x)) dem_args.insert(dem_args.end(), {"--set", a});
  dem_args.insert(dem_args.end(),
                  {"--set", "scenario.kind=drill", "--set", "drill.load_series=true", "--out",
                   dem_dir.string(), "--threads", threads, "--quiet"});
  ChildResult dem;
  {
    std::unique_lock<std::mutex> lock(bed_mutex_, std::defer_lock);
    if (!bed_ready_.load(std::memory_order_acquire))
      lock.lock();  // the first run makes (and caches) the settled bed alone
    dem = run_child(dem_args, work / "dem.log");
    if (lock.owns_lock() && dem.exit_code == 0) bed_ready_.store(true, std::memory_order_release);
  }
  if (dem.exit_code != 0)
    throw std::runtime_error(fmt::format("DEM run failed (exit {}; {}): {}", dem.exit_code,
                                         (dir / "dem.log").string(), dem.log_tail));
  const nlohmann::json ds = read_summary(dem_dir, dem_named);

  // Blade stress and wear under its loads.
  const double holes_per_run = s.evaluation_depth_m / s.hole_depth_m;
  std::vector<std::string> fem_args{exe,
                                    "fem",
                                    config,
                                    "--loads",
                                    dem_dir.string(),
                                    "--out",
                                    fem_dir.string(),
                                    "--set",
                                    fmt::format("coupling.holes_per_run={:.17g}", holes_per_run),
                                    "--set",
                                    s.write_vtu ? "fem.write_vtu=true" : "fem.write_vtu=false",
                                    "--threads",
                                    threads,
                                    "--quiet"};
  const ChildResult fem = run_child(fem_args, work / "fem.log");
  if (fem.exit_code != 0)
    throw std::runtime_error(fmt::format("FEM run failed (exit {}; {}): {}", fem.exit_code,
                                         (dir / "fem.log").string(), fem.log_tail));
  const nlohmann::json fs = read_summary(fem_dir, fem_named);
  if (!fs.contains("coupling") || !fs["coupling"].is_object())
    throw std::runtime_error(fem_named.string() + ": summary.json has no coupling block");
  const nlohmann::json& cs = fs["coupling"];

  const double feed = x(1);
  const double time_per_hole = s.hole_depth_m / feed + s.extra_time_per_hole_s;
  const double mean_power = number_at(ds, "power_w", dem_named);
  if (s.objective == "mean_power") {
    e.objective = mean_power;
  } else if (s.objective == "peak_power") {
    e.objective = number_at(ds, "power_paper_kw", dem_named) * 1e3;
  } else {
    e.objective = mean_power * s.hole_depth_m / feed;  // the cutting part of the hole
  }
  e.constraints.resize(3);
  e.constraints(0) = number_at(fs, "max_von_mises_pa", fem_named);
  e.constraints(1) = number_at(cs, "wear_max_depth_per_hole_m", fem_named);
  e.constraints(2) = time_per_hole;
  if (!std::isfinite(e.objective) || !e.constraints.allFinite())
    throw std::runtime_error(dir.string() + ": a non-finite objective or constraint");
  e.ok = true;
  e.extra = {
      {"dir", dir.string()},
      {"mean_power_w", mean_power},
      {"max_torque_nm", ds.value("max_torque_nm", std::nan(""))},
      {"mean_torque_nm", ds.value("mean_torque_nm", std::nan(""))},
      {"power_paper_kw", ds.value("power_paper_kw", std::nan(""))},
      {"max_total_force_n", ds.value("max_total_force_n", std::nan(""))},
      {"spheres", ds.value("spheres", 0)},
      {"dem_wall_s", ds.value("wall_s", std::nan(""))},
      {"safety_factor", fs.value("safety_factor", std::nan(""))},
      {"holes_to_wear_allowance", cs.contains("holes_to_wear_allowance")
                                      ? cs["holes_to_wear_allowance"]
                                      : nlohmann::json(nullptr)},
      {"fem_wall_s", fs.value("wall_s", std::nan(""))},
      {"wall_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()}};
  return e;
}

nlohmann::json verify_point(DrillChainEvaluator& evaluator, const Eigen::VectorXd& x,
                            const std::filesystem::path& cache_file) {
  Evaluation e;
  bool cached = false;
  if (std::filesystem::exists(cache_file)) {
    std::ifstream in(cache_file);
    try {
      e = evaluation_from_json(nlohmann::json::parse(in));
      cached = e.x.size() == x.size() &&
               (e.x - x).cwiseAbs().maxCoeff() <= 1e-12 * (1 + x.cwiseAbs().maxCoeff());
    } catch (const std::exception&) {
      cached = false;
    }
  }
  if (!cached) {
    try {
      e = evaluator.evaluate(x);
    } catch (const std::exception& ex) {
      e = Evaluation{};
      e.x = x;
      e.ok = false;
      e.error = ex.what();
    }
    ensure_directory(cache_file.parent_path());
    write_json_atomic(cache_file, to_json(e));
  }
  nlohmann::json j = to_json(e);
  j["cached"] = cached;
  if (e.ok) {
    const auto specs = evaluator.constraints();
    nlohmann::json cons = nlohmann::json::object();
    bool all = true;
    for (std::size_t k = 0; k < specs.size(); ++k) {
      const double v = e.constraints(static_cast<Eigen::Index>(k));
      const bool holds = v <= specs[k].limit;
      all = all && holds;
      cons[specs[k].name] = {{"value", v}, {"limit", specs[k].limit}, {"satisfied", holds}};
    }
    j["constraints"] = cons;
    j["power_w"] = e.objective;
    j["all_satisfied"] = all;
  } else {
    j["all_satisfied"] = false;
  }
  return j;
}

}  // namespace auger::optimize
