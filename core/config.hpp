#pragma once
// Strict TOML configuration.
//
// The built-in default (examples/default.toml, compiled in) is also the schema: every key a
// user may set exists there with its default value, so a key the default lacks is unknown and
// a value whose TOML type differs from the default's is of the wrong type (an integer is
// accepted where the default is a float). The range of every key is checked at load, whatever
// the command or scenario reads (core/config_rules.hpp); relations between keys are checked
// where a module reads them (fail_relation names the key the user set).
// Every failure is an InputError whose one-line message names the file, the key, the value and
// what was expected; an unknown key also gets the nearest known key as a suggestion.
#include <toml++/toml.h>

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace auger {

/// Text of examples/default.toml as compiled into the program.
std::string_view default_config_text();

class Config {
 public:
  /// Built-in default, overlaid by the user file (if given), then by `--set key=value` entries.
  static Config load(const std::optional<std::filesystem::path>& file,
                     const std::vector<std::string>& sets = {});
  /// Same from TOML text (tests, stored configs); `origin` names it in messages.
  static Config from_string(std::string_view user_toml, std::string_view origin = "<string>",
                            const std::vector<std::string>& sets = {});
  /// The built-in default alone.
  static Config defaults() { return from_string("", "built-in default"); }

  /// Apply one `section.key=value` override (the value is parsed as TOML, else taken as a string).
  void set(std::string_view assignment, std::string_view origin = "--set");
  /// Set a number programmatically (batch studies vary factors this way); key must exist.
  void set_number(std::string_view key, double value, std::string_view origin = "program");
  void set_string(std::string_view key, std::string_view value,
                  std::string_view origin = "program");

  // Typed reads by dotted key ("dem.time_step_fraction"). The key must exist in the default.
  double number(std::string_view key) const;
  /// A number in the closed range [lo, hi].
  double number(std::string_view key, double lo, double hi) const;
  /// A number > 0 (and finite).
  double positive(std::string_view key) const;
  std::int64_t integer(std::string_view key, std::int64_t lo, std::int64_t hi) const;
  bool boolean(std::string_view key) const;
  std::string string(std::string_view key) const;
  /// A string that must be one of `allowed`.
  std::string choice(std::string_view key, const std::vector<std::string_view>& allowed) const;
  /// An array of numbers, each in [lo, hi].
  std::vector<double> numbers(std::string_view key, double lo, double hi) const;
  /// Array of tables (e.g. [[soil.layers]]); each element can be read with `sub`.
  std::size_t array_size(std::string_view key) const;
  /// A view of element `index` of an array of tables, keyed relative to it ("depth_m").
  Config element(std::string_view key, std::size_t index) const;
  bool has(std::string_view key) const;

  /// Where the value of `key` came from: the user file, "--set", or "built-in default".
  std::string origin(std::string_view key) const;
  /// Throw InputError: "<origin>: <key> = <value>: expected <expected>".
  [[noreturn]] void fail(std::string_view key, std::string_view expected) const;
  /// A relation between two keys does not hold: throw as fail(a, expected_a), unless only `b`
  /// was set by the user (a is a built-in default), then as fail(b, expected_b), so the message
  /// names the key the user set ("soil.radius_m too large", not "soil.bed_depth_m too small").
  [[noreturn]] void fail_relation(std::string_view a, std::string_view expected_a,
                                  std::string_view b, std::string_view expected_b) const;

  /// The merged configuration as TOML text (stored inside every result file).
  std::string to_toml() const;
  const toml::table& table() const { return root_; }

 private:
  Config() = default;
  const toml::node& node(std::string_view key) const;
  std::string value_text(std::string_view key) const;
  void overlay(const toml::table& user, std::string_view origin);

  toml::table root_;
  std::string prefix_;  // non-empty for element views: "soil.layers[1]."
  std::map<std::string, std::string, std::less<>> origins_;
};

/// Levenshtein distance, for "did you mean" suggestions.
std::size_t edit_distance(std::string_view a, std::string_view b);

}  // namespace auger
