// CSV: the seed paper's tables parse; comments, blanks, trimming, quotes; every error names the
// file and line; written files read back bit for bit and appear atomically.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <numeric>

#include "core/error.hpp"
#include "io/csv.hpp"
#include "support_io.hpp"

namespace fs = std::filesystem;
using auger::InputError;
using auger::RunError;
using auger::io::CsvTable;
using auger::io::read_csv;
using auger::io::write_csv;
using auger::io::testing::file_names;
using auger::io::testing::message_of;

namespace {
const fs::path kSeedPaper = fs::path(AUGER_DATA_DIR) / "seed-paper";

class Csv : public auger::io::testing::ScratchDir {
 protected:
  fs::path write(const std::string& name, const std::string& text) {
    const fs::path p = dir / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
};
}  // namespace

TEST(CsvSeedPaper, BoxBehnkenTable7) {
  const CsvTable t = read_csv(kSeedPaper / "table07_box_behnken.csv");
  EXPECT_EQ(t.columns, (std::vector<std::string>{"run", "G", "A", "E", "repose_angle_deg"}));
  ASSERT_EQ(t.rows.size(), 17u);
  const auto g = t.numbers("G"), a = t.numbers("A"), e = t.numbers("E"),
             angle = t.numbers("repose_angle_deg");
  // Box–Behnken in 3 factors: 12 edge midpoints and 5 centre points (G, A, E) = (5.85, 0.5, 0.6).
  int centre = 0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (g[i] == 5.85 && a[i] == 0.5 && e[i] == 0.6) ++centre;
  }
  EXPECT_EQ(centre, 5);
  EXPECT_DOUBLE_EQ(g[1], 8.2);
  EXPECT_DOUBLE_EQ(angle[7], 37.24);
  EXPECT_NEAR(std::accumulate(angle.begin(), angle.end(), 0.0), 606.90, 1e-9);
  EXPECT_EQ(t.lines.front(), 2u);
  EXPECT_EQ(t.lines.back(), 18u);
}

TEST(CsvSeedPaper, TorqueRunsTable11) {
  const CsvTable t = read_csv(kSeedPaper / "table11_torque_runs.csv");
  ASSERT_EQ(t.rows.size(), 17u);
  const auto n = t.numbers("speed_rpm"), v = t.numbers("feed_m_s"), m = t.numbers("max_torque_nm");
  EXPECT_NEAR(std::accumulate(m.begin(), m.end(), 0.0), 904.6, 1e-9);
  EXPECT_DOUBLE_EQ(*std::max_element(m.begin(), m.end()), 102.6);  // run 4: 400 rpm, 0.07 m/s
  EXPECT_DOUBLE_EQ(n[3], 400.0);
  EXPECT_DOUBLE_EQ(v[3], 0.07);
  for (double s : n) EXPECT_TRUE(s == 100 || s == 200 || s == 300 || s == 400) << s;
  EXPECT_EQ(t.strings("run").front(), "1");
}

TEST(CsvSeedPaper, AnovaTable12KeepsPValueStrings) {
  const CsvTable t = read_csv(kSeedPaper / "table12_anova_published.csv");
  ASSERT_EQ(t.rows.size(), 6u);
  EXPECT_EQ(t.strings("p_value")[0], "<0.0001");
  EXPECT_EQ(t.strings("source")[4], "Pure Error");  // a cell with an inner space
  EXPECT_DOUBLE_EQ(t.numbers("sum_of_squares")[5], 7415.04);
  const std::string m = message_of<InputError>([&] { t.numbers("p_value"); });
  EXPECT_NE(
      m.find("table12_anova_published.csv:2: column 'p_value' = '<0.0001': expected a number"),
      std::string::npos)
      << m;
  // Empty cells (Pure Error has no F) are not numbers either, and the line says where.
  const std::string f = message_of<InputError>([&] { t.numbers("f_value"); });
  EXPECT_NE(f.find("table12_anova_published.csv:6: column 'f_value' = '': expected a number"),
            std::string::npos)
      << f;
}

