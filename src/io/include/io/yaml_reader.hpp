// The one YAML reader of the tools (manifests, body models, noise files, the server config). OpenCV's
// cv::FileStorage parses; this header keeps it out of sight, so its users see only YamlDocument,
// YamlNode and YamlReader.
//
// Every problem is reported as "<label>: <key>: <what>", where <label> names the file ("cmu.yaml",
// "manifest cmu.yaml"), <key> the dotted path of the value ("sensors[2].site") and <what> what was
// found and what was expected ("found the string 'fast', expected a number"). A reader either throws
// a FormatError at the first problem or collects all of them and throws them together, for files
// whose every defect one run should report.
#pragma once

#include <cstddef>
#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace imupose::io {

class YamlDocument;
namespace detail {
struct YamlStorage;
}

/// One node of a parsed document (a cheap handle that keeps the document alive). A key or index that
/// is not there gives a node that is_none().
class YamlNode {
 public:
  struct Impl;  ///< opaque: the parser's node, defined in yaml_reader.cpp

  YamlNode() = default;

  [[nodiscard]] bool is_none() const;
  [[nodiscard]] bool is_map() const;
  [[nodiscard]] bool is_seq() const;
  [[nodiscard]] bool is_string() const;
  [[nodiscard]] bool is_int() const;
  [[nodiscard]] bool is_real() const;
  [[nodiscard]] bool is_number() const { return is_int() || is_real(); }

  /// Elements of a sequence or entries of a map (0 for anything else).
  [[nodiscard]] std::size_t size() const;
  /// The value under `key` of a map.
  [[nodiscard]] YamlNode operator[](const std::string& key) const;
  /// Element `i` of a sequence.
  [[nodiscard]] YamlNode operator[](std::size_t i) const;
  /// A sequence's elements (or a map's values) in document order.
  [[nodiscard]] std::vector<YamlNode> elements() const;
  /// A map's keys in document order.
  [[nodiscard]] std::vector<std::string> keys() const;

  /// Scalar values; call only after checking the type.
  [[nodiscard]] std::string as_string() const;
  [[nodiscard]] int as_int() const;
  [[nodiscard]] double as_double() const;

  /// What the node is, for messages: "nothing", "a map", "a sequence of 2 items", "the string 'x'",
  /// "the integer 3", "the number 2.5".
  [[nodiscard]] std::string kind() const;
  /// A scalar as text (strings as they are, numbers with 17 significant digits); "" otherwise.
  [[nodiscard]] std::string scalar_text() const;

 private:
  friend class YamlDocument;
  explicit YamlNode(std::shared_ptr<const Impl> impl) : impl_(std::move(impl)) {}
  std::shared_ptr<const Impl> impl_;
};

/// The text of the YAML file at `path`, checked before parsing: FormatError "<label>: ..." for a
/// directory, a file that cannot be opened or read, one larger than 16 MiB, or binary data (NUL bytes).
[[nodiscard]] std::string read_yaml_text(const std::string& path, const std::string& label);

/// A parsed YAML document. Syntax errors become FormatErrors "<label>: not a valid YAML file (line N:
/// what)": the parser's description and line, never its internal function names or version banner.
class YamlDocument {
 public:
  /// Reads the file with read_yaml_text() and parses it like text (the "%YAML:1.0" line is optional).
  [[nodiscard]] static YamlDocument open_file(const std::string& path, const std::string& label);
  /// Parses YAML text; the "%YAML:1.0" directive FileStorage needs is added when the text lacks it.
  [[nodiscard]] static YamlDocument parse_text(const std::string& text, const std::string& label);

  [[nodiscard]] YamlNode root() const;

 private:
  explicit YamlDocument(std::shared_ptr<detail::YamlStorage> storage) : storage_(std::move(storage)) {}
  std::shared_ptr<detail::YamlStorage> storage_;
};

/// Typed reading of one document's values with messages "<label>: <key>: <what>".
///
/// Getters return nullopt when the value is absent (a problem only with Need::kRequired) or when it
/// is malformed (always a problem). In kThrow mode a problem throws FormatError at once; in kCollect
/// mode it is recorded and reading goes on, and throw_if_problems() reports them all.
class YamlReader {
 public:
  enum class Mode { kThrow, kCollect };
  enum class Need { kOptional, kRequired };
  static constexpr double kInf = std::numeric_limits<double>::infinity();

  explicit YamlReader(std::string label, Mode mode = Mode::kThrow);

  [[nodiscard]] const std::string& label() const { return label_; }

  /// Reports "<label>: <key>: <what>": throws in kThrow mode, records in kCollect mode.
  void problem(const std::string& key, const std::string& what);
  /// Reports a problem of the whole file rather than of one key ("<label>: <what>").
  void problem(const std::string& what);
  /// Throws FormatError "<label>: <key>: <what>" in either mode (a problem reading cannot go past).
  [[noreturn]] void fail(const std::string& key, const std::string& what) const;

  [[nodiscard]] std::optional<std::string> string(const YamlNode& n, const std::string& key,
                                                  Need need = Need::kOptional);
  /// A string, or an integer taken as its decimal digits (an unquoted id such as `actor: 7`).
  [[nodiscard]] std::optional<std::string> text(const YamlNode& n, const std::string& key,
                                                Need need = Need::kOptional);
  /// A finite number in [lo, hi].
  [[nodiscard]] std::optional<double> number(const YamlNode& n, const std::string& key,
                                             Need need = Need::kOptional, double lo = -kInf,
                                             double hi = kInf);
  [[nodiscard]] std::optional<int> integer(const YamlNode& n, const std::string& key,
                                           Need need = Need::kOptional);
  /// true/yes/on or false/no/off, or 1/0.
  [[nodiscard]] std::optional<bool> boolean(const YamlNode& n, const std::string& key,
                                            Need need = Need::kOptional);
  /// A sequence of strings; a bad element is a problem named "<key>[i]".
  [[nodiscard]] std::optional<std::vector<std::string>> strings(const YamlNode& n, const std::string& key,
                                                                Need need = Need::kOptional);
  /// A sequence of exactly `count` finite numbers; a bad element is a problem named "<key>[i]".
  [[nodiscard]] std::optional<std::vector<double>> numbers(const YamlNode& n, const std::string& key,
                                                           std::size_t count, Need need = Need::kOptional);
  /// A map (true), absent (false, a problem when required) or something else (false, a problem).
  bool map(const YamlNode& n, const std::string& key, Need need = Need::kOptional);
  /// A sequence, like map().
  bool sequence(const YamlNode& n, const std::string& key, Need need = Need::kOptional);

  /// Every key of `map` that is not in `allowed` is a problem "<key>.<name>: unknown key (expected
  /// one of: ...)"; `key` is the map's own path ("" for the top level).
  void check_keys(const YamlNode& map, const std::string& key, const std::set<std::string>& allowed);

  /// The recorded problems (kCollect mode), each "<key>: <what>" (the label heads their list).
  [[nodiscard]] const std::vector<std::string>& problems() const { return problems_; }
  /// Records a problem found by other code (e.g. a model's consistency checks) as it is.
  void add_problem(std::string message) { problems_.push_back(std::move(message)); }
  /// Throws FormatError "<label>: N problem(s):\n  - <problem>..." when any was recorded.
  void throw_if_problems() const;

 private:
  bool present(const YamlNode& n, const std::string& key, Need need, const char* expected);

  std::string label_;
  Mode mode_;
  std::vector<std::string> problems_;
};

}  // namespace imupose::io
