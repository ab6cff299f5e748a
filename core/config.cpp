#include "core/config.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/config_rules.hpp"
#include "core/error.hpp"

namespace auger {
namespace {

std::string type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a number";
    case toml::node_type::boolean:
      return "true or false";
    default:
      return "a date/time";
  }
}

std::string render(const toml::node& n);

std::string render(const toml::node& n) {
  std::ostringstream os;
  if (auto s = n.as_string()) {
    os << '"' << s->get() << '"';
  } else if (auto f = n.as_floating_point()) {
    os << fmt::format("{}", f->get());  // shortest round-trip form: 0.09, not 0.0899999...
  } else if (n.is_table()) {
    os << "{table}";
  } else if (auto a = n.as_array()) {
    // Element by element, so numbers print in their shortest form here too.
    os << '[';
    for (std::size_t i = 0; i < a->size(); ++i) os << (i ? ", " : "") << render(*a->get(i));
    os << ']';
  } else {
    n.visit([&](auto&& v) { os << v; });
  }
  return os.str();
}

/// Types are compatible when equal, or an integer is given where a float is expected.
bool compatible(const toml::node& expected, const toml::node& given) {
  if (expected.type() == given.type()) return true;
  return expected.is_floating_point() && given.is_integer();
}

/// Promote integers to floats where the schema has a float, so reads see one type.
std::unique_ptr<toml::node> promoted(const toml::node& expected, const toml::node& given) {
  if (expected.is_floating_point() && given.is_integer()) {
    return std::make_unique<toml::value<double>>(static_cast<double>(given.as_integer()->get()));
  }
  std::unique_ptr<toml::node> out;
  given.visit([&](auto&& v) { out = std::make_unique<std::decay_t<decltype(v)>>(v); });
  return out;
}

void collect_keys(const toml::table& t, const std::string& prefix, std::vector<std::string>& out) {
  for (auto&& [k, v] : t) {
    std::string full = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    out.push_back(full);
    if (auto sub = v.as_table()) collect_keys(*sub, full, out);
  }
}

std::string suggestion(const toml::table& schema, std::string_view full_key) {
  std::vector<std::string> keys;
  collect_keys(schema, "", keys);
  std::string best;
  std::size_t best_d = std::string::npos;
  for (const auto& k : keys) {
    std::size_t d = edit_distance(k, full_key);
    if (d < best_d) best_d = d, best = k;
  }
  if (best.empty() || best_d > std::max<std::size_t>(3, full_key.size() / 3)) return "";
  return fmt::format(" (did you mean '{}'?)", best);
}

/// A TOML basic string literal for `s`.
std::string toml_quoted(std::string_view s) {
  std::ostringstream os;
  os << toml::value<std::string>(std::string(s));
  return os.str();
}

std::string join(std::string_view a, std::string_view b) {
  return a.empty() ? std::string(b) : fmt::format("{}.{}", a, b);
}

/// Check `user` against `schema` (same path `path`), then merge it into `target`.
void merge_checked(const toml::table& schema_root, const toml::table& schema, toml::table& target,
                   const toml::table& user, const std::string& path, std::string_view origin,
                   std::map<std::string, std::string, std::less<>>& origins) {
  for (auto&& [k, v] : user) {
    const std::string key = join(path, k.str());
    const toml::node* expected = schema.get(k.str());
    if (!expected) {
      throw InputError(
          fmt::format("{}: unknown key '{}'{}", origin, key, suggestion(schema_root, key)));
    }
    if (!compatible(*expected, v)) {
      throw InputError(
          fmt::format("{}: {} = {}: expected {}", origin, key, render(v), type_name(*expected)));
    }
    if (auto ut = v.as_table()) {
      merge_checked(schema_root, *expected->as_table(), *target.get(k.str())->as_table(), *ut, key,
                    origin, origins);
      continue;
    }
    if (auto ua = v.as_array()) {
      const toml::array& ea = *expected->as_array();
      // Arrays replace the default whole; their elements are checked against its first element.
      if (!ea.empty()) {
        for (std::size_t i = 0; i < ua->size(); ++i) {
          const toml::node& el = *ua->get(i);
          const std::string ekey = fmt::format("{}[{}]", key, i);
          if (!compatible(*ea.get(0), el)) {
            throw InputError(fmt::format("{}: {} = {}: expected {}", origin, ekey, render(el),
                                         type_name(*ea.get(0))));
          }
          if (auto et = el.as_table()) {
            // Union of the keys of the default's elements is the element schema.
            toml::table el_schema;
            for (auto&& d : ea)
              if (auto dt = d.as_table())
                for (auto&& [dk, dv] : *dt) el_schema.insert_or_assign(dk, dv);
            for (auto&& [ek, ev] : *et) {
              const toml::node* ex = el_schema.get(ek.str());
              if (!ex) {
                throw InputError(fmt::format("{}: unknown key '{}.{}'{}", origin, ekey, ek.str(),
                                             suggestion(el_schema, ek.str())));
              }
              if (!compatible(*ex, ev)) {
                throw InputError(fmt::format("{}: {}.{} = {}: expected {}", origin, ekey, ek.str(),
                                             render(ev), type_name(*ex)));
              }
            }
          }
        }
      }
      toml::array copy;
      for (std::size_t i = 0; i < ua->size(); ++i) {
        const toml::node& el = *ua->get(i);
        if (!ea.empty() && ea.get(0)->is_floating_point() && el.is_integer()) {
          copy.push_back(static_cast<double>(el.as_integer()->get()));
        } else if (auto et = el.as_table(); et && !ea.empty() && ea.get(0)->is_table()) {
          // Fill missing element keys from the default's first element; promote ints.
          toml::table filled = *ea.get(0)->as_table();
          for (auto&& [ek, ev] : *et) {
            const toml::node* ex = filled.get(ek.str());
            if (ex) {
              auto p = promoted(*ex, ev);
              filled.insert_or_assign(ek, std::move(*p));
            } else {
              filled.insert_or_assign(ek, ev);
            }
          }
          copy.push_back(std::move(filled));
        } else {
          copy.push_back(el);
        }
      }
      target.insert_or_assign(k, std::move(copy));
      origins[key] = std::string(origin);
      continue;
    }
    auto p = promoted(*expected, v);
    target.insert_or_assign(k, std::move(*p));
    origins[key] = std::string(origin);
  }
}

