// Manifests: parsing, path resolution, validation listing every problem at once, skip-bad.
#include "io/manifest.hpp"

#include "imupose/core/error.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace imupose::io {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class ManifestTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("imupose_manifest_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_ / "data" / "walk");
    fs::create_directories(root_ / "man");
    fs::create_directories(root_ / "body");
    write_bvh(root_ / "data" / "walk" / "a.bvh", 40);
    write_bvh(root_ / "data" / "walk" / "b.bvh", 40);
    write_bvh(root_ / "data" / "walk" / "short.bvh", 5);
    std::ofstream(root_ / "data" / "walk" / "not.bvh") << "hello\n";
    std::ofstream(root_ / "body" / "tiny.yaml") << "%YAML:1.0\n---\nname: tiny\n";
    std::ofstream(root_ / "data" / "log.csv") << "utime,site,yaw_rad,pitch_rad,roll_rad\n";
  }
  void TearDown() override { fs::remove_all(root_); }

  static void write_bvh(const fs::path& p, int frames) {
    std::ofstream out(p);
    out << "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 3 Zrotation Yrotation Xrotation\n"
           "  End Site\n  {\n    OFFSET 0 1 0\n  }\n}\nMOTION\nFrames: "
        << frames << "\nFrame Time: 0.01\n";
    for (int k = 0; k < frames; ++k) out << k << " 0 0\n";
  }
  std::string manifest(const std::string& entries, const std::string& extra = "") {
    const fs::path p = root_ / "man" / "m.yaml";
    std::ofstream(p) << "%YAML:1.0\n---\nname: test\ndata_root: \"../data\"\nbody_model_dir: \"../body\"\n"
                        "activities: [ walk, run ]\n"
                     << extra << "entries:\n"
                     << entries;
    return p.string();
  }
  fs::path root_;
};

TEST_F(ManifestTest, ParsesAndResolvesPaths) {
  const std::string p = manifest(
      "  - { file: \"walk/a.bvh\", actor: \"07\", activity: walk, skeleton: tiny }\n"
      "  - { file: \"walk/b.bvh\", actor: 8, activity: run, skeleton: \"../body/tiny.yaml\", sensor_log: "
      "\"log.csv\","
      " first_frame: 2, last_frame: 30, sequence: \"b-take\" }\n");
  const Manifest m = load_manifest(p);
  ASSERT_EQ(m.entries.size(), 2u);
  EXPECT_EQ(m.name, "test");
  EXPECT_EQ(m.entries[0].actor, "07");
  EXPECT_EQ(m.entries[1].actor, "8");  // unquoted integer accepted as text
  EXPECT_EQ(fs::path(m.entries[0].path), (root_ / "data" / "walk" / "a.bvh").lexically_normal());
  EXPECT_EQ(fs::path(m.entries[0].body_model_path), (root_ / "body" / "tiny.yaml").lexically_normal());
  EXPECT_EQ(fs::path(m.entries[1].body_model_path), (root_ / "body" / "tiny.yaml").lexically_normal());
  EXPECT_EQ(fs::path(m.entries[1].sensor_log_path), (root_ / "data" / "log.csv").lexically_normal());
  EXPECT_EQ(m.entries[0].sequence, "a");
  EXPECT_EQ(m.entries[1].sequence, "b-take");
  EXPECT_EQ(m.entries[1].first_frame, 2);
  EXPECT_EQ(m.entries[1].last_frame, 30);
  EXPECT_EQ(m.entries[0].declared_frames, 40);
  EXPECT_EQ(m.actors(), (std::vector<std::string>{"07", "8"}));
  EXPECT_EQ(m.select("8").size(), 1u);
  EXPECT_EQ(m.select("", {"walk"}).size(), 1u);
}

TEST_F(ManifestTest, DataRootOverride) {
  fs::create_directories(root_ / "other" / "walk");
  write_bvh(root_ / "other" / "walk" / "a.bvh", 40);
  const std::string p = manifest("  - { file: \"walk/a.bvh\", actor: x, activity: walk, skeleton: tiny }\n");
  ManifestOptions o;
  o.data_root = (root_ / "other").string();
  const Manifest m = load_manifest(p, o);
  EXPECT_EQ(fs::path(m.entries[0].path), (root_ / "other" / "walk" / "a.bvh").lexically_normal());
}

