// The calibration workflow with two responses (repose angle and cone index) on analytic stand-in
// virtual tests: compatible targets are both met, conflicting ones give a reported trade-off
// whose compromise lies between the two single-response optima, the weights move it, log-scale
// factors, the run store keys the two responses apart and a killed calibration resumes.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "calibrate/joint.hpp"
#include "calibrate/workflow.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "core/files.hpp"

namespace {

using namespace auger;
using namespace auger::calibrate;

std::filesystem::path fresh_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("auger_test_multi_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

/// A reference CSV in the Table 1 layout with the given repeats at 10 cm (and other rows).
std::filesystem::path write_csv(const std::filesystem::path& dir, const std::string& row10) {
  const auto p = dir / "table.csv";
  std::ofstream(p) << "depth_cm,pressure_kpa_1,pressure_kpa_2,pressure_kpa_3,pressure_kpa_4\n10,"
                   << row10 << "\n20,1207,724,621,828\n";
  return p;
}

/// Three factors: γ and G on a log scale, friction linear (the strength factors of issue #5).
std::string factors_toml(bool log_scale = true) {
  const std::string scale = log_scale ? "log" : "linear";
  return R"(
[[calibrate.factors]]
name = "G"
key = "pairs.soil_soil.surface_energy_j_m2"
scale = ")" +
         scale + R"("
low = 0.05
high = 50.0
paper_low = 0.05
paper_high = 50.0
hold = 0.5
limit_low = 0.01
limit_high = 100.0
[[calibrate.factors]]
name = "S"
key = "materials.soil.shear_modulus_pa"
scale = ")" +
         scale + R"("
low = 1.0e6
high = 4.0e6
paper_low = 1.0e6
paper_high = 4.0e6
hold = 1.0e6
limit_low = 5.0e5
limit_high = 1.0e7
[[calibrate.factors]]
name = "B"
key = "pairs.soil_soil.static_friction"
low = 0.3
high = 0.8
paper_low = 0.3
paper_high = 0.8
hold = 0.36
limit_low = 0.0
limit_high = 1.5
)";
}

Config config_with(const std::filesystem::path& csv, const std::vector<std::string>& sets = {},
                   bool log_scale = true) {
  std::vector<std::string> all{"calibrate.responses=[\"repose_angle\", \"cone_index\"]",
                               "calibrate.cone.reference_csv=\"" + csv.string() + "\"",
                               "calibrate.screen_paper_ranges=false",
                               "calibrate.centre_points=3",
                               "calibrate.validation_runs=2",
                               "calibrate.pareto_points=11",
                               "calibrate.cone.set=[\"cone.bin_diameter_m=0.06\"]"};
  all.insert(all.end(), sets.begin(), sets.end());
  return Config::from_string(factors_toml(log_scale), "test.toml", all);
}

/// The stand-ins: the angle rises with log10 γ and with friction; the cone index is a power law
/// of γ and G (q ∝ γ^0.6 G^0.3, dem/CONE.md's scaling), so ln q is linear in the log factors.
double angle_of(const Config& c) {
  const double u = std::log10(c.number("pairs.soil_soil.surface_energy_j_m2"));
  const double b = c.number("pairs.soil_soil.static_friction");
  return 30.0 + 3.0 * u + 10.0 * (b - 0.55);
}
double cone_of(const Config& c) {
  const double g = c.number("pairs.soil_soil.surface_energy_j_m2");
  const double s = c.number("materials.soil.shear_modulus_pa");
  return 10.0 * std::pow(g, 0.6) * std::pow(s / 1e6, 0.3);
}

struct Stand {
  std::atomic<int> calls{0}, cone_calls{0};
  int fail_after = -1;
  VirtualTest test() {
    return [this](const RunRequest& r) -> RunOutput {
      const int n = ++calls;
      if (fail_after >= 0 && n > fail_after) throw RunError("killed");
      const double noise = 1e-3 * std::sin(static_cast<double>(r.seed) * 1.7);
      if (r.response == "cone_index") {
        ++cone_calls;
        // The workflow applies the response's overrides before the run.
        EXPECT_DOUBLE_EQ(r.config->number("cone.bin_diameter_m"), 0.06);
        return {cone_of(*r.config) * (1.0 + noise), 1e-5};
      }
      EXPECT_EQ(r.response, "repose_angle");
      EXPECT_DOUBLE_EQ(r.config->number("cone.bin_diameter_m"),
                       Config::defaults().number("cone.bin_diameter_m"));
      return {angle_of(*r.config) + noise, 2e-5};
    };
  }
};

TEST(WorkflowMulti, ReadsTheConeTargetFromTheTable) {
  const auto dir = fresh_dir("target");
  const WorkflowSettings s =
      read_workflow_settings(config_with(write_csv(dir, "276,586,517,793")), 1);
  ASSERT_EQ(s.responses.size(), 2u);
  EXPECT_EQ(s.responses[0].name, "repose_angle");
  EXPECT_DOUBLE_EQ(s.responses[0].target, 35.55);
  EXPECT_DOUBLE_EQ(s.responses[0].uncertainty, 2.0);
  EXPECT_EQ(s.responses[1].name, "cone_index");
  EXPECT_DOUBLE_EQ(s.responses[1].target, 543.0);  // Table 1 at 10 cm: mean of the four repeats
  // Sample sd of 276, 586, 517, 793.
  const double sd = std::sqrt(((276 - 543.0) * (276 - 543.0) + (586 - 543.0) * (586 - 543.0) +
                               (517 - 543.0) * (517 - 543.0) + (793 - 543.0) * (793 - 543.0)) /
                              3.0);
  EXPECT_NEAR(s.responses[1].uncertainty, sd, 1e-9);
  EXPECT_TRUE(s.responses[1].log);
  EXPECT_NEAR(s.responses[1].sd_model(), sd / 543.0, 1e-12);
  EXPECT_TRUE(s.factors[0].log_scale);
  EXPECT_FALSE(s.factors[2].log_scale);
  // The repose keeps the store key of single-response calibrations; the cone's carries its
  // overrides.
  EXPECT_EQ(s.responses[0].store_key(), "");
  EXPECT_EQ(s.responses[1].store_key(), "cone_index|cone.bin_diameter_m=0.06");
}

// Compatible targets: 30° and 20 kPa are met together on a curve of settings (the stand-ins have
// one: u = 0.35, b = 0.445 at G = 2 MPa, among others), so both misfits end within 1 sd.
TEST(WorkflowMulti, CompatibleTargetsAreBothMet) {
  const auto dir = fresh_dir("compatible");
  const Config cfg =
      config_with(write_csv(dir, "16,19,21,24"), {"calibrate.target_angle_deg=30.0"});
  const WorkflowSettings s = read_workflow_settings(cfg, 1);
  Stand st;
  const WorkflowResult r = run_workflow(cfg, s, st.test(), dir / "out");
  ASSERT_TRUE(r.tradeoff.has_value());
  EXPECT_TRUE(r.tradeoff->both_met) << r.tradeoff->sentence;
  EXPECT_NE(r.tradeoff->sentence.find("Both targets are met"), std::string::npos);
  ASSERT_EQ(r.responses.size(), 2u);
  // Met: each within its uncertainty (1 sd), predicted and validated.
  EXPECT_LT(std::abs(r.responses[0].predicted_misfit), 1.0);
  EXPECT_LT(std::abs(r.responses[1].predicted_misfit), 1.0);
  EXPECT_LT(std::abs(r.responses[0].validation_misfit), 1.0);
  EXPECT_LT(std::abs(r.responses[1].validation_misfit), 1.0);
  EXPECT_NEAR(r.responses[1].validation_mean, 20.0, 2.0);
  // Every design point ran both responses (PB12 + 2 path... + BBD 15 + 2 validation).
  EXPECT_EQ(st.cone_calls.load() * 2, st.calls.load());
  // Cost: the time step of each response's validation runs and their wall time.
  EXPECT_DOUBLE_EQ(r.responses[0].time_step_s, 2e-5);
  EXPECT_DOUBLE_EQ(r.responses[1].time_step_s, 1e-5);
  EXPECT_EQ(r.responses[1].validation.size(), 2u);
  const auto j = workflow_json(s, r);
  for (const char* key : {"calibrated", "predicted_angle_deg", "validation_angles_deg",
                          "relative_error_pct", "responses", "tradeoff"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_TRUE(j["responses"]["cone_index"].contains("validation_misfit_sd"));
  EXPECT_TRUE(j["responses"]["cone_index"].contains("time_step_s"));
  EXPECT_TRUE(j["tradeoff"]["both_met"].get<bool>());
  const std::string md = read_file(dir / "out" / "report.md");
  EXPECT_NE(md.find("ANOVA of repose_angle (screening)"), std::string::npos);
  EXPECT_NE(md.find("ANOVA of cone_index (screening)"), std::string::npos);
  EXPECT_NE(md.find("Quadratic model of cone_index"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "tradeoff.svg"));
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "pareto_screening_cone_index.svg"));
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "pareto_screening_repose_angle.svg"));
}

