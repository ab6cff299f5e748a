#pragma once
// Fuzz driver of the measured-data folder reader (gap/measured.hpp), shared by
// test_measured_fuzz.cpp (quick) and slow_measured_fuzz.cpp: one file of a valid folder
// (conditions.csv, a case's series, or scalars.csv) is mutated per input, the others stay valid.
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "gap/measured.hpp"
#include "tests/fuzz/mutation.hpp"

namespace auger::fuzz {

/// Accepted data must be usable: cases with finite conditions and series of equal lengths.
inline void check_measured(const gap::MeasuredData& d) {
  if (d.cases.empty()) throw std::logic_error("accepted a folder without cases");
  for (const auto& c : d.cases) {
    if (!std::isfinite(c.conditions.speed_rpm) || !std::isfinite(c.conditions.feed_m_s))
      throw std::logic_error("accepted non-finite conditions");
    if (c.signals) {
      const std::size_t n = c.signals->t_s.size();
      if (n == 0 || c.signals->depth_m.size() != n)
        throw std::logic_error("accepted a series without t_s/depth_m");
      for (const auto* v : {&c.signals->t_s, &c.signals->depth_m, &c.signals->torque_nm,
                            &c.signals->fx_n, &c.signals->fy_n, &c.signals->fz_n}) {
        if (!v->empty() && v->size() != n)
          throw std::logic_error("accepted columns of different lengths");
        for (double x : *v)
          if (!std::isfinite(x)) throw std::logic_error("accepted a non-finite sample");
      }
    }
  }
}

/// which: 0 conditions.csv, 1 c1.csv (a series), 2 scalars.csv (a scalars folder).
inline FuzzCounts fuzz_measured(int which, int inputs, std::uint64_t seed) {
  const auto dir = fuzz_dir("measured_" + std::to_string(which));
  const std::string conditions =
      "case,speed_rpm,feed_m_s,moisture_pct\nc1,200,0.05,16\nc2,300,0.03,18\n";
  const std::string c1 =
      "t_s,depth_m,torque_nm,fx_n,fy_n,fz_n\n0,-0.01,1,0.1,0,5\n0.1,0,2,0.2,10,6\n"
      "0.2,0.01,3,0.3,20,7\n0.3,0.02,4,0.4,30,8\n";
  const std::string c2 = "t_s,depth_m,torque_nm\n0,-0.01,1\n0.1,0,2\n0.2,0.01,2.5\n";
  const std::string scalars =
      "case,speed_rpm,feed_m_s,max_torque_nm,mean_fy_n\nA,100,0.05,30.9,12\nB,400,0.05,94.5,20\n";
  std::string valid, target;
  if (which == 2) {
    valid = scalars;
    target = "scalars.csv";
  } else {
    write_bytes(dir / "conditions.csv", conditions);
    write_bytes(dir / "c1.csv", c1);
    write_bytes(dir / "c2.csv", c2);
    valid = which == 0 ? conditions : c1;
    target = which == 0 ? "conditions.csv" : "c1.csv";
  }
  const char* names[] = {"measured_conditions", "measured_series", "measured_scalars"};
  return run_fuzz(names[which], valid, true, inputs, seed, [&](const std::string& bytes) {
    write_bytes(dir / target, bytes);
    check_measured(gap::read_measured(dir));
  });
}

}  // namespace auger::fuzz
