#include "coupling/settings.hpp"

#include <fmt/format.h>

#include <limits>

namespace auger::coupling {

double CouplingSettings::window_end_or_inf() const {
  return window_end_s > 0 ? window_end_s : std::numeric_limits<double>::infinity();
}

CouplingSettings read_coupling(const Config& cfg) {
  constexpr double kMaxRun_s = 1e6;
  CouplingSettings s;
  s.load_window = load_window_from_string(
      cfg.choice("coupling.load_window", {"peak_torque", "mean", "envelope"}));
  s.window_start_s = cfg.number("coupling.window_start_s", 0.0, kMaxRun_s);
  s.window_end_s = cfg.number("coupling.window_end_s", 0.0, kMaxRun_s);
  if (s.window_end_s > 0 && !(s.window_end_s > s.window_start_s))
    cfg.fail("coupling.window_end_s",
             fmt::format("0 (to the last sample) or later than coupling.window_start_s = {}",
                         s.window_start_s));
  s.wear_allowance_m = cfg.number("coupling.wear_allowance_m", 1e-6, 0.1);
  s.holes_per_run = cfg.number("coupling.holes_per_run", 1e-6, 1e6);
  return s;
}

}  // namespace auger::coupling
