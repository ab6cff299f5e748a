#pragma once
// CSV tables with a header row: the seed paper's tables, measured data, DoE designs, beds.
#include <filesystem>
#include <string>
#include <vector>

namespace auger::io {

struct CsvTable {
  std::filesystem::path source;
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;  // raw cells
  std::vector<std::size_t> lines;              // file line of each row (1-based), for messages;
                                               // empty for tables built in code

  /// Index of `name`; InputError "<file>: no column 'name' (columns: ...)" if missing.
  std::size_t column(const std::string& name) const;
  bool has_column(const std::string& name) const;
  /// A numeric column; InputError "<file>:<line>: column 'x' = 'abc': expected a number".
  std::vector<double> numbers(const std::string& name) const;
  std::vector<std::string> strings(const std::string& name) const;
};

/// Read; comment lines (first non-blank character '#') and blank lines skipped; cells trimmed;
/// double-quoted cells may hold commas and "" for a quote (not line breaks).
/// InputError naming the file for unreadable files, ragged rows, an empty table.
CsvTable read_csv(const std::filesystem::path& path);
/// Write atomically; numbers with 17 significant digits where `cells` hold doubles.
void write_csv(const std::filesystem::path& path, const std::vector<std::string>& columns,
               const std::vector<std::vector<double>>& rows);
void write_csv(const std::filesystem::path& path, const CsvTable& table);

}  // namespace auger::io
