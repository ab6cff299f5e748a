#include "support_tables.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace auger::calibrate::testing {

std::vector<double> Table::column(const std::string& name) const {
  for (std::size_t c = 0; c < columns.size(); ++c)
    if (columns[c] == name) {
      std::vector<double> v;
      for (const auto& r : rows) v.push_back(r[c]);
      return v;
    }
  throw std::runtime_error("no column " + name);
}

Table seed_table(const std::string& file) {
  const std::string path = std::string(AUGER_DATA_DIR) + "/seed-paper/" + file;
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  Table t;
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    if (line.back() == ',') cells.push_back("");
    if (header) {
      t.columns = cells;
      header = false;
      continue;
    }
    std::vector<double> row;
    for (auto& c : cells) {
      if (!c.empty() && c[0] == '<') c = c.substr(1);
      try {
        row.push_back(c.empty() ? std::nan("") : std::stod(c));
      } catch (const std::exception&) {
        row.push_back(std::nan(""));  // text cells (source names) are read by position
      }
    }
    row.resize(t.columns.size(), std::nan(""));
    t.rows.push_back(row);
  }
  return t;
}

Dataset seed_dataset(const std::string& file, const std::vector<std::string>& factors,
                     const std::string& response) {
  const Table t = seed_table(file);
  Dataset d;
  d.factor_names = factors;
  d.response = response;
  d.x.resize(static_cast<Eigen::Index>(t.rows.size()), static_cast<Eigen::Index>(factors.size()));
  d.y.resize(static_cast<Eigen::Index>(t.rows.size()));
  for (std::size_t j = 0; j < factors.size(); ++j) {
    const auto c = t.column(factors[j]);
    for (std::size_t i = 0; i < c.size(); ++i)
      d.x(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = c[i];
  }
  const auto y = t.column(response);
  for (std::size_t i = 0; i < y.size(); ++i) d.y(static_cast<Eigen::Index>(i)) = y[i];
  return d;
}

}  // namespace auger::calibrate::testing
