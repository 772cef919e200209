#include "io/csv_table.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "imupose/core/error.hpp"

namespace imupose::io {
namespace {

using ::testing::HasSubstr;

std::string error_of(const std::string& text, bool require_targets = true) {
  try {
    to_tabular(parse_csv(text, "in.csv"), require_targets);
  } catch (const FormatError& e) {
    return e.what();
  }
  return "no error";
}

TEST(CsvTable, ParsesColumnsInFileOrder) {
  const auto data = to_tabular(
      parse_csv("sequence,activity,x:a,x:b,y:j1\r\ns1,walk,1,2,0.5\n\ns1,walk,3,4e-1,-0.25\n", "in.csv"),
      true);
  EXPECT_EQ(data.feature_names, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(data.target_names, (std::vector<std::string>{"j1"}));
  ASSERT_EQ(data.x.rows(), 2);
  EXPECT_DOUBLE_EQ(data.x(1, 1), 0.4);
  EXPECT_DOUBLE_EQ(data.y(1, 0), -0.25);
  EXPECT_TRUE(data.has_activity);
  EXPECT_EQ(data.activity[0], "walk");
  EXPECT_EQ(data.sequence[1], "s1");
}

TEST(CsvTable, RaggedRowNamesLineAndCounts) {
  EXPECT_THAT(error_of("x:a,y:b\n1,2\n3\n"),
              HasSubstr("in.csv:3: expected 2 cells as in the header, found 1"));
}

TEST(CsvTable, NonNumericCellNamesLineAndColumn) {
  EXPECT_THAT(error_of("x:a,y:b\n1,2\n3,abc\n"),
              HasSubstr("in.csv:3: column 2 ('y:b'): expected a finite number, found 'abc'"));
  EXPECT_THAT(error_of("x:a,y:b\n1,nan\n"), HasSubstr("in.csv:2: column 2"));
  EXPECT_THAT(error_of("x:a,y:b\n1,\n"), HasSubstr("found ''"));
  EXPECT_THAT(error_of("x:a,y:b\n1,2x\n"), HasSubstr("found '2x'"));
}

TEST(CsvTable, MissingColumnsAreNamed) {
  EXPECT_THAT(error_of("y:b\n1\n"), HasSubstr("no feature columns"));
  EXPECT_THAT(error_of("x:a\n1\n"), HasSubstr("no target columns"));
  EXPECT_EQ(error_of("x:a\n1\n", false), "no error");
  EXPECT_THAT(error_of(""), HasSubstr("empty file"));
  EXPECT_THAT(error_of("x:a,x:a\n1,2\n"), HasSubstr("duplicate column name 'x:a'"));
  EXPECT_THAT(error_of("x:a,activity\n1,\n", false), HasSubstr("('activity') is empty"));
}

TEST(CsvTable, HeaderWithoutRowsNamesTheFile) {
  EXPECT_EQ(error_of("x:a,y:b\n"), "in.csv: no data rows after the header line (the file has no frames)");
  EXPECT_EQ(error_of("x:a\n\n", false),
            "in.csv: no data rows after the header line (the file has no frames)");
}

TEST(CsvTable, SelectFeaturesReordersAndListsAllMissing) {
  const auto data = to_tabular(parse_csv("x:b,x:a\n1,2\n", "p.csv"), false);
  const Eigen::MatrixXd x = select_features(data, {"a", "b"}, "p.csv");
  EXPECT_EQ(x(0, 0), 2);
  EXPECT_EQ(x(0, 1), 1);
  try {
    select_features(data, {"a", "c", "d"}, "p.csv");
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_THAT(e.what(), HasSubstr("x:c, x:d"));
  }
}

TEST(CsvTable, SelectFeaturesNamesTheFeaturesOptionThatWouldMatch) {
  const auto data = to_tabular(parse_csv("x:lw.pitch,x:lw.roll\n1,2\n", "p.csv"), false);
  try {
    select_features(data, {"lw.gx", "lw.gy", "lw.gz"}, "p.csv");
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_THAT(e.what(),
                HasSubstr("x:lw.gx, x:lw.gy, x:lw.gz; the model takes gravity features and the file "
                          "has pitch_roll features: make the file with posesynth --features gravity"));
  }
  try {
    select_features(data, {"lw.pitch", "other"}, "p.csv");  // not a representation mismatch: no hint
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_THAT(e.what(), ::testing::EndsWith("needs: x:other"));
  }
}

TEST(CsvTable, ALongCellIsQuotedShortened) {
  const std::string cell(5000, '9');
  EXPECT_EQ(error_of("x:a,y:b\n1," + cell + "x\n"),
            "in.csv:2: column 2 ('y:b'): expected a finite number, found '" + std::string(80, '9') +
                "... (5001 bytes)'");
}

TEST(CsvTable, AtomicWriteRoundTripsDoublesExactly) {
  const auto dir = std::filesystem::temp_directory_path() / ("imupose_csv_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "out.csv").string();
  const double v = 0.1 + 0.2;
  write_csv_atomic(path, {"x:a", "y:b"}, {{format_double(v), format_double(-1e-300)}});
  const auto data = to_tabular(read_csv(path), true);
  EXPECT_EQ(data.x(0, 0), v);
  EXPECT_EQ(data.y(0, 0), -1e-300);
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), {}), 1) << "temporary file left behind";
  EXPECT_THROW(write_csv_atomic((dir / "no" / "such" / "dir.csv").string(), {"a"}, {}), FormatError);
  std::filesystem::remove_all(dir);
}

TEST(CsvTable, UnreadableFileIsAFormatError) {
  EXPECT_THROW(read_csv("/nonexistent/imupose.csv"), FormatError);
}

}  // namespace
}  // namespace imupose::io