TEST_F(ManifestTest, ListsAllProblemsAtOnce) {
  const std::string p = manifest(
      "  - { file: \"walk/a.bvh\", actor: x, activity: walk, skeleton: tiny }\n"        // good
      "  - { file: \"walk/missing.bvh\", actor: x, activity: walk, skeleton: tiny }\n"  // missing file
      "  - { file: \"walk/b.bvh\", actor: x, activity: swim, skeleton: tiny }\n"        // unknown activity
      "  - { file: \"walk/b.bvh\", actor: y, activity: walk, skeleton: robot }\n"       // unknown skeleton
      "  - { file: \"walk/short.bvh\", actor: x, activity: walk, skeleton: tiny }\n"    // too short
      "  - { file: \"walk/not.bvh\", actor: x, activity: walk, skeleton: tiny }\n"      // not a BVH
      "  - { file: \"walk/b.bvh\", actor: z, activity: walk, skeleton: tiny, sensor_log: nolog.csv }\n"
      "  - { file: \"walk/b.bvh\", actor: w, activity: walk, skeleton: tiny, first_frame: 30, last_frame: 10 "
      "}\n");
  try {
    (void)load_manifest(p);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    const std::string msg = e.what();
    EXPECT_THAT(msg, HasSubstr("7 problem(s)"));
    EXPECT_THAT(msg, HasSubstr("entries[1] (walk/missing.bvh): motion file"));
    EXPECT_THAT(msg, HasSubstr("does not exist"));
    EXPECT_THAT(msg, HasSubstr("entries[2] (walk/b.bvh): unknown activity 'swim' (known: walk, run)"));
    EXPECT_THAT(msg, HasSubstr("entries[3] (walk/b.bvh): unknown skeleton 'robot'"));
    EXPECT_THAT(
        msg, HasSubstr("entries[4] (walk/short.bvh): take has 5 frames in range, fewer than the minimum 20"));
    EXPECT_THAT(msg, HasSubstr("entries[5] (walk/not.bvh):"));
    EXPECT_THAT(msg, HasSubstr("not a BVH file"));
    EXPECT_THAT(msg, HasSubstr("entries[6] (walk/b.bvh): sensor log"));
    EXPECT_THAT(msg, HasSubstr("entries[7] (walk/b.bvh): last_frame 10 is before first_frame 30"));
    EXPECT_THAT(msg, ::testing::Not(HasSubstr("entries[0]")));
  }
  ManifestOptions o;
  o.skip_bad = true;
  std::vector<std::string> warnings;
  const Manifest m = load_manifest(p, o, &warnings);
  ASSERT_EQ(m.entries.size(), 1u);
  EXPECT_EQ(m.entries[0].index, 0);
  EXPECT_EQ(warnings.size(), 7u);
  // The minimum is configurable.
  o.skip_bad = false;
  o.min_frames = 41;
  EXPECT_THROW((void)load_manifest(
                   manifest("  - { file: \"walk/a.bvh\", actor: x, activity: walk, skeleton: tiny }\n"), o),
               InvalidArgument);
  // The manifest's own minimum applies when the option is left at -1, and the option overrides it.
  const std::string strict = manifest(
      "  - { file: \"walk/a.bvh\", actor: x, activity: walk, skeleton: tiny }\n", "min_frames: 50\n");
  EXPECT_THROW((void)load_manifest(strict), InvalidArgument);
  o.min_frames = 10;
  EXPECT_EQ(load_manifest(strict, o).entries.size(), 1u);
}

