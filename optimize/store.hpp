#pragma once
// The evaluation store of a study: every finished evaluation, cached by design vector and kept
// on disk so that a killed study resumes without redoing work.
//
// Format: one JSON file (`evaluations.json` in the study's output folder), rewritten atomically
// (temporary file + fsync + rename, core/files.hpp) after every evaluation, so it always holds
// every evaluation finished so far and never a half-written one. JSON rather than HDF5 because
// the store is read back on resume and rewritten per row (a few hundred rows of a few numbers),
// and io/hdf5.hpp writes its file under a temporary name until close().
//
// Cache key: each variable's value in steps of 1e-9 of its range (exact match after rounding in
// scaled space), so a point proposed again by a resumed study (same seed, same evaluations, so
// the same proposals) finds its stored result.
#include <cstddef>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "optimize/design.hpp"

namespace auger::optimize {

class EvaluationStore {
 public:
  /// `path` empty: kept in memory only. An existing file is loaded (resume); InputError when it
  /// is not a store or was written for other design variables or constraints.
  EvaluationStore(std::filesystem::path path, DesignSpace space,
                  std::vector<ConstraintSpec> constraints);

  /// The stored evaluation at x (full physical vector), if any.
  std::optional<Evaluation> find(const Eigen::VectorXd& x) const;
  /// Add (or replace) and write the file. Thread-safe.
  void add(const Evaluation& e);
  std::size_t size() const;
  /// Evaluations loaded from the file when the store was opened.
  std::size_t resumed() const { return resumed_; }
  std::vector<Evaluation> all() const;
  std::string key(const Eigen::VectorXd& x) const;
  const std::filesystem::path& path() const { return path_; }

 private:
  void write_locked() const;
  std::filesystem::path path_;
  DesignSpace space_;
  std::vector<ConstraintSpec> constraints_;
  mutable std::mutex mutex_;
  std::vector<Evaluation> rows_;
  std::unordered_map<std::string, std::size_t> index_;
  std::size_t resumed_ = 0;
};

}  // namespace auger::optimize
