#pragma once
// [coupling] settings (examples/default.toml documents each).
#include "core/config.hpp"
#include "coupling/load_window.hpp"

namespace auger::coupling {

struct CouplingSettings {
  LoadWindow load_window = LoadWindow::kPeakTorque;
  double window_start_s = 0;  // window [start, end] in run time; end = 0: to the last sample
  double window_end_s = 0;
  double wear_allowance_m = 0.001;
  double holes_per_run = 1.0;
  /// The window's end as select_window takes it (+infinity for "to the last sample").
  double window_end_or_inf() const;
};

CouplingSettings read_coupling(const Config& cfg);

}  // namespace auger::coupling
