#pragma once
// Seeded random mutation of input files for the reader fuzz tests (tests/<module>/test_*fuzz*.cpp
// and slow_*fuzz*.cpp): from a valid input, each mutant is made by one to four random edits
// (bit flips, byte replacements, insertions of random or "interesting" bytes and tokens,
// deletions, duplications, truncation, swapped lines, numbers replaced by nan/inf/huge/negative
// values), or is random bytes or random printable text outright. The same seed gives the same
// inputs, so a failure is reproduced by its index.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "core/error.hpp"

namespace auger::fuzz {

class Mutator {
 public:
  explicit Mutator(std::uint64_t seed) : rng_(seed) {}

  /// A mutant of `valid` (text: also token-level edits of numbers and words).
  std::string mutate(const std::string& valid, bool text) {
    const int kind = pick(0, 19);
    if (kind == 0) return random_bytes(pick(0, 512));
    if (kind == 1 && text) return random_text(pick(0, 512));
    std::string s = valid;
    const int edits = pick(1, 4);
    for (int e = 0; e < edits; ++e) edit(s, text);
    return s;
  }

  int pick(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng_); }

 private:
  std::size_t pos(const std::string& s) {
    return s.empty() ? 0 : std::uniform_int_distribution<std::size_t>(0, s.size() - 1)(rng_);
  }

  std::string random_bytes(int n) {
    std::string s(static_cast<std::size_t>(n), '\0');
    for (auto& c : s) c = static_cast<char>(pick(0, 255));
    return s;
  }

  std::string random_text(int n) {
    static const std::string alphabet = "abcdefghijklmnopqrstuvwxyz0123456789 .,=-+e[]{}\"'#\n\t_";
    std::string s(static_cast<std::size_t>(n), ' ');
    for (auto& c : s)
      c = alphabet[static_cast<std::size_t>(pick(0, static_cast<int>(alphabet.size()) - 1))];
    return s;
  }

  std::string interesting_token() {
    static const std::vector<std::string> tokens = {"nan",
                                                    "NaN",
                                                    "inf",
                                                    "-inf",
                                                    "1e400",
                                                    "-1e400",
                                                    "-1",
                                                    "0",
                                                    "-0",
                                                    "1e-320",
                                                    "4294967295",
                                                    "18446744073709551616",
                                                    "9223372036854775807",
                                                    "-9223372036854775808",
                                                    "0x7fffffff",
                                                    "",
                                                    " ",
                                                    ",",
                                                    ",,",
                                                    "\"",
                                                    "[",
                                                    "]",
                                                    "=",
                                                    "\n",
                                                    "\r\n",
                                                    "\t",
                                                    "\xff\xfe",
                                                    std::string(1, '\0'),
                                                    "#",
                                                    "e",
                                                    "1e",
                                                    "--1",
                                                    "1..2",
                                                    "true",
                                                    "solid",
                                                    "facet",
                                                    "endsolid",
                                                    "vertex",
                                                    "endloop",
                                                    "endfacet",
                                                    "outer loop"};
    return tokens[static_cast<std::size_t>(pick(0, static_cast<int>(tokens.size()) - 1))];
  }

  /// Replace the number or word at a random place by an interesting token.
  void replace_token(std::string& s) {
    if (s.empty()) return;
    std::size_t a = pos(s);
    auto is_tok = [](char c) {
      return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '+';
    };
    while (a > 0 && is_tok(s[a - 1])) --a;
    std::size_t b = a;
    while (b < s.size() && is_tok(s[b])) ++b;
    s.replace(a, b - a, interesting_token());
  }

