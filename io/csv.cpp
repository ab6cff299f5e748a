// CSV tables: a header row, then rows of the same width. Comment lines (#) and blank lines are
// skipped, cells are trimmed, double-quoted cells follow RFC 4180 except that they may not span
// lines. Numbers are parsed locale-independently (std::from_chars).
#include "io/csv.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <set>
#include <string_view>

#include "core/error.hpp"
#include "core/files.hpp"

namespace auger::io {
namespace fs = std::filesystem;

namespace {

constexpr std::string_view kWhitespace = " \t\r\n\f\v";
constexpr std::string_view kUtf8ByteOrderMark = "\xEF\xBB\xBF";

std::string_view trimmed(std::string_view s) {
  const auto first = s.find_first_not_of(kWhitespace);
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(kWhitespace);
  return s.substr(first, last - first + 1);
}

std::string name_of(const CsvTable& table) {
  return table.source.empty() ? std::string("<table>") : table.source.string();
}

/// "<file>:<line>" of data row `row` (or "<file>: row N" for tables built in code).
std::string where(const CsvTable& table, std::size_t row) {
  if (row < table.lines.size()) return fmt::format("{}:{}", name_of(table), table.lines[row]);
  return fmt::format("{}: row {}", name_of(table), row + 1);
}

/// Split one line into trimmed cells; quoted cells keep their inner spaces.
std::vector<std::string> split_cells(std::string_view line, const fs::path& file,
                                     std::size_t line_no) {
  std::vector<std::string> cells;
  std::size_t pos = 0;
  while (true) {
    // Skip leading blanks of the cell.
    while (pos < line.size() && (line[pos] == ' ' || line[pos] == '\t')) ++pos;
    std::string cell;
    if (pos < line.size() && line[pos] == '"') {
      ++pos;
      bool closed = false;
      while (pos < line.size()) {
        if (line[pos] == '"') {
          if (pos + 1 < line.size() && line[pos + 1] == '"') {
            cell += '"';
            pos += 2;
          } else {
            ++pos;
            closed = true;
            break;
          }
        } else {
          cell += line[pos++];
        }
      }
      if (!closed) {
        throw InputError(
            fmt::format("{}:{}: unterminated quoted cell: expected a closing '\"' on the same line",
                        file.string(), line_no));
      }
      while (pos < line.size() && (line[pos] == ' ' || line[pos] == '\t' || line[pos] == '\r'))
        ++pos;
      if (pos < line.size() && line[pos] != ',') {
        throw InputError(
            fmt::format("{}:{}: text after a closing quote: expected ',' or the end of the line",
                        file.string(), line_no));
      }
    } else {
      const auto comma = line.find(',', pos);
      const auto end = comma == std::string_view::npos ? line.size() : comma;
      cell = std::string(trimmed(line.substr(pos, end - pos)));
      pos = end;
    }
    cells.push_back(std::move(cell));
    if (pos >= line.size()) break;
    ++pos;  // the comma
  }
  return cells;
}

bool parse_number(std::string_view text, double& value) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);  // from_chars refuses '+'
  if (text.empty()) return false;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  return ec == std::errc() && end == text.data() + text.size();
}

bool needs_quotes(const std::string& cell) {
  if (cell.empty()) return false;
  if (cell.find_first_of(",\"") != std::string::npos) return true;
  if (cell.front() == '#') return true;  // would read as a comment line at the start of a row
  return kWhitespace.find(cell.front()) != std::string_view::npos ||
         kWhitespace.find(cell.back()) != std::string_view::npos;
}

std::string csv_cell(const fs::path& path, const std::string& cell, bool only_cell) {
  if (cell.find_first_of("\r\n") != std::string::npos) {
    throw RunError(fmt::format("{}: cell '{}' holds a line break, which CSV rows here cannot hold",
                               path.string(), cell));
  }
  // An empty single cell would be a blank line, which the reader skips.
  if (needs_quotes(cell) || (only_cell && cell.empty())) {
    std::string quoted = "\"";
    for (char c : cell) {
      if (c == '"') quoted += '"';
      quoted += c;
    }
    return quoted + "\"";
  }
  return cell;
}

std::string csv_line(const fs::path& path, const std::vector<std::string>& cells) {
  std::string line;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (i > 0) line += ',';
    line += csv_cell(path, cells[i], cells.size() == 1);
  }
  return line + "\n";
}

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) out += (i ? ", " : "") + names[i];
  return out;
}

}  // namespace

