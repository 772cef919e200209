#include "io/output_set.hpp"

#include "imupose/core/error.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace imupose::io {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class OutputSetTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("imupose_output_set_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string read(const std::string& name) const {
    std::ifstream in(path(name));
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }
  std::size_t entries() const {
    return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()));
  }
  template <class F>
  std::string error_of(F&& f) {
    try {
      f();
    } catch (const InvalidArgument& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

TEST_F(OutputSetTest, CommitWritesEveryFileAndFailureBeforeItWritesNone) {
  std::ofstream(path("old.txt")) << "old";
  {
    OutputSet set;
    set.add_file("--a", path("a.txt"));
    set.add_file("--old", path("old.txt"));
    set.stage(path("a.txt"), "A");
    set.stage(path("old.txt"), "new");
    EXPECT_FALSE(fs::exists(path("a.txt")));  // nothing visible before commit
    EXPECT_EQ(read("old.txt"), "old");
    // destroyed without commit: a failed run
  }
  EXPECT_FALSE(fs::exists(path("a.txt")));
  EXPECT_EQ(read("old.txt"), "old");
  EXPECT_EQ(entries(), 1u);  // no temporary left
  OutputSet set;
  set.add_file("--a", path("a.txt"));
  set.add_file("--old", path("old.txt"));
  set.stage(path("a.txt"), "A");
  set.stage(path("old.txt"), "new");
  EXPECT_EQ(set.commit(), (std::vector<std::string>{path("a.txt"), path("old.txt")}));
  EXPECT_EQ(read("a.txt"), "A");
  EXPECT_EQ(read("old.txt"), "new");
  EXPECT_EQ(entries(), 2u);
}

TEST_F(OutputSetTest, RefusesAnOutputThatIsAnInputEvenThroughAnotherSpelling) {
  std::ofstream(path("in.csv")) << "x";
  fs::create_directories(path("sub"));
  OutputSet set;
  set.add_input("--csv", path("in.csv"));
  EXPECT_THAT(error_of([&] { set.add_file("--out", path("sub/../in.csv")); }),
              HasSubstr("is the input file given as --csv"));
  fs::create_hard_link(path("in.csv"), path("link.csv"));
  EXPECT_THAT(error_of([&] { set.add_file("--out", path("link.csv")); }), HasSubstr("--csv"));
  // Registered in the other order, too.
  OutputSet later;
  later.add_file("--out", path("in.csv"));
  EXPECT_THAT(error_of([&] { later.add_input("--csv", path("in.csv")); }), HasSubstr("--out"));
}

TEST_F(OutputSetTest, RefusesFoldersMissingFoldersAndDuplicateOutputs) {
  OutputSet set;
  EXPECT_THAT(error_of([&] { set.add_file("--out", dir_.string()); }), HasSubstr("is a folder"));
  EXPECT_THAT(error_of([&] { set.add_file("--out", path("nope/m.imp")); }), HasSubstr("does not exist"));
  std::ofstream(path("file")) << "x";
  EXPECT_THAT(error_of([&] { set.add_file("--out", path("file/m.imp")); }), HasSubstr("is not a folder"));
  EXPECT_THAT(error_of([&] { set.add_file("--out", ""); }), HasSubstr("--out: empty file name"));
  set.add_file("--out", path("m.imp"));
  EXPECT_THAT(error_of([&] { set.add_file("--report", path("./m.imp")); }),
              HasSubstr("--report and --out name the same file"));
  EXPECT_THAT(error_of([&] { set.add_folder("--dir", path("file/sub")); }), HasSubstr("is not a folder"));
}

TEST_F(OutputSetTest, AFolderIsCreatedOnlyForTheRunAndRemovedWhenItFails) {
  {
    OutputSet set;
    set.add_folder("--out", path("report/deep"));
    set.stage(path("report/deep/report.md"), "# r");
    EXPECT_TRUE(fs::is_directory(path("report/deep")));
  }
  EXPECT_FALSE(fs::exists(path("report")));
  OutputSet set;
  set.add_folder("--out", path("report"));
  set.stage(path("report/a.svg"), "<svg/>");
  set.commit();
  EXPECT_EQ(read("report/a.svg"), "<svg/>");
}

TEST_F(OutputSetTest, StageWithRemovesTheTemporaryWhenTheWriterThrows) {
  OutputSet set;
  set.add_file("--out", path("m.imp"));
  EXPECT_THROW(set.stage_with(path("m.imp"),
                              [](const std::string& tmp) {
                                std::ofstream(tmp) << "half";
                                throw Error("disk full");
                              }),
               Error);
  EXPECT_EQ(entries(), 0u);
}

}  // namespace
}  // namespace imupose::io