TEST(CsvSeedPaper, EverySharedTableParses) {
  int tables = 0;
  for (const auto& entry : fs::directory_iterator(kSeedPaper)) {
    if (entry.path().extension() != ".csv") continue;
    const CsvTable t = read_csv(entry.path());
    EXPECT_GE(t.columns.size(), 2u) << entry.path();
    EXPECT_FALSE(t.rows.empty()) << entry.path();
    for (const auto& row : t.rows) EXPECT_EQ(row.size(), t.columns.size()) << entry.path();
    ++tables;
  }
  EXPECT_GE(tables, 11);
}

TEST_F(Csv, CommentsBlanksTrimmingQuotesCrlfAndBom) {
  const fs::path p = write("t.csv",
                           "\xEF\xBB\xBF# measured on 2024-05-01\r\n"
                           "\r\n"
                           "  case , speed_rpm,note\r\n"
                           "   # a comment after blanks\r\n"
                           "a1 ,  +200 , \"with, comma\"\r\n"
                           "\n"
                           "a2,1.5e2,\"say \"\"hi\"\"\"  \n"
                           "a3,-.5,\"  kept  \"\n"
                           "a4,7,\n");
  const CsvTable t = read_csv(p);
  EXPECT_EQ(t.columns, (std::vector<std::string>{"case", "speed_rpm", "note"}));
  ASSERT_EQ(t.rows.size(), 4u);
  EXPECT_EQ(t.strings("case"), (std::vector<std::string>{"a1", "a2", "a3", "a4"}));
  EXPECT_EQ(t.numbers("speed_rpm"), (std::vector<double>{200.0, 150.0, -0.5, 7.0}));
  EXPECT_EQ(t.strings("note"),
            (std::vector<std::string>{"with, comma", "say \"hi\"", "  kept  ", ""}));
  EXPECT_EQ(t.lines, (std::vector<std::size_t>{5, 7, 8, 9}));
  EXPECT_TRUE(t.has_column("note"));
  EXPECT_FALSE(t.has_column("Note"));
  EXPECT_EQ(t.column("note"), 2u);
}

TEST_F(Csv, RaggedRowNamesFileAndLine) {
  const fs::path p = write("ragged.csv", "a,b,c\n1,2,3\n# note\n4,5\n");
  const std::string m = message_of<InputError>([&] { read_csv(p); });
  EXPECT_NE(m.find(p.string() + ":4: 2 cells: expected 3"), std::string::npos) << m;
}

TEST_F(Csv, NotANumberNamesFileLineColumnAndValue) {
  const fs::path p = write("bad.csv", "x,y\n1,2\n3,abc\n");
  const CsvTable t = read_csv(p);
  const std::string m = message_of<InputError>([&] { t.numbers("y"); });
  EXPECT_EQ(m, p.string() + ":3: column 'y' = 'abc': expected a number");
  EXPECT_EQ(t.numbers("x"), (std::vector<double>{1.0, 3.0}));
  // Trailing junk, a lone sign and infinities are refused too.
  for (const char* cell : {"1.5kg", "+", "1e", "inf", "nan", "0x10"}) {
    const fs::path q = write("cell.csv", std::string("v\n") + cell + "\n");
    EXPECT_NE(message_of<InputError>([&] { read_csv(q).numbers("v"); }).find("expected a"),
              std::string::npos)
        << cell;
  }
}

TEST_F(Csv, MissingColumnListsTheColumns) {
  const fs::path p = write("t.csv", "speed_rpm,feed_m_s\n100,0.05\n");
  const CsvTable t = read_csv(p);
  EXPECT_EQ(message_of<InputError>([&] { t.numbers("torque_nm"); }),
            p.string() + ": no column 'torque_nm' (columns: speed_rpm, feed_m_s)");
}

