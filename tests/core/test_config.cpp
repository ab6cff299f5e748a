// Strict config: every error class gives an InputError naming the origin, the key and what was
// expected; overrides and the built-in default behave as CLI.md says.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/config.hpp"
#include "core/error.hpp"
#include "core/files.hpp"

using auger::Config;
using auger::InputError;

namespace {
std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Config, DefaultParsesAndReads) {
  Config c = Config::defaults();
  EXPECT_EQ(c.integer("run.seed", 0, 1000), 1);
  EXPECT_DOUBLE_EQ(c.number("output.snapshot_interval_s"), 0.02);
  EXPECT_EQ(c.origin("run.seed"), "built-in default");
}

TEST(Config, UnknownKeySuggestsNearest) {
  const std::string m =
      message_of([] { Config::from_string("[output]\nsnapshot_intervl_s = 1\n", "my.toml"); });
  EXPECT_NE(m.find("my.toml"), std::string::npos) << m;
  EXPECT_NE(m.find("unknown key 'output.snapshot_intervl_s'"), std::string::npos) << m;
  EXPECT_NE(m.find("did you mean 'output.snapshot_interval_s'"), std::string::npos) << m;
}

TEST(Config, UnknownSectionIsRefused) {
  const std::string m =
      message_of([] { Config::from_string("[nosuchsection]\nx = 1\n", "a.toml"); });
  EXPECT_NE(m.find("unknown key 'nosuchsection'"), std::string::npos) << m;
}

TEST(Config, WrongTypeNamesValueAndExpectedType) {
  const std::string m =
      message_of([] { Config::from_string("[run]\nseed = \"abc\"\n", "b.toml"); });
  EXPECT_NE(m.find("b.toml: run.seed = \"abc\": expected an integer"), std::string::npos) << m;
  const std::string m2 =
      message_of([] { Config::from_string("[output]\nparaview = 3\n", "b.toml"); });
  EXPECT_NE(m2.find("expected true or false"), std::string::npos) << m2;
}

TEST(Config, MessagesPrintNumbersInShortestForm) {
  Config c = Config::from_string("[output]\nsnapshot_interval_s = 0.09\n", "g.toml");
  const std::string m = message_of([&] { c.number("output.snapshot_interval_s", 1.0, 2.0); });
  EXPECT_NE(m.find("output.snapshot_interval_s = 0.09:"), std::string::npos) << m;
}

TEST(Config, IntegerAcceptedForFloat) {
  Config c = Config::from_string("[output]\nsnapshot_interval_s = 1\n", "c.toml");
  EXPECT_DOUBLE_EQ(c.number("output.snapshot_interval_s"), 1.0);
  EXPECT_EQ(c.origin("output.snapshot_interval_s"), "c.toml");
}

TEST(Config, OutOfRangeNamesOriginKeyValueAndRange) {
  // Out of the key's own range (core/config_rules): refused when the config is loaded.
  const std::string at_load =
      message_of([] { Config::from_string("", "d.toml", {"output.snapshot_interval_s=-5"}); });
  EXPECT_NE(at_load.find("--set: output.snapshot_interval_s = -5: expected a positive number"),
            std::string::npos)
      << at_load;
  // Within it, but outside the range a reader asks for: refused when read.
  Config c = Config::from_string("", "d.toml", {"output.snapshot_interval_s=20"});
  const std::string m = message_of([&] { c.number("output.snapshot_interval_s", 1e-6, 10.0); });
  EXPECT_NE(m.find("--set: output.snapshot_interval_s = 20"), std::string::npos) << m;
  EXPECT_NE(m.find("expected a number in [1e-06, 10]"), std::string::npos) << m;
}

TEST(Config, SetOverridesAndChecks) {
  Config c = Config::defaults();
  c.set("run.seed=42");
  EXPECT_EQ(c.integer("run.seed", 0, 100), 42);
  EXPECT_NE(message_of([&] { c.set("run.seed=hello"); }).find("expected an integer"),
            std::string::npos);
  EXPECT_NE(message_of([&] { c.set("run.sed=3"); }).find("did you mean 'run.seed'"),
            std::string::npos);
  EXPECT_NE(message_of([&] { c.set("noequals"); }).find("expected section.key=value"),
            std::string::npos);
}

TEST(Config, InvalidTomlNamesFileAndLine) {
  const std::string m = message_of([] { Config::from_string("[run\nseed=1", "e.toml"); });
  EXPECT_NE(m.find("e.toml:1:"), std::string::npos) << m;
  EXPECT_NE(m.find("not valid TOML"), std::string::npos) << m;
}

TEST(Config, MissingFileIsInputError) {
  const std::string m =
      message_of([] { Config::load(std::filesystem::path("/nonexistent/x.toml")); });
  EXPECT_NE(m.find("/nonexistent/x.toml: cannot read"), std::string::npos) << m;
}

TEST(Config, ChoiceListsAllowedValues) {
  const std::string m =
      message_of([] { Config::from_string("[run]\nlog_level = \"loud\"\n", "f.toml"); });
  EXPECT_NE(
      m.find("f.toml: run.log_level = \"loud\": expected one of \"warn\", \"info\", \"debug\""),
      std::string::npos)
      << m;
  Config c = Config::defaults();
  const std::string narrower = message_of([&] { c.choice("run.log_level", {"warn", "debug"}); });
  EXPECT_NE(narrower.find(
                "built-in default: run.log_level = \"info\": expected one of \"warn\", \"debug\""),
            std::string::npos)
      << narrower;
  c.set("run.log_level=debug");
  EXPECT_EQ(c.choice("run.log_level", {"warn", "info", "debug"}), "debug");
}

TEST(Config, RoundTripsThroughToml) {
  Config c = Config::from_string("", "x", {"run.seed=7"});
  Config d = Config::from_string(c.to_toml(), "stored");
  EXPECT_EQ(d.integer("run.seed", 0, 100), 7);
}

TEST(Files, AtomicWriteLeavesNoTemporary) {
  const auto dir = std::filesystem::temp_directory_path() / "auger_test_files";
  std::filesystem::remove_all(dir);
  auger::write_file_atomic(dir / "a.txt", "hello");
  EXPECT_EQ(auger::read_file(dir / "a.txt"), "hello");
  int n = 0;
  for (auto& e : std::filesystem::directory_iterator(dir)) (void)e, ++n;
  EXPECT_EQ(n, 1);
  EXPECT_THROW(auger::write_atomically(
                   dir / "b.txt",
                   [](const std::filesystem::path&) { throw auger::RunError("writer failed"); }),
               auger::RunError);
  EXPECT_FALSE(std::filesystem::exists(dir / "b.txt"));
}