struct Conflict {
  WorkflowSettings s;
  WorkflowResult r;
};

// Conflicting targets: the heap wants little cohesion (30° at γ ~ 1), the cone 543 kPa wants
// γ ~ 10³: not both inside the ranges.
Conflict conflicting(const std::string& name, double angle_weight) {
  const auto dir = fresh_dir(name);
  const Config cfg = config_with(write_csv(dir, "276,586,517,793"),
                                 {"calibrate.target_angle_deg=30.0",
                                  "calibrate.angle_weight=" + std::to_string(angle_weight)});
  Conflict c;
  c.s = read_workflow_settings(cfg, 1);
  Stand st;
  c.r = run_workflow(cfg, c.s, st.test(), dir / "out");
  return c;
}

TEST(WorkflowMulti, ConflictingTargetsReportTheTradeoff) {
  const Conflict c = conflicting("conflict", 1.0);
  const WorkflowResult& r = c.r;
  ASSERT_TRUE(r.tradeoff.has_value());
  const Tradeoff& t = *r.tradeoff;
  EXPECT_FALSE(t.both_met);
  EXPECT_NE(t.sentence.find("Both targets cannot be met"), std::string::npos) << t.sentence;
  ASSERT_EQ(t.front.size(), 11u);
  // λ = 1 is the angle alone, λ = 0 the cone alone: the angle misfit grows and the cone misfit
  // shrinks along the front (from λ = 1 down to λ = 0), each monotone.
  const auto& angle_only = t.front.back();
  const auto& cone_only = t.front.front();
  EXPECT_LT(std::abs(angle_only.misfit[0]), std::abs(cone_only.misfit[0]));
  EXPECT_LT(std::abs(cone_only.misfit[1]), std::abs(angle_only.misfit[1]));
  for (std::size_t i = 1; i < t.front.size(); ++i) {
    EXPECT_LE(std::abs(t.front[i].misfit[0]), std::abs(t.front[i - 1].misfit[0]) + 1e-6) << i;
    EXPECT_GE(std::abs(t.front[i].misfit[1]), std::abs(t.front[i - 1].misfit[1]) - 1e-6) << i;
  }
  // The compromise lies between the two single-response optima, for both responses.
  const double a = r.responses[0].predicted, q = r.responses[1].predicted;
  EXPECT_GT(a, std::min(angle_only.predicted[0], cone_only.predicted[0]) - 1e-9);
  EXPECT_LT(a, std::max(angle_only.predicted[0], cone_only.predicted[0]) + 1e-9);
  EXPECT_GT(q, std::min(angle_only.predicted[1], cone_only.predicted[1]) - 1e-9);
  EXPECT_LT(q, std::max(angle_only.predicted[1], cone_only.predicted[1]) + 1e-9);
  // Strictly inside: neither target is given up (the angle above 30°, the cone below 543 kPa).
  EXPECT_GT(r.responses[0].predicted_misfit, 0.05);
  EXPECT_LT(r.responses[1].predicted_misfit, -0.05);
  // The validation runs measure the compromise the surfaces predict (the stand-ins are smooth).
  EXPECT_NEAR(r.responses[0].validation_mean, a, 0.05 * std::abs(a));
  EXPECT_NEAR(r.responses[1].validation_mean, q, 0.1 * q);
  const auto j = workflow_json(c.s, r);
  EXPECT_FALSE(j["tradeoff"]["both_met"].get<bool>());
  EXPECT_EQ(j["tradeoff"]["front"].size(), 11u);
  const std::string md = read_file(std::filesystem::temp_directory_path() /
                                   "auger_test_multi_conflict" / "out" / "report.md");
  EXPECT_NE(md.find("Both targets cannot be met"), std::string::npos);
  EXPECT_NE(md.find("![Trade-off](tradeoff.svg)"), std::string::npos);
}

