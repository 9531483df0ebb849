// CSV tables: exact round trip, strict reading with row/column in every message, atomic writing.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "flexlink/error.hpp"
#include "flexlink/io/csv.hpp"
#include "support/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using flexlink::CsvTable;
using flexlink::InputError;

using flexlink::test::TempDir;

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

//! The InputError message read_csv gives for `text` ("" if it accepts it).
std::string read_error(const TempDir& tmp, const std::string& text, flexlink::CsvReadOptions options = {}) {
  const std::string path = tmp.file("in.csv");
  write_text(path, text);
  try {
    flexlink::read_csv(path, options);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::uint64_t bits(double x) {
  std::uint64_t b;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

TEST(Csv, RoundTripIsExactToTheBit) {
  TempDir tmp;
  CsvTable table;
  table.names = {"t", "special", "random"};
  const std::vector<double> special = {0.1,
                                       1.0 / 3.0,
                                       3.141592653589793,
                                       -0.0,
                                       -1e-300,
                                       std::numeric_limits<double>::denorm_min(),
                                       std::numeric_limits<double>::min(),
                                       std::numeric_limits<double>::max(),
                                       -std::numeric_limits<double>::max(),
                                       1e22,
                                       123456789012345678.0,
                                       std::nextafter(1.0, 2.0)};
  std::mt19937_64 rng(20240601);
  std::vector<double> t, random;
  for (std::size_t i = 0; i < special.size(); ++i) {
    t.push_back(static_cast<double>(i) * 1e-3);
    double x;
    do {  // arbitrary bit patterns, finite ones only
      const std::uint64_t b = rng();
      std::memcpy(&x, &b, sizeof x);
    } while (!std::isfinite(x));
    random.push_back(x);
  }
  table.columns = {t, special, random};
  const std::string path = tmp.file("round.csv");
  flexlink::write_csv(table, path);

  const CsvTable back = flexlink::read_csv(path);
  ASSERT_EQ(back.names, table.names);
  ASSERT_EQ(back.rows(), special.size());
  for (std::size_t c = 0; c < table.columns.size(); ++c) {
    for (std::size_t r = 0; r < special.size(); ++r) {
      EXPECT_EQ(bits(back.columns[c][r]), bits(table.columns[c][r]))
          << table.names[c] << " row " << r << ": " << table.columns[c][r];
    }
  }
  const std::string text = read_text(path);
  // the shortest digits that read back to the same double: 0.1, not 0.10000000000000001
  EXPECT_EQ(text.rfind("t,special,random\n0,0.1,", 0), 0u) << text.substr(0, 80);
}

TEST(Csv, ToleratesWhitespaceCrlfBomAndTrailingBlankLines) {
  TempDir tmp;
  const std::string path = tmp.file("win.csv");
  write_text(path, "\xEF\xBB\xBF t , \"tau, N m\"\r\n 0 ,\t1.5\r\n+1e-3,-2\r\n\r\n\n");
  const CsvTable table = flexlink::read_csv(path);
  EXPECT_EQ(table.names, (std::vector<std::string>{"t", "tau, N m"}));
  ASSERT_EQ(table.rows(), 2u);
  EXPECT_EQ(table.column("t"), (std::vector<double>{0.0, 1e-3}));
  EXPECT_EQ(table.column("tau, N m"), (std::vector<double>{1.5, -2.0}));
  EXPECT_EQ(table.find("tau, N m"), 1);
  EXPECT_EQ(table.find("nope"), -1);
}

TEST(Csv, HeaderOnlyIsAnEmptyTable) {
  TempDir tmp;
  const std::string path = tmp.file("empty_rows.csv");
  write_text(path, "t,tau\n");
  const CsvTable table = flexlink::read_csv(path);
  EXPECT_EQ(table.names.size(), 2u);
  EXPECT_EQ(table.rows(), 0u);
}

TEST(Csv, RaggedRowNamesTheRow) {
  TempDir tmp;
  const std::string few = read_error(tmp, "t,a,b\n0,1,2\n0.1,1\n0.2,1,2\n");
  EXPECT_NE(few.find("in.csv: row 3: expected 3 cells"), std::string::npos) << few;
  EXPECT_NE(few.find("got 2"), std::string::npos) << few;
  const std::string many = read_error(tmp, "t,a\n0,1\n0.1,1\n0.2,1,2,3\n");
  EXPECT_NE(many.find("row 4: expected 2 cells"), std::string::npos) << many;
  EXPECT_NE(many.find("got 4"), std::string::npos) << many;
  const std::string blank = read_error(tmp, "t,a\n0,1\n\n0.2,1\n");  // a blank line inside is a row
  EXPECT_NE(blank.find("row 3:"), std::string::npos) << blank;
}

TEST(Csv, BadCellNamesRowAndColumn) {
  TempDir tmp;
  const std::string message = read_error(tmp, "t,tau\n0,1\n0.1,abc\n");
  EXPECT_NE(message.find("in.csv: row 3, column 'tau': expected a number, got 'abc'"), std::string::npos)
      << message;
  for (const char* cell : {"1.5e", "0x10", "1 2", "1.0.0", "--1", "+-1", "inf", "1e999", "1;5"}) {
    const std::string m = read_error(tmp, std::string("t,x,y\n0,") + cell + ",0\n");
    EXPECT_NE(m.find("row 2, column '"), std::string::npos) << "'" << cell << "': " << m;
  }
  EXPECT_NE(read_error(tmp, "t,x\n0,nan\n").find("row 2, column 'x': missing value"), std::string::npos);
  EXPECT_NE(read_error(tmp, "t,x\n0,\n").find("row 2, column 'x': empty cell"), std::string::npos);
}

TEST(Csv, HeaderMustBeUniqueAndNonEmpty) {
  TempDir tmp;
  const std::string duplicate = read_error(tmp, "t,tau, tau\n0,1,2\n");
  EXPECT_NE(duplicate.find("row 1, column 'tau': duplicate column name (columns 2 and 3)"), std::string::npos)
      << duplicate;
  EXPECT_NE(read_error(tmp, "t,,x\n0,1,2\n").find("row 1, column 2: empty column name"), std::string::npos);
  EXPECT_NE(read_error(tmp, "").find("row 1: empty file"), std::string::npos);
  EXPECT_NE(read_error(tmp, "\n0,1\n").find("row 1: expected a header row"), std::string::npos);
}

TEST(Csv, MissingCellsReadAsNanOnlyWhenAllowed) {
  TempDir tmp;
  const std::string text = "t,a,b\n0,,1\n1,nan,NaN\n2, 3 ,4\n";
  const std::string path = tmp.file("gaps.csv");
  write_text(path, text);
  flexlink::CsvReadOptions options;
  options.allow_missing = true;
  const CsvTable table = flexlink::read_csv(path, options);
  ASSERT_EQ(table.rows(), 3u);
  EXPECT_TRUE(std::isnan(table.column("a")[0]));
  EXPECT_TRUE(std::isnan(table.column("a")[1]));
  EXPECT_TRUE(std::isnan(table.column("b")[1]));
  EXPECT_EQ(table.column("a")[2], 3.0);
  EXPECT_EQ(table.column("b")[0], 1.0);
  const std::string strict = read_error(tmp, text);
  EXPECT_NE(strict.find("row 2, column 'a'"), std::string::npos) << strict;
}

TEST(Csv, MissingColumnNamesTheOriginAndTheColumns) {
  CsvTable table;
  table.names = {"t", "tau"};
  table.columns = {{0.0}, {1.0}};
  try {
    table.column("theta", "rec.csv");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "rec.csv: no column 'theta' (columns: t, tau)");
  }
}

TEST(Csv, AtomicWriteLeavesNothingWhenTheFolderIsMissing) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "no_such_folder";
  const std::string path = (dir / "out.csv").string();
  CsvTable table;
  table.names = {"t"};
  table.columns = {{0.0, 1.0}};
  EXPECT_THROW(flexlink::write_csv(table, path), flexlink::Error);
  EXPECT_THROW(flexlink::write_file_atomically(path, "x"), flexlink::Error);
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(dir));
}

