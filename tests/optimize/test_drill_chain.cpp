// The DEM + FEM evaluator of `auger optimize` (optimize/drill_chain.hpp) against a stand-in
// `auger` (a shell script with the same command line and summary.json keys): the design vector
// reaches the children as --set overrides, the objective and constraints are read back and
// scaled as documented, the MPI launcher's environment is kept from the children, a failing
// child becomes an evaluation error that names its log, and bad study settings exit 2.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/config.hpp"
#include "core/error.hpp"
#include "optimize/child_process.hpp"
#include "optimize/drill_chain.hpp"

namespace {
namespace fs = std::filesystem;
using namespace auger;
using namespace auger::optimize;

// The stand-in: `run` writes power_w = speed/100 + feed*10 (and peak power 2x that in kW/1000),
// `fem` writes a stress of 1e6 * the drilled blade's thickness in mm and a wear per hole of 1e-9 /
// holes_per_run; both echo their arguments and any OMPI_ variable they see. speed > 350 fails
// `run`.
constexpr const char* kFakeAuger = R"SH(#!/bin/bash
cmd=$1; shift
out=""; args="$*"; speed=0; feed=0; thick=0; hpr=1
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out=$2; shift;;
    --loads) loads=$2; shift;;
    --set) case "$2" in
             drill.speed_rpm=*) speed=${2#*=};;
             drill.feed_m_s=*) feed=${2#*=};;
             auger.blade_thickness_m=*) thick=${2#*=};;
             coupling.holes_per_run=*) hpr=${2#*=};;
           esac; shift;;
  esac; shift
done
mkdir -p "$out"
echo "$args" > "$out/args.txt"
env | grep '^OMPI_' > "$out/mpi_env.txt" || true
if [ "$cmd" = run ]; then
  if awk "BEGIN{exit !($speed > 350)}"; then echo "unstable: a sphere escaped the bin" >&2; exit 1; fi
  p=$(awk "BEGIN{print $speed/100 + $feed*10}")
  echo "{\"power_w\": $p, \"power_paper_kw\": $(awk "BEGIN{print 2*$p/1000}"), \"max_torque_nm\": 1.5, \"wall_s\": 0.1}" > "$out/summary.json"
else
  thick=$(grep -o 'auger.blade_thickness_m=[0-9.e-]*' "$loads/args.txt" | cut -d= -f2)  # the run's blade
  s=$(awk "BEGIN{print 1e9*$thick}")
  w=$(awk "BEGIN{print 1e-9/$hpr}")
  echo "{\"max_von_mises_pa\": $s, \"safety_factor\": 2.0, \"coupling\": {\"wear_max_depth_per_hole_m\": $w, \"holes_to_wear_allowance\": 1e6}}" > "$out/summary.json"
fi
)SH";

class DrillChain : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("auger_drill_chain_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    exe_ = dir_ / "fake_auger";
    std::ofstream(exe_) << kFakeAuger;
    ::chmod(exe_.c_str(), 0755);
    std::ofstream(dir_ / "study.toml") << "";
  }
  void TearDown() override { fs::remove_all(dir_); }
  DrillChainSettings settings(const std::vector<std::string>& sets = {}) {
    const Config cfg = Config::from_string("", "test", sets);
    DrillChainSettings s = drill_chain_settings_from_config(cfg);
    s.auger_exe = exe_;
    s.config_file = dir_ / "study.toml";
    s.work_dir = dir_ / "evaluations";
    return s;
  }
  static std::string read(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  fs::path dir_, exe_;
};

Eigen::VectorXd point(double speed, double feed, double thickness = 0.003) {
  Eigen::VectorXd x(5);
  x << speed, feed, 0.06, thickness, 0.08;
  return x;
}

TEST_F(DrillChain, DefaultSettingsFollowTheConfig) {
  const DrillChainSettings s = settings();
  EXPECT_EQ(s.objective, "mean_power");
  EXPECT_DOUBLE_EQ(s.hole_depth_m, 0.08);
  EXPECT_DOUBLE_EQ(s.evaluation_depth_m, 0.06);  // the built-in reduced evaluation
  EXPECT_NEAR(s.stress_limit_pa, 235e6 / 1.5, 1e-6);
  EXPECT_NEAR(s.wear_limit_m, 1e-3 / 20000.0, 1e-20);
  EXPECT_DOUBLE_EQ(s.time_limit_s, 1.6);
}