TEST(WorkflowMulti, WeightsMoveTheCompromise) {
  const Conflict heavy = conflicting("weight_heavy", 20.0);
  const Conflict light = conflicting("weight_light", 0.05);
  // More weight on the angle: the angle closer to its target, the cone farther from its.
  EXPECT_LT(std::abs(heavy.r.responses[0].predicted_misfit),
            std::abs(light.r.responses[0].predicted_misfit));
  EXPECT_GT(std::abs(heavy.r.responses[1].predicted_misfit),
            std::abs(light.r.responses[1].predicted_misfit));
}

// A log-scale factor is designed in log10: the screening levels are the range ends, the centre
// is the geometric mean, and the steepest path moves γ by equal ratios (equal differences on the
// linear scale); the first-order model of ln q, linear in log10 γ and log10 G, is then exact.
TEST(WorkflowMulti, LogScaleFactors) {
  const auto dir = fresh_dir("log");
  for (bool log_scale : {true, false}) {
    const Config cfg =
        config_with(write_csv(dir, "16,19,21,24"), {"calibrate.target_angle_deg=30.0"}, log_scale);
    const WorkflowSettings s = read_workflow_settings(cfg, 1);
    Stand st;
    const WorkflowResult r =
        run_workflow(cfg, s, st.test(), dir / (log_scale ? "out_log" : "out_lin"));
    const Eigen::MatrixXd x = r.screening.front().physical();
    for (int i = 0; i < x.rows(); ++i)
      EXPECT_TRUE(std::abs(x(i, 0) - 0.05) < 1e-12 || std::abs(x(i, 0) - 50.0) < 1e-9) << x(i, 0);
    const auto& cone = *r.screening.front().responses[1].analysis;
    const Eigen::MatrixXd path = r.steepest.physical();  // columns: G, S, B (all three carried on)
    ASSERT_GE(path.rows(), 3);
    const double ratio1 = path(1, 0) / path(0, 0), ratio2 = path(2, 0) / path(1, 0);
    const double diff1 = path(1, 0) - path(0, 0), diff2 = path(2, 0) - path(1, 0);
    if (log_scale) {
      EXPECT_NEAR(path(0, 0), std::sqrt(0.05 * 50.0), 1e-9);  // the path starts at the centre
      EXPECT_NEAR(ratio1, ratio2, 1e-9 * ratio1);
      EXPECT_GT(std::abs(diff1 - diff2), 1e-3);
      EXPECT_GT(cone.r2, 0.99999);
      EXPECT_GT(r.calibrated.at("G"), 0.01);
      EXPECT_LT(r.calibrated.at("G"), 100.0);
    } else {
      EXPECT_NEAR(path(0, 0), 0.5 * (0.05 + 50.0), 1e-9);
      EXPECT_NEAR(diff1, diff2, 1e-9 * std::abs(diff1));
      EXPECT_GT(std::abs(ratio1 - ratio2), 1e-3);
    }
  }
}