TEST(Csv, AtomicWriteReplacesTheTargetAndLeavesNoTemporaryFile) {
  TempDir tmp;
  const std::string path = tmp.file("out.csv");
  write_text(path, "old contents\n");
  CsvTable table;
  table.names = {"t", "x"};
  table.columns = {{0.0, 0.5}, {1.0, -1.0}};
  flexlink::write_csv(table, path);
  EXPECT_EQ(read_text(path), "t,x\n0,1\n0.5,-1\n");
  flexlink::write_file_atomically(tmp.file("note.txt"), "hello\nworld");
  EXPECT_EQ(read_text(tmp.file("note.txt")), "hello\nworld");
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(tmp.path())) names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"note.txt", "out.csv"}));
}

TEST(Csv, InconsistentTableIsRejectedBeforeAnythingIsWritten) {
  TempDir tmp;
  const std::string path = tmp.file("bad.csv");
  CsvTable table;
  table.names = {"t", "x"};
  table.columns = {{0.0, 1.0}, {1.0}};
  EXPECT_THROW(flexlink::write_csv(table, path), flexlink::Error);
  table.columns = {{0.0}};
  EXPECT_THROW(flexlink::write_csv(table, path), flexlink::Error);
  EXPECT_FALSE(fs::exists(path));
}

TEST(Csv, DashWritesToStandardOutput) {
  CsvTable table;
  table.names = {"t", "x"};
  table.columns = {{0.25}, {2.0}};
  ::testing::internal::CaptureStdout();
  flexlink::write_csv(table, "-");
  EXPECT_EQ(::testing::internal::GetCapturedStdout(), "t,x\n0.25,2\n");
}

TEST(Csv, ReadsSixHundredThousandRowsQuickly) {
  TempDir tmp;
  const std::size_t rows = 600000;
  CsvTable table;
  table.names = {"t", "tau", "theta", "strain"};
  table.columns.assign(4, std::vector<double>(rows));
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (std::size_t r = 0; r < rows; ++r) {
    table.columns[0][r] = static_cast<double>(r) * 1e-4;
    table.columns[1][r] = noise(rng);
    table.columns[2][r] = std::sin(1e-3 * static_cast<double>(r));
    table.columns[3][r] = 1e-6 * noise(rng);
  }
  const std::string path = tmp.file("big.csv");
  flexlink::write_csv(table, path);

  const auto start = std::chrono::steady_clock::now();
  const CsvTable back = flexlink::read_csv(path);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  RecordProperty("read_seconds", std::to_string(seconds));
  std::printf("read %zu rows x 4 columns (%.1f MB) in %.3f s\n", rows,
              static_cast<double>(fs::file_size(path)) / 1e6, seconds);
  ASSERT_EQ(back.rows(), rows);
  for (std::size_t r : {std::size_t{0}, rows / 3, rows - 1}) {
    for (std::size_t c = 0; c < 4; ++c) EXPECT_EQ(back.columns[c][r], table.columns[c][r]);
  }
}

}  // namespace
