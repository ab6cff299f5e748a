#pragma once
// The range of every key of the built-in schema (examples/default.toml), in one declarative
// table (config_rules.cpp), checked whenever a configuration is loaded: a value outside its
// range is refused at load, whatever the scenario or command, so `drill.speed_rpm = -100` is an
// error even where no drilling runs. The modules still check the relations between keys (a
// depth below the bed surface, lower < upper) where they read them; the table holds what one
// key alone must satisfy. Every key of the schema has exactly one rule (tests/core enforce it),
// so a key added to default.toml needs its rule here.
//
// Key patterns: dotted keys, where `*` stands for any one name ([materials.*], [pairs.*]) and
// `[]` for every element of an array of tables (`calibrate.factors[].low`).
#include <toml++/toml.h>

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace auger {

class Config;

struct KeyRule {
  enum class Kind {
    number,       // a finite number in the range (lo, hi; each end open or closed)
    integer,      // an integer in [lo, hi]
    flag,         // true or false
    text,         // any string (a path, a name); the reader checks what it names when it uses it
    choice,       // one of `words`
    section,      // the name of a table [<words[0]>.<name>] of the config (a material, a pair)
    numbers,      // an array of finite numbers, each in the range; `count` of them unless 0
    bounds,       // two numbers [lower, upper], lower < upper, both in the range
    choices,      // an array of strings, each one of `words`
    assignments,  // an array of "section.key=value" strings naming keys of the schema
    schema_key,   // a string naming a numeric key of the schema
  };
  std::string_view pattern;
  Kind kind = Kind::number;
  double lo = 0.0, hi = 0.0;
  bool lo_open = false, hi_open = false;
  std::vector<std::string_view> words;
  std::size_t count = 0;

  /// What a value must be, as the end of an error message ("a number in (0, 1]").
  std::string expected() const;
};

/// The table.
const std::vector<KeyRule>& key_rules();

/// Whether `pattern` covers `key` (same number of parts; `*` matches any one part).
bool key_matches(std::string_view pattern, std::string_view key);

/// The rule whose pattern covers `key` (a leaf key as leaf_keys writes it), or nullptr.
const KeyRule* rule_for(std::string_view key);

/// Every leaf key of `t` (a value that is not a table); the keys of the elements of an array of
/// tables as "key[].element", each once.
std::vector<std::string> leaf_keys(const toml::table& t);

/// Check every key of `cfg` against its rule; InputError (Config::fail: origin, key, value,
/// what was expected) at the first key out of range.
void check_key_rules(const Config& cfg);

}  // namespace auger