// The FormatError message of parsing the manifest at `path` (a test failure when there is none).
std::string parse_error(const std::string& path) {
  try {
    (void)parse_manifest(path);
  } catch (const FormatError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected FormatError from " << path;
  return {};
}

TEST_F(ManifestTest, StructuralErrorsListedTogether) {
  const std::string p = manifest(
      "  - { file: \"walk/a.bvh\", activity: walk, skeleton: tiny }\n"
      "  - { file: \"walk/a.bvh\", actor: x, skeleton: tiny, first_frame: abc }\n"
      "  - just a string\n");
  const std::string msg = parse_error(p);
  EXPECT_THAT(msg, HasSubstr("manifest " + p + ": 4 problem(s):"));
  EXPECT_THAT(msg, HasSubstr("entries[0].actor: missing (expected a string)"));
  EXPECT_THAT(msg, HasSubstr("entries[1].activity: missing (expected a string)"));
  EXPECT_THAT(msg, HasSubstr("entries[1].first_frame: found the string 'abc', expected an integer"));
  EXPECT_THAT(msg, HasSubstr("entries[2]: found the string 'just a string', expected a map"));
  EXPECT_THROW((void)parse_manifest((root_ / "nope.yaml").string()), Error);
  std::ofstream(root_ / "bad.yaml") << "%YAML:1.0\n---\nentries: [ {{ \n";
  EXPECT_THROW((void)parse_manifest((root_ / "bad.yaml").string()), FormatError);
}

TEST_F(ManifestTest, EmptyAndMistypedValuesNameTheirKey) {
  const std::string p = manifest(
      "  - { file: \"walk/a.bvh\", actor: \"\", activity: walk, skeleton: [a, b] }\n", "min_frames: many\n");
  const std::string msg = parse_error(p);
  EXPECT_THAT(msg, HasSubstr("manifest " + p + ": 4 problem(s):"));
  EXPECT_THAT(msg, HasSubstr("min_frames: found the string 'many', expected an integer"));
  EXPECT_THAT(msg, HasSubstr("entries[0].actor: empty, expected a non-empty string"));
  EXPECT_THAT(msg, HasSubstr("entries[0].skeleton: found a sequence of 2 items, expected a string"));
  EXPECT_THAT(msg,
              HasSubstr("entries[0].skeleton: missing or empty (expected a body-model name or YAML path)"));
  // An unquoted number is an id, taken as text.
  const Manifest m =
      parse_manifest(manifest("  - { file: \"walk/a.bvh\", actor: 7, activity: walk, body_model: tiny }\n"));
  EXPECT_EQ(m.entries[0].actor, "7");
  EXPECT_EQ(m.entries[0].skeleton, "tiny");
}

TEST_F(ManifestTest, UnknownKeysAreProblemsWithASuggestion) {
  // Typos used to be ignored: `activites` meant "any activity", `frist_frame` meant frame 0.
  const std::string p =
      manifest("  - { file: \"walk/a.bvh\", actor: x, activity: walk, skeleton: tiny, frist_frame: 10 }\n",
               "activites: [ walk ]\n");
  const std::string msg = parse_error(p);
  EXPECT_THAT(msg, HasSubstr("manifest " + p + ": 2 problem(s):"));
  EXPECT_THAT(msg,
              HasSubstr("  - activites: unknown key (did you mean 'activities'? expected one of: activities, "
                        "body_model_dir, data_root, entries, min_frames, name)"));
  EXPECT_THAT(msg, HasSubstr("  - entries[0].frist_frame: unknown key (did you mean 'first_frame'?"));
  // Far from every key: no guess.
  EXPECT_THAT(parse_error(manifest("  - { file: \"walk/a.bvh\", actor: x, activity: walk, skeleton: tiny }\n",
                                   "colour: blue\n")),
              HasSubstr("colour: unknown key (expected one of:"));
}

TEST_F(ManifestTest, ContentProblemsSuggestNoMissingOption) {
  try {
    (void)load_manifest(
        manifest("  - { file: \"walk/none.bvh\", actor: x, activity: walk, skeleton: tiny }\n"));
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("1 problem(s) (fix or remove the entries named):"));
    EXPECT_THAT(e.what(), ::testing::Not(HasSubstr("--skip-bad")));
  }
}

TEST_F(ManifestTest, TheYamlDirectiveIsOptional) {
  const fs::path p = root_ / "man" / "bare.yaml";
  std::ofstream(p) << "data_root: \"../data\"\nbody_model_dir: \"../body\"\nentries:\n"
                      "  - { file: \"walk/a.bvh\", actor: x, activity: walk, skeleton: tiny }\n";
  const Manifest m = load_manifest(p.string());
  ASSERT_EQ(m.entries.size(), 1U);
  EXPECT_EQ(m.entries[0].actor, "x");
}

TEST_F(ManifestTest, DeclaredFrames) {
  EXPECT_EQ(bvh_declared_frames((root_ / "data" / "walk" / "a.bvh").string()), 40);
  EXPECT_THROW((void)bvh_declared_frames((root_ / "data" / "walk" / "not.bvh").string()), FormatError);
  EXPECT_THROW((void)bvh_declared_frames((root_ / "none.bvh").string()), Error);
}

}  // namespace
}  // namespace imupose::io