TEST_F(DrillChain, EvaluatesThroughTheChildren) {
  DrillChainEvaluator ev(settings());
  const Evaluation e = ev.evaluate(point(200, 0.05, 0.004));
  ASSERT_TRUE(e.ok) << e.error;
  EXPECT_NEAR(e.objective, 2.0 + 0.5, 1e-9);
  ASSERT_EQ(e.constraints.size(), 3);
  EXPECT_NEAR(e.constraints(0), 4e6, 1e-3);  // stress from the FEM child
  EXPECT_NEAR(e.constraints(1), 1e-9 / 0.75,
              1e-14);  // wear (awk prints 6 digits) scaled by 60 mm / 80 mm per run
  EXPECT_NEAR(e.constraints(2), 0.08 / 0.05, 1e-12);  // the full hole's time
  const fs::path d = ev.point_dir(point(200, 0.05, 0.004));
  const std::string dem_args = read(d / "dem" / "args.txt");
  EXPECT_NE(dem_args.find("drill.speed_rpm=200"), std::string::npos) << dem_args;
  EXPECT_NE(dem_args.find("auger.blade_thickness_m=0.004"), std::string::npos) << dem_args;
  EXPECT_NE(dem_args.find("drill.depth_m=0.06"), std::string::npos) << dem_args;
  EXPECT_NE(dem_args.find("drill.load_series=true"), std::string::npos) << dem_args;
  const std::string fem_args = read(d / "fem" / "args.txt");
  // The runs wrote into <point>.partial, renamed to <point> when both had ended.
  EXPECT_NE(fem_args.find("--loads " + d.string() + ".partial/dem"), std::string::npos) << fem_args;
  EXPECT_FALSE(fs::exists(d.string() + ".partial"));
  EXPECT_TRUE(fs::is_regular_file(d / "fem" / "args.txt"));
  EXPECT_NE(ev.point_dir(point(200, 0.05)), ev.point_dir(point(200, 0.0500001)));
}

TEST_F(DrillChain, DwellAndWithdrawCountInTheTimePerHole) {
  DrillChainEvaluator ev(settings({"drill.dwell_s=0.5", "drill.withdraw_m_s=0.1"}));
  const Evaluation e = ev.evaluate(point(200, 0.05));
  ASSERT_TRUE(e.ok) << e.error;
  EXPECT_NEAR(e.constraints(2), 0.08 / 0.05 + 0.5 + (0.08 + 0.005) / 0.1, 1e-12);
}

TEST_F(DrillChain, ObjectivesAreSelectable) {
  DrillChainSettings s = settings({"optimize.objective=\"peak_power\""});
  DrillChainEvaluator peak(s);
  EXPECT_NEAR(peak.evaluate(point(100, 0.04)).objective, 2 * (1.0 + 0.4), 1e-9);
  s = settings({"optimize.objective=\"energy_per_hole\""});
  DrillChainEvaluator energy(s);
  EXPECT_NEAR(energy.evaluate(point(100, 0.04)).objective, (1.0 + 0.4) * 0.08 / 0.04, 1e-9);
}

TEST_F(DrillChain, ChildrenDoNotSeeTheMpiLauncher) {
  ::setenv("OMPI_COMM_WORLD_SIZE", "2", 1);
  DrillChainEvaluator ev(settings());
  const Evaluation e = ev.evaluate(point(150, 0.05));
  ::unsetenv("OMPI_COMM_WORLD_SIZE");
  ASSERT_TRUE(e.ok) << e.error;
  EXPECT_EQ(read(ev.point_dir(point(150, 0.05)) / "dem" / "mpi_env.txt"), "");
}

TEST_F(DrillChain, AFailingRunNamesItsLog) {
  DrillChainEvaluator ev(settings());
  try {
    ev.evaluate(point(390, 0.05));
    FAIL() << "expected a failure";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("DEM run failed (exit 1"), std::string::npos) << what;
    EXPECT_NE(what.find("dem.log"), std::string::npos) << what;
    EXPECT_NE(what.find("a sphere escaped the bin"), std::string::npos) << what;
  }
}

TEST_F(DrillChain, BadStudySettingsAreInputErrors) {
  auto expect_input_error = [](const std::vector<std::string>& sets, const std::string& needle) {
    try {
      (void)drill_chain_settings_from_config(Config::from_string("", "test", sets));
      ADD_FAILURE() << "accepted " << sets.front();
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_input_error({"optimize.outer_diameter_m.lower=0.06"}, "optimize.outer_diameter_m.lower");
  expect_input_error({"optimize.evaluation.set=[\"drill.speed_rpm=100\"]"},
                     "design variable drill.speed_rpm");
  expect_input_error({"optimize.evaluation.set=[\"drill.depth_m=0.1\"]"}, "evaluation depth");
  expect_input_error({"optimize.evaluation.set=[\"drill.nonsense=1\"]"}, "drill.nonsense");
  expect_input_error({"optimize.evaluation.set=[1.0]"}, "expected a string");
  expect_input_error({"optimize.required_holes=0"}, "optimize.required_holes");
  expect_input_error({"scenario.kind=\"cone\""}, "scenario.kind");
}

TEST(ChildProcess, ReportsExitCodesAndMissingPrograms) {
  const fs::path log =
      fs::temp_directory_path() / ("auger_child_" + std::to_string(::getpid()) + ".log");
  EXPECT_EQ(run_child({"/bin/sh", "-c", "echo hello; exit 3"}, log).exit_code, 3);
  EXPECT_EQ(tail_of_file(log), "hello");
  EXPECT_EQ(run_child({"/bin/true"}, log).exit_code, 0);
  const ChildResult killed = run_child({"/bin/sh", "-c", "kill -9 $$"}, log);
  EXPECT_TRUE(killed.signalled);
  EXPECT_THROW(run_child({"/nonexistent/auger"}, log), std::runtime_error);
  fs::remove(log);
}

}  // namespace