toml::table parse(std::string_view text, std::string_view origin) {
  try {
    return toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    const auto& s = e.source().begin;
    throw InputError(
        fmt::format("{}:{}:{}: not valid TOML: {}", origin, s.line, s.column, e.description()));
  }
}

}  // namespace

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] != b[j - 1])});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

Config Config::from_string(std::string_view user_toml, std::string_view origin,
                           const std::vector<std::string>& sets) {
  Config c;
  c.root_ = parse(default_config_text(), "built-in default");
  if (!user_toml.empty()) c.overlay(parse(user_toml, origin), origin);
  for (const auto& s : sets) c.set(s);
  check_key_rules(c);
  return c;
}

Config Config::load(const std::optional<std::filesystem::path>& file,
                    const std::vector<std::string>& sets) {
  if (!file) return from_string("", "built-in default", sets);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(*file, ec)) {
    throw InputError(fmt::format("{}: cannot read the config file: expected an existing TOML file",
                                 file->string()));
  }
  toml::table user;
  try {
    user = toml::parse_file(file->string());
  } catch (const toml::parse_error& e) {
    const auto& s = e.source().begin;
    throw InputError(fmt::format("{}:{}:{}: not valid TOML: {}", file->string(), s.line, s.column,
                                 e.description()));
  }
  Config c;
  c.root_ = parse(default_config_text(), "built-in default");
  c.overlay(user, file->string());
  for (const auto& s : sets) c.set(s);
  check_key_rules(c);
  return c;
}

void Config::overlay(const toml::table& user, std::string_view origin) {
  const toml::table schema = root_;
  merge_checked(schema, schema, root_, user, "", origin, origins_);
}

void Config::set(std::string_view assignment, std::string_view origin) {
  const auto eq = assignment.find('=');
  if (eq == std::string_view::npos || eq == 0) {
    throw InputError(fmt::format("{}: '{}': expected section.key=value", origin, assignment));
  }
  std::string key(assignment.substr(0, eq));
  std::string value(assignment.substr(eq + 1));
  while (!key.empty() && key.back() == ' ') key.pop_back();
  // Build a nested TOML snippet "a.b.c = value"; values that do not parse are strings.
  toml::table snippet;
  try {
    snippet = toml::parse(fmt::format("{} = {}", key, value));
  } catch (const toml::parse_error&) {
    try {
      snippet = toml::parse(fmt::format("{} = {}", key, toml_quoted(value)));
    } catch (const toml::parse_error&) {
      throw InputError(fmt::format("{}: '{}': expected section.key=value", origin, assignment));
    }
  }
  // A bare word given for a number key reads as a string above; report it as a type error.
  const toml::table schema = root_;
  merge_checked(schema, schema, root_, snippet, "", origin, origins_);
}

void Config::set_number(std::string_view key, double value, std::string_view origin) {
  set(fmt::format("{}={:.17g}", key, value), origin);
}