// A repose run and a cone run of the same parameters and seed are two stored runs; a killed
// two-response calibration resumes without running a finished run again.
TEST(WorkflowMulti, StoreKeysResponsesApartAndResumes) {
  const auto dir = fresh_dir("resume");
  const Config cfg =
      config_with(write_csv(dir, "16,19,21,24"), {"calibrate.target_angle_deg=30.0"});
  const WorkflowSettings s = read_workflow_settings(cfg, 1);
  const std::map<std::string, double> p{{"a.x", 1.0}};
  EXPECT_NE(RunStore::hash(p, 1, s.responses[1].store_key()),
            RunStore::hash(p, 1, s.responses[0].store_key()));
  {
    const RunStore store(dir / "store");
    store.put(p, 1, 35.0, 1.0, s.responses[0].store_key());
    store.put(p, 1, 7.0, 2.0, s.responses[1].store_key(), 3e-5);
    EXPECT_DOUBLE_EQ(*store.find(p, 1, s.responses[0].store_key()), 35.0);
    EXPECT_DOUBLE_EQ(*store.find(p, 1, s.responses[1].store_key()), 7.0);
    EXPECT_DOUBLE_EQ(*store.find_time_step_s(p, 1, s.responses[1].store_key()), 3e-5);
    EXPECT_FALSE(store.find(p, 1, "cone_index|other").has_value());
  }
  Stand clean;
  const WorkflowResult reference = run_workflow(cfg, s, clean.test(), dir / "clean");
  Stand first;
  first.fail_after = 21;  // inside the screening (24 runs: 12 points × 2 responses)
  EXPECT_THROW(run_workflow(cfg, s, first.test(), dir / "killed"), RunError);
  Stand second;
  const WorkflowResult r = run_workflow(cfg, s, second.test(), dir / "killed");
  EXPECT_EQ(r.runs_reused, reference.runs_reused + 21);
  EXPECT_EQ(second.calls.load(), clean.calls.load() - 21);
  EXPECT_DOUBLE_EQ(r.responses[1].validation_mean, reference.responses[1].validation_mean);
}

