#pragma once
// HDF5 results file: per-step scalar time series, particle snapshots, the input config and
// version stored as attributes. Written under a temporary name and renamed on close(), so a
// killed run never leaves a half-written file; long runs call flush() at checkpoints.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "io/vtk.hpp"

namespace auger::io {

class H5Results {
 public:
  /// Create `path` (written as a temporary until close()). Stores `config_toml`, version, seed.
  H5Results(std::filesystem::path path, const std::string& config_toml, std::uint64_t seed);
  ~H5Results();  // closes without renaming if close() was not called (the run failed)
  H5Results(const H5Results&) = delete;
  H5Results& operator=(const H5Results&) = delete;

  /// A table of time series: named columns, appended row by row (extendible datasets),
  /// e.g. group "series", columns {"t_s","torque_nm",...}.
  void define_series(const std::string& group, const std::vector<std::string>& columns);
  void append_row(const std::string& group, const std::vector<double>& row);

  /// A snapshot of particles at `time_s`: group "snapshots/<index>" with datasets per field.
  void write_snapshot(int index, double time_s, const PointCloud& points);
  /// Any named 1-D dataset (per-triangle loads, wear, ...), overwritten if present.
  void write_array(const std::string& name, const std::vector<double>& values, int components = 1);
  void set_attribute(const std::string& name, const std::string& value);
  void set_attribute(const std::string& name, double value);

  void flush();
  /// Finish and rename into place.
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Read back a series column (tests, restarts, `--loads <run dir>`).
std::vector<double> read_series_column(const std::filesystem::path& path, const std::string& group,
                                       const std::string& column);
std::string read_string_attribute(const std::filesystem::path& path, const std::string& name);
std::vector<double> read_array(const std::filesystem::path& path, const std::string& name);

}  // namespace auger::io