void Config::set_string(std::string_view key, std::string_view value, std::string_view origin) {
  toml::table snippet = toml::parse(fmt::format("{} = {}", key, toml_quoted(value)));
  const toml::table schema = root_;
  merge_checked(schema, schema, root_, snippet, "", origin, origins_);
}

const toml::node& Config::node(std::string_view key) const {
  auto n = root_.at_path(key);
  if (!n) {
    // A program error (a module reads a key the default lacks), not a user error.
    throw std::logic_error(
        fmt::format("config key '{}{}' is missing from examples/default.toml", prefix_, key));
  }
  return *n.node();
}

bool Config::has(std::string_view key) const { return static_cast<bool>(root_.at_path(key)); }

std::string Config::origin(std::string_view key) const {
  const std::string full = prefix_ + std::string(key);
  // The longest recorded prefix wins (an array set as a whole covers its elements).
  for (std::string k = full; !k.empty();) {
    if (auto it = origins_.find(k); it != origins_.end()) return it->second;
    const auto cut = k.find_last_of(".[");
    if (cut == std::string::npos) break;
    k.resize(cut);
  }
  return "built-in default";
}

std::string Config::value_text(std::string_view key) const { return render(node(key)); }

void Config::fail(std::string_view key, std::string_view expected) const {
  throw InputError(fmt::format("{}: {}{} = {}: expected {}", origin(key), prefix_, key,
                               value_text(key), expected));
}

void Config::fail_relation(std::string_view a, std::string_view expected_a, std::string_view b,
                           std::string_view expected_b) const {
  if (origin(a) == "built-in default" && origin(b) != "built-in default") fail(b, expected_b);
  fail(a, expected_a);
}

double Config::number(std::string_view key) const {
  const toml::node& n = node(key);
  if (auto f = n.as_floating_point()) return f->get();
  if (auto i = n.as_integer()) return static_cast<double>(i->get());
  fail(key, "a number");
}

double Config::number(std::string_view key, double lo, double hi) const {
  const double v = number(key);
  if (!(std::isfinite(v) && v >= lo && v <= hi))
    fail(key, fmt::format("a number in [{}, {}]", lo, hi));
  return v;
}

double Config::positive(std::string_view key) const {
  const double v = number(key);
  if (!(std::isfinite(v) && v > 0)) fail(key, "a positive number");
  return v;
}

std::int64_t Config::integer(std::string_view key, std::int64_t lo, std::int64_t hi) const {
  const toml::node& n = node(key);
  auto i = n.as_integer();
  if (!i) fail(key, "an integer");
  if (i->get() < lo || i->get() > hi) fail(key, fmt::format("an integer in [{}, {}]", lo, hi));
  return i->get();
}

bool Config::boolean(std::string_view key) const {
  auto b = node(key).as_boolean();
  if (!b) fail(key, "true or false");
  return b->get();
}

std::string Config::string(std::string_view key) const {
  auto s = node(key).as_string();
  if (!s) fail(key, "a string");
  return s->get();
}

std::string Config::choice(std::string_view key,
                           const std::vector<std::string_view>& allowed) const {
  const std::string v = string(key);
  for (auto a : allowed)
    if (a == v) return v;
  std::string list;
  for (auto a : allowed) list += (list.empty() ? "" : ", ") + fmt::format("\"{}\"", a);
  fail(key, "one of " + list);
}

std::vector<double> Config::numbers(std::string_view key, double lo, double hi) const {
  auto a = node(key).as_array();
  if (!a) fail(key, "an array of numbers");
  std::vector<double> out;
  for (auto&& el : *a) {
    double v;
    if (auto f = el.as_floating_point())
      v = f->get();
    else if (auto i = el.as_integer())
      v = static_cast<double>(i->get());
    else
      fail(key, "an array of numbers");
    if (!(std::isfinite(v) && v >= lo && v <= hi))
      fail(key, fmt::format("numbers in [{}, {}]", lo, hi));
    out.push_back(v);
  }
  return out;
}

std::size_t Config::array_size(std::string_view key) const {
  auto a = node(key).as_array();
  if (!a) fail(key, "an array");
  return a->size();
}

Config Config::element(std::string_view key, std::size_t index) const {
  auto a = node(key).as_array();
  if (!a || index >= a->size() || !a->get(index)->is_table()) fail(key, "an array of tables");
  Config c;
  c.root_ = *a->get(index)->as_table();
  c.prefix_ = fmt::format("{}{}[{}].", prefix_, key, index);
  const std::string origin_here = origin(key);
  for (auto&& kv : c.root_) c.origins_[c.prefix_ + std::string(kv.first.str())] = origin_here;
  return c;
}

std::string Config::to_toml() const {
  std::ostringstream os;
  os << root_;
  return os.str();
}

}  // namespace auger
