#pragma once
// Test support: the seed paper's tables as datasets. A small CSV reader of its own so the
// statistics tests do not depend on io/ (the CLI uses io::read_csv).
#include <string>
#include <vector>

#include "calibrate/regression.hpp"

namespace auger::calibrate::testing {

struct Table {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  std::vector<double> column(const std::string& name) const;
};

/// Read data/seed-paper/<file> of the project (numeric cells only; "<0.0001" → 0.0001).
Table seed_table(const std::string& file);
/// A dataset from named factor columns and a response column of a seed-paper table.
Dataset seed_dataset(const std::string& file, const std::vector<std::string>& factors,
                     const std::string& response);

}  // namespace auger::calibrate::testing
