#pragma once
// Error classes with the exit codes of CLI.md: bad input is 2, a failure while running is 1.
#include <stdexcept>
#include <string>

namespace auger {

/// Bad input: unknown key, wrong type, value out of range, unreadable file.
/// The message is one line naming the file, the key, the value and what was expected.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// A failure while running (instability, solver divergence, I/O failure mid-run).
struct RunError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

inline constexpr int kExitOk = 0;
inline constexpr int kExitRunFailure = 1;
inline constexpr int kExitBadInput = 2;

}  // namespace auger