  void swap_lines(std::string& s) {
    std::vector<std::string> lines;
    std::size_t start = 0;
    for (std::size_t i = 0; i <= s.size(); ++i)
      if (i == s.size() || s[i] == '\n') lines.push_back(s.substr(start, i - start)), start = i + 1;
    if (lines.size() < 2) return;
    const auto i = static_cast<std::size_t>(pick(0, static_cast<int>(lines.size()) - 1));
    const auto j = static_cast<std::size_t>(pick(0, static_cast<int>(lines.size()) - 1));
    if (pick(0, 1) == 0) {
      std::swap(lines[i], lines[j]);
    } else {
      lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(i), lines[j]);  // a repeated line
    }
    s.clear();
    for (std::size_t k = 0; k < lines.size(); ++k)
      s += lines[k] + (k + 1 < lines.size() ? "\n" : "");
  }

  void edit(std::string& s, bool text) {
    switch (pick(0, text ? 9 : 7)) {
      case 0:  // flip a bit
        if (!s.empty()) s[pos(s)] ^= static_cast<char>(1 << pick(0, 7));
        break;
      case 1:  // replace a byte
        if (!s.empty()) s[pos(s)] = static_cast<char>(pick(0, 255));
        break;
      case 2:  // insert random bytes
        s.insert(pos(s), random_bytes(pick(1, 16)));
        break;
      case 3: {  // delete a range
        if (s.empty()) break;
        const std::size_t a = pos(s);
        s.erase(a, static_cast<std::size_t>(pick(1, 64)));
        break;
      }
      case 4: {  // duplicate a range
        if (s.empty()) break;
        const std::size_t a = pos(s);
        s.insert(pos(s), s.substr(a, static_cast<std::size_t>(pick(1, 256))));
        break;
      }
      case 5:  // truncate
        s.resize(pos(s));
        break;
      case 6: {  // overwrite 1, 2, 4 or 8 bytes with an extreme integer (binary sizes and counts)
        if (s.size() < 8) break;
        const std::size_t a = std::min(pos(s), s.size() - 8);
        const std::uint64_t values[] = {0,
                                        1,
                                        0xff,
                                        0xffff,
                                        0x7fffffff,
                                        0xffffffff,
                                        0x7fffffffffffffffULL,
                                        ~0ULL,
                                        0x7ff8000000000000ULL /* nan */,
                                        0x7ff0000000000000ULL /* inf */};
        const std::uint64_t v = values[pick(0, 9)];
        const int width = 1 << pick(0, 3);
        for (int k = 0; k < width; ++k)
          s[a + static_cast<std::size_t>(k)] = static_cast<char>((v >> (8 * k)) & 0xff);
        break;
      }
      case 7:  // insert an interesting token
        s.insert(pos(s), interesting_token());
        break;
      case 8:
        replace_token(s);
        break;
      case 9:
        swap_lines(s);
        break;
    }
  }

  std::mt19937_64 rng_;
};

struct FuzzCounts {
  int inputs = 0;
  int refused = 0;   // InputError: the CLI exits 2 with its message
  int accepted = 0;  // read, and the reader's result passed the test's validity check
};

/// Feed `inputs` mutants of `valid` to `attempt(bytes)`. attempt reads them (typically through a
/// file) and returns normally when the input was accepted and the result is valid; it throws
/// InputError to refuse. Any other exception is a test failure (the CLI would not exit 2), and so
/// is an empty message. A failing input is kept as <temp>/auger_fuzz_<name>_<index> to replay.
template <class Attempt>
FuzzCounts run_fuzz(const std::string& name, const std::string& valid, bool text, int inputs,
                    std::uint64_t seed, Attempt attempt) {
  Mutator m(seed);
  FuzzCounts c;
  for (int i = 0; i < inputs; ++i) {
    const std::string bytes = i == 0 ? valid : m.mutate(valid, text);
    ++c.inputs;
    std::string failure;
    try {
      attempt(bytes);
      ++c.accepted;
    } catch (const InputError& e) {
      ++c.refused;
      if (std::string(e.what()).empty()) failure = "InputError with an empty message";
    } catch (const std::exception& e) {
      failure = std::string("not an InputError: ") + e.what();
    }
    if (!failure.empty()) {
      const auto keep =
          std::filesystem::temp_directory_path() / ("auger_fuzz_" + name + "_" + std::to_string(i));
      std::ofstream(keep, std::ios::binary) << bytes;
      ADD_FAILURE() << name << " input " << i << " (seed " << seed << ", kept as " << keep.string()
                    << "): " << failure;
    }
  }
  std::cout << name << ": " << c.inputs << " inputs, " << c.refused << " refused (InputError), "
            << c.accepted << " accepted\n";
  ::testing::Test::RecordProperty(name + "_inputs", c.inputs);
  ::testing::Test::RecordProperty(name + "_refused", c.refused);
  return c;
}

/// A fresh folder for the inputs of one driver: <temp>/auger_fuzz_<name>_<pid>.
inline std::filesystem::path fuzz_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() /
                 ("auger_fuzz_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

/// Write `bytes` to `path` (binary).
inline void write_bytes(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

/// The bytes of a file.
inline std::string read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace auger::fuzz
