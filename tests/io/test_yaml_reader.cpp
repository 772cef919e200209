// The one YAML reader: documents from text and files, node kinds for messages, typed getters with
// "<label>: <key>: found ..., expected ..." messages, throwing at the first problem or collecting all.
#include "io/yaml_reader.hpp"

#include "imupose/core/error.hpp"
#include "support/error_message.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

namespace imupose::io {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using Need = YamlReader::Need;

YamlNode root_of(const std::string& text) {
  return YamlDocument::parse_text(text, "t.yaml").root();
}

std::string message_of(const std::function<void()>& f) {
  return test::error_message<FormatError>(f);
}

std::string write_temp(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() /
                 ("imupose_yaml_" + std::to_string(::getpid()) + "_" + name + ".yaml");
  std::ofstream(p) << text;
  return p.string();
}

TEST(YamlDocument, TextWithOrWithoutTheDirective) {
  for (const char* text : {"a: 1\n", "---\na: 1\n", "# comment\n---\na: 1\n", "%YAML:1.0\n---\na: 1\n"}) {
    const YamlNode root = root_of(text);
    ASSERT_TRUE(root.is_map()) << text;
    EXPECT_EQ(root["a"].as_int(), 1) << text;
  }
}

TEST(YamlDocument, SyntaxErrorsNameTheLabel) {
  EXPECT_THAT(message_of([] { (void)root_of("a: [1, 2\n"); }), HasSubstr("t.yaml: not a valid YAML file"));
  const std::string bad = write_temp("bad", "%YAML:1.0\n---\nentries: [ {{ \n");
  EXPECT_THAT(message_of([&] { (void)YamlDocument::open_file(bad, "manifest x"); }),
              HasSubstr("manifest x: not a valid YAML file"));
  std::remove(bad.c_str());
}

TEST(YamlDocument, FilesAreReadAsTheyAre) {
  const std::string good = write_temp("good", "%YAML:1.0\n---\nname: cmu\nlist: [a, 2]\n");
  const YamlNode root = YamlDocument::open_file(good, "g").root();
  std::remove(good.c_str());
  EXPECT_EQ(root["name"].as_string(), "cmu");
  EXPECT_EQ(root.keys(), (std::vector<std::string>{"name", "list"}));
  ASSERT_EQ(root["list"].size(), 2U);
  EXPECT_EQ(root["list"][1].as_int(), 2);
  EXPECT_TRUE(root["list"][2].is_none());
  EXPECT_TRUE(root["missing"].is_none());
  EXPECT_TRUE(root["name"]["inner"].is_none());  // a scalar has no keys
}

TEST(YamlDocument, FilesAndTextAreReadAlike) {
  // One reader for every tool: a file without "%YAML:1.0" is accepted as text is (poseserver's
  // config always was; manifests and noise files were refused with OpenCV's message).
  const std::string bare = write_temp("bare", "a: 1\n");
  EXPECT_EQ(YamlDocument::open_file(bare, "noise file b").root()["a"].as_int(), 1);
  std::remove(bare.c_str());
}

TEST(YamlDocument, ParserTextIsGivenContext) {
  const std::string msg = message_of([] { (void)root_of("a: 1\nb: [1, 2\nc: 3\n"); });
  EXPECT_EQ(msg, "t.yaml: not a valid YAML file (line 4: Incorrect indentation)");
  EXPECT_THAT(msg, Not(HasSubstr("OpenCV")));
  EXPECT_THAT(msg, Not(HasSubstr("in function")));
}

TEST(YamlDocument, NonFilesAreNamed) {
  const auto dir = std::filesystem::temp_directory_path();
  EXPECT_EQ(message_of([&] { (void)YamlDocument::open_file(dir.string(), "config d"); }),
            "config d: is a directory, expected a YAML file");
  EXPECT_EQ(
      message_of([&] { (void)YamlDocument::open_file((dir / "imupose_no_such.yaml").string(), "config m"); }),
      "config m: cannot open '" + (dir / "imupose_no_such.yaml").string() + "' for reading");
  const std::string binary = write_temp("binary", std::string("a: \x01\x02\0\xff\n", 8));
  EXPECT_EQ(message_of([&] { (void)YamlDocument::open_file(binary, "config b"); }),
            "config b: binary data (NUL bytes), expected a YAML text file");
  std::remove(binary.c_str());
}

TEST(YamlReader, EchoedValuesAreShortAndPrintable) {
  const std::string longer(500, 'v');
  YamlReader r("t.yaml");
  const std::string msg = message_of([&] { (void)r.number(root_of("k: " + longer + "\n")["k"], "k"); });
  EXPECT_EQ(msg, "t.yaml: k: found the string '" + std::string(80, 'v') + "...', expected a number");
}

TEST(YamlNode, KindsForMessages) {
  const YamlNode r = root_of("m: { a: 1 }\ns: [1]\nt: [1, 2]\nstr: hi\ni: 3\nx: 2.5\n");
  EXPECT_EQ(r["m"].kind(), "a map");
  EXPECT_EQ(r["s"].kind(), "a sequence of 1 item");
  EXPECT_EQ(r["t"].kind(), "a sequence of 2 items");
  EXPECT_EQ(r["str"].kind(), "the string 'hi'");
  EXPECT_EQ(r["i"].kind(), "the integer 3");
  EXPECT_EQ(r["x"].kind(), "the number 2.5");
  EXPECT_EQ(r["nope"].kind(), "nothing");
  EXPECT_EQ(r["x"].scalar_text(), "2.5");
  EXPECT_EQ(r["i"].scalar_text(), "3");
  EXPECT_EQ(r["m"].scalar_text(), "");
}

TEST(YamlReader, TypedGettersAndTheirMessages) {
  const YamlNode r = root_of(
      "s: hi\ni: 7\nx: 2.5\nbig: 5000\nb1: yes\nb0: 0\nbb: 2\nl: [a, b]\nbad_l: [a, 3]\nv: [1, 2.5, 3]\n");
  YamlReader y("t.yaml");
  EXPECT_EQ(y.string(r["s"], "s"), "hi");
  EXPECT_EQ(y.string(r["nope"], "nope"), std::nullopt);  // absent and optional: no problem
  EXPECT_EQ(y.text(r["i"], "i"), "7");                   // an unquoted id as text
  EXPECT_EQ(y.integer(r["i"], "i"), 7);
  EXPECT_EQ(y.number(r["i"], "i"), 7.0);
  EXPECT_EQ(y.number(r["x"], "x", Need::kOptional, 1.0, 3.0), 2.5);
  EXPECT_EQ(y.boolean(r["b1"], "b1"), true);
  EXPECT_EQ(y.boolean(r["b0"], "b0"), false);
  EXPECT_EQ(y.strings(r["l"], "l"), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(y.numbers(r["v"], "v", 3), (std::vector<double>{1.0, 2.5, 3.0}));

  EXPECT_EQ(message_of([&] { (void)y.string(r["nope"], "nope", Need::kRequired); }),
            "t.yaml: nope: missing (expected a string)");
  EXPECT_EQ(message_of([&] { (void)y.string(r["i"], "i"); }),
            "t.yaml: i: found the integer 7, expected a string");
  EXPECT_EQ(message_of([&] { (void)y.integer(r["x"], "x"); }),
            "t.yaml: x: found the number 2.5, expected an integer");
  EXPECT_EQ(message_of([&] { (void)y.number(r["s"], "s"); }),
            "t.yaml: s: found the string 'hi', expected a number");
  EXPECT_EQ(message_of([&] { (void)y.number(r["big"], "big", Need::kOptional, 1.0, 2000.0); }),
            "t.yaml: big: value 5000 out of range, expected 1 .. 2000");
  EXPECT_EQ(message_of([&] { (void)y.boolean(r["bb"], "bb"); }),
            "t.yaml: bb: found the integer 2, expected true/false (or 1/0)");
  EXPECT_EQ(message_of([&] { (void)y.strings(r["bad_l"], "bad_l"); }),
            "t.yaml: bad_l[1]: found the integer 3, expected a string");
  EXPECT_EQ(message_of([&] { (void)y.strings(r["s"], "s"); }),
            "t.yaml: s: found the string 'hi', expected a sequence of strings");
  EXPECT_EQ(message_of([&] { (void)y.numbers(r["l"], "l", 3); }),
            "t.yaml: l: found a sequence of 2 items, expected a sequence of 3 numbers");
  EXPECT_EQ(message_of([&] { (void)y.numbers(r["l"], "l", 2); }),
            "t.yaml: l[0]: found the string 'a', expected a number");
  EXPECT_EQ(message_of([&] { (void)y.map(r["l"], "l"); }),
            "t.yaml: l: found a sequence of 2 items, expected a map");
  EXPECT_EQ(message_of([&] { (void)y.sequence(r["s"], "s"); }),
            "t.yaml: s: found the string 'hi', expected a sequence");
  EXPECT_FALSE(y.map(r["nope"], "nope"));
  EXPECT_TRUE(y.problems().empty());  // kThrow mode records nothing
}

TEST(YamlReader, NonFiniteNumbersAreRejected) {
  const YamlNode r = root_of("inf: .inf\nnan: .nan\n");
  YamlReader y("t.yaml");
  for (const char* key : {"inf", "nan"}) {
    if (!r[key].is_real()) continue;  // whether the parser reads these spellings as numbers at all
    EXPECT_THAT(message_of([&] { (void)y.number(r[key], key); }), HasSubstr("expected a finite number"))
        << key;
  }
}

TEST(YamlReader, UnknownKeysNameTheirPath) {
  const YamlNode r = root_of("out: { rate: 1, trigger: rate }\n");
  YamlReader y("t.yaml");
  y.check_keys(r, "", {"out"});
  EXPECT_EQ(message_of([&] {
              y.check_keys(r["out"], "out", {"trigger", "rate_hz"});
            }),
            "t.yaml: out.rate: unknown key (expected one of: rate_hz, trigger)");
}

TEST(YamlReader, CollectsEveryProblem) {
  const YamlNode r = root_of("a: x\nb: 1\nextra: 2\n");
  YamlReader y("noise file n.yaml", YamlReader::Mode::kCollect);
  EXPECT_EQ(y.number(r["a"], "a"), std::nullopt);
  EXPECT_EQ(y.string(r["b"], "b"), std::nullopt);
  EXPECT_EQ(y.string(r["c"], "c", Need::kRequired), std::nullopt);
  y.check_keys(r, "", {"a", "b"});
  y.problem("a whole-file problem");
  y.add_problem("has 34 dofs");
  ASSERT_EQ(y.problems().size(), 6U);
  EXPECT_EQ(message_of([&] { y.throw_if_problems(); }),
            "noise file n.yaml: 6 problem(s):\n"
            "  - a: found the string 'x', expected a number\n"
            "  - b: found the integer 1, expected a string\n"
            "  - c: missing (expected a string)\n"
            "  - extra: unknown key (expected one of: a, b)\n"
            "  - a whole-file problem\n"
            "  - has 34 dofs");
  // fail() throws even while collecting: some problems end the reading.
  EXPECT_EQ(message_of([&] { y.fail("(top level)", "expected a map"); }),
            "noise file n.yaml: (top level): expected a map");
  YamlReader clean("c", YamlReader::Mode::kCollect);
  EXPECT_NO_THROW(clean.throw_if_problems());
}

}  // namespace
}  // namespace imupose::io
