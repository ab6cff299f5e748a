#include "core/progress.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>

namespace auger {
namespace {
std::atomic<bool> g_quiet{false};
}

void Progress::set_global_quiet(bool quiet) { g_quiet = quiet; }

std::string format_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  if (s < 60) return fmt::format("{:.0f} s", s);
  if (s < 3600)
    return fmt::format("{} min {:02.0f} s", static_cast<int>(s / 60), std::fmod(s, 60.0));
  return fmt::format("{} h {:02d} min", static_cast<int>(s / 3600),
                     static_cast<int>(std::fmod(s, 3600.0) / 60));
}

Progress::Progress(std::string what, double total, bool quiet)
    : what_(std::move(what)),
      total_(total),
      quiet_(quiet || g_quiet),
      tty_(::isatty(2) != 0),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

Progress::~Progress() { finish(); }

void Progress::update(double done, const std::string& note) {
  if (quiet_ || finished_) return;
  const auto now = std::chrono::steady_clock::now();
  const double since_last = std::chrono::duration<double>(now - last_).count();
  if (since_last < (tty_ ? 0.5 : 10.0)) return;
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double frac = total_ > 0 ? std::clamp(done / total_, 0.0, 1.0) : 0.0;
  const double left = frac > 0 ? elapsed * (1 - frac) / frac : NAN;
  const std::string line =
      fmt::format("{}: {:5.1f} %  elapsed {}  left ~{}{}{}", what_, 100 * frac,
                  format_duration(elapsed), format_duration(left), note.empty() ? "" : "  ", note);
  if (tty_) {
    std::fprintf(stderr, "\r%-100s", line.c_str());
  } else {
    std::fprintf(stderr, "%s\n", line.c_str());
  }
  std::fflush(stderr);
}

void Progress::finish() {
  if (finished_) return;
  finished_ = true;
  if (quiet_) return;
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  if (tty_) std::fprintf(stderr, "\r%-100s\r", "");
  if (elapsed > 2.0)
    std::fprintf(stderr, "%s: done in %s\n", what_.c_str(), format_duration(elapsed).c_str());
}

}  // namespace auger