std::size_t CsvTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (columns[i] == name) return i;
  }
  throw InputError(
      fmt::format("{}: no column '{}' (columns: {})", name_of(*this), name, joined(columns)));
}

bool CsvTable::has_column(const std::string& name) const {
  for (const auto& c : columns) {
    if (c == name) return true;
  }
  return false;
}

std::vector<double> CsvTable::numbers(const std::string& name) const {
  const std::size_t c = column(name);
  std::vector<double> values;
  values.reserve(rows.size());
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const std::string& cell = rows[r].at(c);
    double v = 0.0;
    if (!parse_number(cell, v)) {
      throw InputError(
          fmt::format("{}: column '{}' = '{}': expected a number", where(*this, r), name, cell));
    }
    if (!std::isfinite(v)) {
      throw InputError(fmt::format("{}: column '{}' = '{}': expected a finite number",
                                   where(*this, r), name, cell));
    }
    values.push_back(v);
  }
  return values;
}

std::vector<std::string> CsvTable::strings(const std::string& name) const {
  const std::size_t c = column(name);
  std::vector<std::string> values;
  values.reserve(rows.size());
  for (const auto& row : rows) values.push_back(row.at(c));
  return values;
}

CsvTable read_csv(const fs::path& path) {
  const std::string text = auger::read_file(path);  // InputError when unreadable
  std::string_view rest(text);
  if (rest.substr(0, kUtf8ByteOrderMark.size()) == kUtf8ByteOrderMark) {
    rest.remove_prefix(kUtf8ByteOrderMark.size());  // spreadsheet exports start with one
  }
  CsvTable table;
  table.source = path;
  bool have_header = false;
  std::size_t line_no = 0;
  while (!rest.empty()) {
    const auto eol = rest.find('\n');
    std::string_view line = rest.substr(0, eol);
    rest = eol == std::string_view::npos ? std::string_view{} : rest.substr(eol + 1);
    ++line_no;
    const std::string_view content = trimmed(line);
    if (content.empty() || content.front() == '#') continue;
    std::vector<std::string> cells = split_cells(line, path, line_no);
    if (!have_header) {
      std::set<std::string> seen;
      for (std::size_t i = 0; i < cells.size(); ++i) {
        if (cells[i].empty()) {
          throw InputError(fmt::format("{}:{}: header column {} is empty: expected a column name",
                                       path.string(), line_no, i + 1));
        }
        if (!seen.insert(cells[i]).second) {
          throw InputError(
              fmt::format("{}:{}: column '{}' appears twice in the header: expected unique names",
                          path.string(), line_no, cells[i]));
        }
      }
      table.columns = std::move(cells);
      have_header = true;
      continue;
    }
    if (cells.size() != table.columns.size()) {
      throw InputError(fmt::format("{}:{}: {} cells: expected {} like the header ({})",
                                   path.string(), line_no, cells.size(), table.columns.size(),
                                   joined(table.columns)));
    }
    table.rows.push_back(std::move(cells));
    table.lines.push_back(line_no);
  }
  if (!have_header) {
    throw InputError(
        fmt::format("{}: empty table: expected a header row and data rows", path.string()));
  }
  if (table.rows.empty()) {
    throw InputError(fmt::format("{}: empty table: expected data rows after the header ({})",
                                 path.string(), joined(table.columns)));
  }
  return table;
}

void write_csv(const fs::path& path, const std::vector<std::string>& columns,
               const std::vector<std::vector<double>>& rows) {
  std::string text = csv_line(path, columns);
  for (std::size_t r = 0; r < rows.size(); ++r) {
    if (rows[r].size() != columns.size()) {
      throw RunError(fmt::format("{}: row {} has {} values, expected {} ({})", path.string(), r + 1,
                                 rows[r].size(), columns.size(), joined(columns)));
    }
    for (std::size_t c = 0; c < rows[r].size(); ++c) {
      if (c > 0) text += ',';
      // 17 significant digits: every double reads back bit for bit.
      text += fmt::format("{:.17g}", rows[r][c]);
    }
    text += '\n';
  }
  write_file_atomic(path, text);
}

void write_csv(const fs::path& path, const CsvTable& table) {
  std::string text = csv_line(path, table.columns);
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    if (table.rows[r].size() != table.columns.size()) {
      throw RunError(fmt::format("{}: row {} has {} cells, expected {} ({})", path.string(), r + 1,
                                 table.rows[r].size(), table.columns.size(),
                                 joined(table.columns)));
    }
    text += csv_line(path, table.rows[r]);
  }
  write_file_atomic(path, text);
}

}  // namespace auger::io