TEST(WorkflowMulti, JointMinimumOfTwoLinesMeetsBoth) {
  // Two first-order surfaces in two factors that cross inside the box: J = 0 is reachable.
  Dataset d;
  d.factor_names = {"x", "y"};
  d.x.resize(5, 2);
  d.x << -1, -1, 1, -1, -1, 1, 1, 1, 0, 0;
  Eigen::VectorXd y1(5), y2(5);
  for (int i = 0; i < 5; ++i) y1[i] = 1.0 + d.x(i, 0), y2[i] = 2.0 - d.x(i, 1);
  const std::vector<Factor> f{{"x", -1, 1}, {"y", -1, 1}};
  d.y = y1;
  const Analysis a1 = analyze(d, ModelKind::linear, f);
  d.y = y2;
  const Analysis a2 = analyze(d, ModelKind::linear, f);
  const std::vector<JointTerm> terms{{&a1, 1.5, 0.1, 1.0}, {&a2, 2.25, 0.1, 1.0}};
  const JointPoint p = minimise_joint(terms, {});
  EXPECT_NEAR(p.coded[0], 0.5, 1e-6);
  EXPECT_NEAR(p.coded[1], -0.25, 1e-6);
  EXPECT_TRUE(all_met(p));
  // Out of reach (y1 = 5 needs x = 4): clipped to the box edge, misfit reported.
  const std::vector<JointTerm> far{{&a1, 5.0, 0.1, 1.0}, {&a2, 2.25, 0.1, 1.0}};
  const JointPoint q = minimise_joint(far, {});
  EXPECT_NEAR(q.coded[0], 1.0, 1e-9);
  EXPECT_FALSE(all_met(q));
  EXPECT_NEAR(q.misfit[0], -30.0, 1e-6);
}

TEST(WorkflowMulti, InputErrors) {
  const auto dir = fresh_dir("errors");
  const auto csv = write_csv(dir, "276,586,517,793");
  auto expect_error = [&](const std::vector<std::string>& sets, const std::string& key) {
    try {
      read_workflow_settings(config_with(csv, sets), 1);
      ADD_FAILURE() << "accepted " << sets.front();
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  expect_error({"calibrate.responses=[\"repose_angle\", \"shear_vane\"]"}, "calibrate.responses");
  expect_error({"calibrate.responses=[\"cone_index\", \"cone_index\"]"}, "calibrate.responses");
  expect_error({"calibrate.responses=[]"}, "calibrate.responses");
  expect_error({"calibrate.cone.reference_csv=\"" + (dir / "missing.csv").string() + "\""},
               "calibrate.cone.reference_csv");
  expect_error({"calibrate.cone.depth_cm=50.0"}, "calibrate.cone.depth_cm");
  expect_error({"calibrate.cone.window_max_m=0.5"}, "calibrate.cone.window_max_m");
  expect_error({"calibrate.cone.window_min_m=0.01", "calibrate.cone.window_max_m=0.005"},
               "calibrate.cone.window_max_m");
  expect_error({"calibrate.cone.set=[\"cone.no_such_key=1\"]"}, "cone.no_such_key");
  expect_error({"calibrate.cone.set=[\"pairs.soil_soil.static_friction=0.5\"]"},
               "calibrate.cone.set");
  expect_error({"calibrate.angle_uncertainty_deg=0.0"}, "calibrate.angle_uncertainty_deg");
  // A log factor needs limit_low > 0.
  {
    std::string toml = factors_toml();
    toml.replace(toml.find("limit_low = 0.01"), 16, "limit_low = 0.0");
    try {
      read_workflow_settings(Config::from_string(toml, "test.toml"), 1);
      ADD_FAILURE() << "accepted a log factor with limit_low 0";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("limit_low"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("log"), std::string::npos) << e.what();
    }
  }
  // A bad CSV line names the file setting.
  const auto bad = dir / "bad.csv";
  std::ofstream(bad) << "depth_cm,a,b\n10,1,x\n";
  expect_error({"calibrate.cone.reference_csv=\"" + bad.string() + "\""},
               "calibrate.cone.reference_csv");
}

}  // namespace
