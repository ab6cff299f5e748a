#pragma once
// Progress of a long run with an estimate of the time left: a redrawn line on a terminal,
// plain periodic lines when stderr is not a terminal, nothing when quiet.
#include <chrono>
#include <string>

namespace auger {

class Progress {
 public:
  /// `what` names the run ("bed", "drill 200 rpm"); `total` is the work in any unit (steps).
  Progress(std::string what, double total, bool quiet = false);
  ~Progress();
  /// Report that `done` of `total` is finished; cheap to call every step.
  void update(double done, const std::string& note = "");
  void finish();
  /// Global switch for all progress output (set from --quiet / --json).
  static void set_global_quiet(bool quiet);

 private:
  std::string what_;
  double total_;
  bool quiet_, tty_, finished_ = false;
  std::chrono::steady_clock::time_point start_, last_;
};

/// "1 h 02 min", "3 min 05 s", "12 s"
std::string format_duration(double seconds);

}  // namespace auger
