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
  /// Create `path` (written as `<path>.part` until close()). Stores the root attributes
  /// "config_toml", "version" (core/version.hpp) and "seed" (unsigned 64-bit).
  H5Results(std::filesystem::path path, const std::string& config_toml, std::uint64_t seed);
  /// Closes without renaming if close() was not called (the run failed): nothing appears at
  /// `path`; what was written stays readable in `<path>.part` for diagnosis.
  ~H5Results();
  H5Results(const H5Results&) = delete;
  H5Results& operator=(const H5Results&) = delete;

  /// A table of time series: named columns, appended row by row (extendible datasets),
  /// e.g. group "series", columns {"t_s","torque_nm",...}.
  void define_series(const std::string& group, const std::vector<std::string>& columns);
  void append_row(const std::string& group, const std::vector<double>& row);

  /// A snapshot of particles at `time_s`: group "snapshots/<index>" (attribute "time_s") with
  /// dataset "xyz" (n x 3) and one dataset per field (n, or n x components); replaced if present.
  void write_snapshot(int index, double time_s, const PointCloud& points);
  /// Any named dataset (per-triangle loads, wear, ...): n values, or n/components x components;
  /// "a/b" creates group "a". Overwritten if present.
  void write_array(const std::string& name, const std::vector<double>& values, int components = 1);
  void set_attribute(const std::string& name, const std::string& value);
  void set_attribute(const std::string& name, double value);

  /// Write buffered series rows and flush HDF5's caches (checkpoints).
  void flush();
  /// Finish and rename into place. A second close() does nothing; other calls after close()
  /// are a RunError.
  void close();
  const std::filesystem::path& path() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Readers: InputError naming the file and the dataset or attribute when it is missing or the
/// file is not HDF5. Read back a series column (tests, restarts, `--loads <run dir>`).
std::vector<double> read_series_column(const std::filesystem::path& path, const std::string& group,
                                       const std::string& column);
std::string read_string_attribute(const std::filesystem::path& path, const std::string& name);
std::vector<double> read_array(const std::filesystem::path& path, const std::string& name);
/// Whether `name` ("a/b") exists in the file: for datasets that older files lack.
bool has_dataset(const std::filesystem::path& path, const std::string& name);
/// Column names of a series group in the order define_series gave them.
std::vector<std::string> read_series_columns(const std::filesystem::path& path,
                                             const std::string& group);
/// Numeric attribute of the root (integers such as "seed" are converted).
double read_double_attribute(const std::filesystem::path& path, const std::string& name);
std::uint64_t read_seed(const std::filesystem::path& path);

struct Snapshot {
  int index = 0;
  double time_s = 0.0;
  PointCloud points;  // fields in the order they were written
};
/// Indices of the stored snapshots, ascending.
std::vector<int> read_snapshot_indices(const std::filesystem::path& path);
Snapshot read_snapshot(const std::filesystem::path& path, int index);

}  // namespace auger::io
