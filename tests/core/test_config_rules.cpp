// The key rules of core/config_rules: every key of the built-in schema has one, the defaults
// satisfy them, and a value out of range is refused at load whatever the scenario reads, naming
// the key the user set.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <set>
#include <string>

#include "core/config.hpp"
#include "core/config_rules.hpp"
#include "core/error.hpp"

using auger::Config;
using auger::InputError;
using auger::KeyRule;

namespace {

std::string load_error(const std::vector<std::string>& sets) {
  try {
    (void)Config::from_string("", "test.toml", sets);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ConfigRules, EverySchemaKeyHasExactlyOneRule) {
  const auto keys = auger::leaf_keys(Config::defaults().table());
  ASSERT_GT(keys.size(), 250u);
  for (const auto& key : keys) {
    int n = 0;
    for (const auto& r : auger::key_rules()) n += auger::key_matches(r.pattern, key) ? 1 : 0;
    EXPECT_EQ(n, 1) << key << ": " << n
                    << " rules in core/config_rules.cpp (a schema key needs exactly one)";
  }
}

TEST(ConfigRules, EveryRuleCoversASchemaKey) {
  const auto keys = auger::leaf_keys(Config::defaults().table());
  std::set<std::string_view> used;
  for (const auto& key : keys)
    if (const KeyRule* r = auger::rule_for(key)) used.insert(r->pattern);
  for (const auto& r : auger::key_rules())
    EXPECT_TRUE(used.count(r.pattern))
        << r.pattern << " covers no key of examples/default.toml (a stale rule)";
}

TEST(ConfigRules, ArraysOfTablesAreListedByElementKey) {
  const auto keys = auger::leaf_keys(Config::defaults().table());
  EXPECT_NE(std::find(keys.begin(), keys.end(), "calibrate.factors[].low"), keys.end());
  EXPECT_NE(std::find(keys.begin(), keys.end(), "pairs.soil_steel.eepa.exponent"), keys.end());
  EXPECT_EQ(std::count(keys.begin(), keys.end(), "calibrate.factors[].name"), 1);
}

TEST(ConfigRules, ASectionTheScenarioDoesNotReadIsCheckedToo) {
  const std::string m = load_error({"scenario.kind=\"bed\"", "drill.speed_rpm=-100"});
  EXPECT_NE(m.find("--set: drill.speed_rpm = -100: expected a number in [0, 5000]"),
            std::string::npos)
      << m;
}

TEST(ConfigRules, EachKindOfRuleRefusesWhatItShould) {
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"pairs.soil_soil.restitution=0",
       "pairs.soil_soil.restitution = 0: expected a number in (0, 1]"},
      {"materials.steel.density_kg_m3=-1",
       "materials.steel.density_kg_m3 = -1: expected a positive number"},
      {"fem.cells_radial=0", "fem.cells_radial = 0: expected an integer in [1, 256]"},
      {"auger.tip=\"spoon\"",
       "auger.tip = \"spoon\": expected one of \"cone\", \"fishtail\", \"flat\""},
      {"cone.wall_material=\"brass\"",
       "cone.wall_material = \"brass\": expected the name of a [materials.<name>]"},
      {"soil.clump_weights=[1.0, 1.0]",
       "soil.clump_weights = [1, 1]: expected an array of 4 numbers"},
      {"soil.bands.top_depth_m=[\"a\"]", "soil.bands.top_depth_m"},
      {"gap.stones.volume_fraction=[0.2, 0.1]",
       "gap.stones.volume_fraction = [0.2, 0.1]: expected two bounds"},
      {"calibrate.responses=[\"angle\"]",
       "calibrate.responses = [\"angle\"]: expected an array of strings, each one of"},
      {"optimize.evaluation.set=[\"drill.nonsense=1\"]", "(not \"drill.nonsense=1\")"},
      {"pairs.soil_soil.eepa.plasticity_ratio=1.0", "expected a number in [0, 1)"},
      {"dem.gravity_m_s2=[0.0, 0.0, nan]", "dem.gravity_m_s2"},
      {"optimize.pitch_m.value=0", "optimize.pitch_m.value = 0: expected a positive number"},
  };
  for (const auto& [set, needle] : bad) {
    const std::string m = load_error({set});
    EXPECT_NE(m.find(needle), std::string::npos) << set << " -> " << m;
  }
}

TEST(ConfigRules, AnElementOfAnArrayOfTablesIsNamedByItsIndex) {
  const std::string toml =
      "[[calibrate.factors]]\nname = \"A\"\nkey = \"pairs.soil_soil.restitution\"\nlow = 0.1\nhigh "
      "= 0.2\n"
      "paper_low = 0.1\npaper_high = 0.2\nhold = 0.1\nlimit_low = 0.0\nlimit_high = 1.0\nscale = "
      "\"cubic\"\n";
  std::string m;
  try {
    (void)Config::from_string(toml, "cal.toml");
  } catch (const InputError& e) {
    m = e.what();
  }
  EXPECT_NE(
      m.find(
          "cal.toml: calibrate.factors[0].scale = \"cubic\": expected one of \"linear\", \"log\""),
      std::string::npos)
      << m;
  try {
    (void)Config::from_string(
        "[[calibrate.factors]]\nname = \"A\"\nkey = \"drill.tip\"\nlow = 0.1\nhigh = 0.2\n",
        "cal.toml");
    m.clear();
  } catch (const InputError& e) {
    m = e.what();
  }
  EXPECT_NE(m.find("calibrate.factors[0].key = \"drill.tip\": expected a numeric key"),
            std::string::npos)
      << m;
}

TEST(ConfigRules, ARelationNamesTheKeyTheUserSet) {
  const Config only_radius = Config::from_string("", "test.toml", {"soil.radius_m=0.05"});
  try {
    only_radius.fail_relation("soil.bed_depth_m", "deeper", "soil.radius_m", "smaller");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--set: soil.radius_m = 0.05: expected smaller"),
              std::string::npos)
        << e.what();
  }
  const Config both =
      Config::from_string("", "test.toml", {"soil.radius_m=0.05", "soil.bed_depth_m=0.1"});
  try {
    both.fail_relation("soil.bed_depth_m", "deeper", "soil.radius_m", "smaller");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("soil.bed_depth_m = 0.1: expected deeper"),
              std::string::npos)
        << e.what();
  }
}

TEST(ConfigRules, TheBuiltInDefaultsAndEveryExampleSatisfyTheRules) {
  EXPECT_NO_THROW((void)Config::defaults());
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(AUGER_SOURCE_DIR) + "/examples")) {
    if (entry.path().extension() != ".toml") continue;
    try {
      (void)Config::load(entry.path());
    } catch (const InputError& e) {
      ADD_FAILURE() << entry.path() << ": " << e.what();
    }
  }
}