TEST_F(Csv, EmptyMissingAndMalformedFilesAreRefused) {
  const fs::path empty = write("empty.csv", "# only a comment\n\n");
  EXPECT_NE(message_of<InputError>([&] { read_csv(empty); }).find(empty.string() + ": empty table"),
            std::string::npos);
  const fs::path header_only = write("header.csv", "a,b\n");
  EXPECT_NE(message_of<InputError>([&] { read_csv(header_only); }).find("expected data rows"),
            std::string::npos);
  const fs::path missing = dir / "missing.csv";
  EXPECT_NE(message_of<InputError>([&] { read_csv(missing); }).find(missing.string()),
            std::string::npos);
  const fs::path dup = write("dup.csv", "a,b,a\n1,2,3\n");
  EXPECT_NE(message_of<InputError>([&] { read_csv(dup); }).find(":1: column 'a' appears twice"),
            std::string::npos);
  const fs::path blank = write("blank.csv", "a,,c\n1,2,3\n");
  EXPECT_NE(message_of<InputError>([&] { read_csv(blank); }).find(":1: header column 2 is empty"),
            std::string::npos);
  const fs::path open_quote = write("quote.csv", "a,b\n1,\"open\n");
  EXPECT_NE(
      message_of<InputError>([&] { read_csv(open_quote); }).find(":2: unterminated quoted cell"),
      std::string::npos);
  const fs::path after_quote = write("after.csv", "a,b\n1,\"x\"y\n");
  EXPECT_NE(
      message_of<InputError>([&] { read_csv(after_quote); }).find(":2: text after a closing quote"),
      std::string::npos);
}

TEST_F(Csv, NumbersRoundTripBitForBit) {
  const std::vector<std::string> cols{"a", "b", "c"};
  const std::vector<std::vector<double>> rows{
      {0.1, 1.0 / 3.0, -2.5e-300},
      {std::numeric_limits<double>::max(), std::numeric_limits<double>::denorm_min(),
       6.02214076e23},
      {-0.0, 42.0, std::nextafter(1.0, 2.0)}};
  const fs::path p = dir / "sub" / "design.csv";  // the folder is created
  write_csv(p, cols, rows);
  const CsvTable t = read_csv(p);
  EXPECT_EQ(t.columns, cols);
  ASSERT_EQ(t.rows.size(), rows.size());
  for (std::size_t c = 0; c < cols.size(); ++c) {
    const auto v = t.numbers(cols[c]);
    for (std::size_t r = 0; r < rows.size(); ++r) {
      EXPECT_EQ(v[r], rows[r][c]) << r << "," << c;
      EXPECT_EQ(std::signbit(v[r]), std::signbit(rows[r][c]));
    }
  }
  EXPECT_EQ(file_names(dir / "sub"),
            (std::vector<std::string>{"design.csv"}));  // no temporary left
}

TEST_F(Csv, StringTableRoundTripsCellsThatNeedQuotes) {
  CsvTable table;
  table.columns = {"name", "#note", "value"};
  table.rows = {{"plain", "a,b", "1"}, {" padded ", "say \"x\"", ""}, {"#not a comment", "", "3"}};
  const fs::path p = dir / "strings.csv";
  write_csv(p, table);
  const CsvTable back = read_csv(p);
  EXPECT_EQ(back.columns, table.columns);
  EXPECT_EQ(back.rows, table.rows);

  CsvTable single;
  single.columns = {"only"};
  single.rows = {{"x"}, {""}, {"y"}};  // the empty cell must not become a skipped blank line
  write_csv(dir / "single.csv", single);
  EXPECT_EQ(read_csv(dir / "single.csv").rows, single.rows);
}

TEST_F(Csv, FailedWriteLeavesNoFile) {
  const fs::path p = dir / "ragged.csv";
  const std::string m = message_of<RunError>([&] {
    write_csv(p, {"a", "b"}, {{1.0, 2.0}, {3.0}});
  });
  EXPECT_NE(m.find("row 2 has 1 values, expected 2"), std::string::npos) << m;
  CsvTable broken;
  broken.columns = {"a"};
  broken.rows = {{"line\nbreak"}};
  EXPECT_THROW(write_csv(p, broken), RunError);
  EXPECT_TRUE(file_names(dir).empty());
}

TEST_F(Csv, RewriteReplacesTheOldFileWhole) {
  const fs::path p = dir / "t.csv";
  write_csv(p, {"x"}, {{1}, {2}, {3}});
  write_csv(p, {"y"}, {{4}});
  const CsvTable t = read_csv(p);
  EXPECT_EQ(t.columns, std::vector<std::string>{"y"});
  EXPECT_EQ(t.numbers("y"), std::vector<double>{4});
}
