#pragma once
// Fuzz driver of the HDF5 readers (io/hdf5.hpp) on a file shaped like drill_loads.h5 (the
// coupling input `auger fem --loads` reads: the run's config as an attribute, per-triangle
// arrays, the load series), shared by test_hdf5_fuzz.cpp (quick) and slow_hdf5_fuzz.cpp.
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "core/config.hpp"
#include "io/hdf5.hpp"
#include "tests/fuzz/mutation.hpp"

namespace auger::fuzz {

inline FuzzCounts fuzz_loads_h5(int inputs, std::uint64_t seed) {
  const auto file = fuzz_dir("h5") / "drill_loads.h5";
  constexpr int kTriangles = 40, kSamples = 6;
  {
    io::H5Results h(file, Config::defaults().to_toml(), 1);
    std::vector<double> centroid, area, part, wear, time, force;
    for (int t = 0; t < kTriangles; ++t) {
      centroid.insert(centroid.end(), {0.01 * t, 0.002 * t, -0.001 * t});
      area.push_back(1e-5 * (1 + t % 3));
      part.push_back(t % 2);
      wear.push_back(1e-12 * t);
    }
    for (int k = 0; k < kSamples; ++k) {
      time.push_back(0.02 * k);
      for (int t = 0; t < kTriangles; ++t) force.insert(force.end(), {0.1 * k, -0.2 * t, 0.3});
    }
    h.write_array("triangles/centroid_m", centroid, 3);
    h.write_array("triangles/area_m2", area);
    h.write_array("triangles/part", part);
    h.write_array("triangles/wear_volume_m3", wear);
    h.write_array("loads/time_s", time);
    h.write_array("loads/force_n", force, 3);
    h.close();
  }
  const std::string valid = read_bytes(file);
  return run_fuzz("drill_loads_h5", valid, false, inputs, seed, [&](const std::string& bytes) {
    write_bytes(file, bytes);
    // What the loads reader of `auger fem --loads` reads, in its order.
    (void)Config::from_string(io::read_string_attribute(file, "config_toml"), file.string());
    for (const char* name : {"triangles/centroid_m", "triangles/area_m2", "triangles/part",
                             "triangles/wear_volume_m3", "loads/time_s", "loads/force_n"}) {
      const std::vector<double> v = io::read_array(file, name);
      for (double x : v)
        if (!std::isfinite(x))
          throw std::logic_error(std::string("accepted a non-finite value in ") + name);
    }
  });
}

}  // namespace auger::fuzz
