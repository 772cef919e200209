#include "io/yaml_reader.hpp"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>

#include "imupose/core/error.hpp"
#include "io/csv_table.hpp"

namespace imupose::io {

// The parsed file; nodes point into it, so every node shares its ownership.
struct detail::YamlStorage {
  cv::FileStorage fs;
};

struct YamlNode::Impl {
  std::shared_ptr<const detail::YamlStorage> storage;
  cv::FileNode node;
};

namespace {

// A YAML file beyond this is not a configuration, manifest or body model: refuse it before parsing.
constexpr std::size_t kMaxYamlBytes = std::size_t{16} << 20U;
// Messages quote at most this many bytes of the input they complain about.
constexpr std::size_t kMaxEchoBytes = 80;

/// `text` for a message: at most kMaxEchoBytes, control and non-ASCII bytes shown as '?'.
std::string excerpt(const std::string& text) {
  std::string out = text.substr(0, kMaxEchoBytes);
  for (char& c : out)
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) c = '?';
  if (text.size() > kMaxEchoBytes) out += "...";
  return out;
}

const cv::FileNode& node_of(const std::shared_ptr<const YamlNode::Impl>& impl) {
  static const cv::FileNode kNone;
  return impl ? impl->node : kNone;
}

}  // namespace

bool YamlNode::is_none() const {
  const cv::FileNode& n = node_of(impl_);
  return n.empty() || n.isNone();
}
bool YamlNode::is_map() const {
  return !is_none() && node_of(impl_).isMap();
}
bool YamlNode::is_seq() const {
  return !is_none() && node_of(impl_).isSeq();
}
bool YamlNode::is_string() const {
  return !is_none() && node_of(impl_).isString();
}
bool YamlNode::is_int() const {
  return !is_none() && node_of(impl_).isInt();
}
bool YamlNode::is_real() const {
  return !is_none() && node_of(impl_).isReal();
}

std::size_t YamlNode::size() const {
  return is_map() || is_seq() ? node_of(impl_).size() : 0;
}

YamlNode YamlNode::operator[](const std::string& key) const {
  if (!is_map()) return {};
  return YamlNode(std::make_shared<const Impl>(Impl{impl_->storage, impl_->node[key]}));
}

YamlNode YamlNode::operator[](std::size_t i) const {
  if (!is_seq() || i >= size()) return {};
  return YamlNode(std::make_shared<const Impl>(Impl{impl_->storage, impl_->node[static_cast<int>(i)]}));
}

std::vector<YamlNode> YamlNode::elements() const {
  std::vector<YamlNode> out;
  if (!is_map() && !is_seq()) return out;
  for (const cv::FileNode& e : impl_->node)
    out.push_back(YamlNode(std::make_shared<const Impl>(Impl{impl_->storage, e})));
  return out;
}

std::vector<std::string> YamlNode::keys() const {
  return is_map() ? impl_->node.keys() : std::vector<std::string>{};
}

std::string YamlNode::as_string() const {
  return static_cast<std::string>(node_of(impl_));
}
int YamlNode::as_int() const {
  return static_cast<int>(node_of(impl_));
}
double YamlNode::as_double() const {
  // An integer node converts exactly; FileNode's double conversion of it gives the same value.
  return is_int() ? static_cast<double>(as_int()) : static_cast<double>(node_of(impl_));
}

std::string YamlNode::kind() const {
  if (is_none()) return "nothing";
  if (is_map()) return "a map";
  if (is_seq()) return "a sequence of " + std::to_string(size()) + (size() == 1 ? " item" : " items");
  if (is_string()) return "the string '" + excerpt(as_string()) + "'";
  if (is_int()) return "the integer " + std::to_string(as_int());
  if (is_real()) return "the number " + format_double(as_double());
  return "an unknown node";
}

std::string YamlNode::scalar_text() const {
  if (is_string()) return as_string();
  if (is_int()) return std::to_string(as_int());
  if (is_real()) {
    std::ostringstream os;
    os.precision(17);
    os << as_double();
    return os.str();
  }
  return {};
}

namespace {

// OpenCV's parser reports "(<line>): <what>" in the exception's function field and its own internal
// function name in the error field; only the line and the description mean something to a user.
std::string describe_parse_error(const cv::Exception& e) {
  const std::string& where = e.func;
  const auto close = where.find("): ");
  std::string what;
  if (!where.empty() && where.front() == '(' && close != std::string::npos)
    what = "line " + where.substr(1, close - 1) + ": " + where.substr(close + 3);
  else
    what = e.err;
  return "not a valid YAML file (" + excerpt(what) + ")";
}

}  // namespace

std::string read_yaml_text(const std::string& path, const std::string& label) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw FormatError(label + ": is a directory, expected a YAML file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FormatError(label + ": cannot open '" + path + "' for reading");
  std::string text;
  char buf[1 << 16];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) {
    text.append(buf, static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxYamlBytes)
      throw FormatError(label + ": larger than " + std::to_string(kMaxYamlBytes >> 20U) +
                        " MiB; not a configuration file");
  }
  if (in.bad()) throw FormatError(label + ": cannot read '" + path + "'");
  if (text.find('\0') != std::string::npos)
    throw FormatError(label + ": binary data (NUL bytes), expected a YAML text file");
  return text;
}

YamlDocument YamlDocument::open_file(const std::string& path, const std::string& label) {
  // One reader for files and text: the file is read here and parsed as text, so a file needs no
  // "%YAML:1.0" line either, and FileStorage never opens (or warns about) a path itself.
  return parse_text(read_yaml_text(path, label), label);
}

YamlDocument YamlDocument::parse_text(const std::string& text, const std::string& label) {
  // FileStorage wants the YAML directive; accept text without it (a document start may follow).
  const std::string yaml = text.rfind("%YAML", 0) == 0 ? text : "%YAML:1.0\n" + text;
  auto storage = std::make_shared<detail::YamlStorage>();
  try {
    storage->fs.open(yaml, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  } catch (const cv::Exception& e) {
    throw FormatError(label + ": " + describe_parse_error(e));
  }
  if (!storage->fs.isOpened()) throw FormatError(label + ": not a valid YAML file");
  return YamlDocument(std::move(storage));
}

YamlNode YamlDocument::root() const {
  return YamlNode(std::make_shared<const YamlNode::Impl>(YamlNode::Impl{storage_, storage_->fs.root()}));
}

YamlReader::YamlReader(std::string label, Mode mode) : label_(std::move(label)), mode_(mode) {}

void YamlReader::problem(const std::string& key, const std::string& what) {
  if (mode_ == Mode::kThrow) fail(key, what);
  problems_.push_back(key + ": " + what);
}

void YamlReader::problem(const std::string& what) {
  if (mode_ == Mode::kThrow) throw FormatError(label_ + ": " + what);
  problems_.push_back(what);
}

void YamlReader::fail(const std::string& key, const std::string& what) const {
  throw FormatError(label_ + ": " + key + ": " + what);
}

bool YamlReader::present(const YamlNode& n, const std::string& key, Need need, const char* expected) {
  if (!n.is_none()) return true;
  if (need == Need::kRequired) problem(key, std::string("missing (expected ") + expected + ")");
  return false;
}

std::optional<std::string> YamlReader::string(const YamlNode& n, const std::string& key, Need need) {
  if (!present(n, key, need, "a string")) return std::nullopt;
  if (!n.is_string()) {
    problem(key, "found " + n.kind() + ", expected a string");
    return std::nullopt;
  }
  return n.as_string();
}

std::optional<std::string> YamlReader::text(const YamlNode& n, const std::string& key, Need need) {
  if (!present(n, key, need, "a string")) return std::nullopt;
  if (n.is_int()) return std::to_string(n.as_int());
  if (!n.is_string()) {
    problem(key, "found " + n.kind() + ", expected a string");
    return std::nullopt;
  }
  return n.as_string();
}

std::optional<double> YamlReader::number(const YamlNode& n, const std::string& key, Need need, double lo,
                                         double hi) {
  if (!present(n, key, need, "a number")) return std::nullopt;
  if (!n.is_number()) {
    problem(key, "found " + n.kind() + ", expected a number");
    return std::nullopt;
  }
  const double v = n.as_double();
  if (!std::isfinite(v)) {
    problem(key, "found " + n.kind() + ", expected a finite number");
    return std::nullopt;
  }
  if (v < lo || v > hi) {
    std::ostringstream os;
    os << "value " << v << " out of range, expected " << lo << " .. " << hi;
    problem(key, os.str());
    return std::nullopt;
  }
  return v;
}

std::optional<int> YamlReader::integer(const YamlNode& n, const std::string& key, Need need) {
  if (!present(n, key, need, "an integer")) return std::nullopt;
  if (!n.is_int()) {
    problem(key, "found " + n.kind() + ", expected an integer");
    return std::nullopt;
  }
  return n.as_int();
}

std::optional<bool> YamlReader::boolean(const YamlNode& n, const std::string& key, Need need) {
  if (!present(n, key, need, "true/false (or 1/0)")) return std::nullopt;
  if (n.is_int()) {
    const int v = n.as_int();
    if (v == 0 || v == 1) return v == 1;
  }
  if (n.is_string()) {
    const std::string s = n.as_string();
    if (s == "true" || s == "yes" || s == "on") return true;
    if (s == "false" || s == "no" || s == "off") return false;
  }
  problem(key, "found " + n.kind() + ", expected true/false (or 1/0)");
  return std::nullopt;
}

std::optional<std::vector<std::string>> YamlReader::strings(const YamlNode& n, const std::string& key,
                                                            Need need) {
  if (!present(n, key, need, "a sequence of strings")) return std::nullopt;
  if (!n.is_seq()) {
    problem(key, "found " + n.kind() + ", expected a sequence of strings");
    return std::nullopt;
  }
  std::vector<std::string> out;
  bool ok = true;
  std::size_t i = 0;
  for (const YamlNode& e : n.elements()) {
    const auto s = string(e, key + "[" + std::to_string(i++) + "]", Need::kRequired);
    if (s) out.push_back(*s);
    ok = ok && s.has_value();
  }
  if (!ok) return std::nullopt;
  return out;
}

std::optional<std::vector<double>> YamlReader::numbers(const YamlNode& n, const std::string& key,
                                                       std::size_t count, Need need) {
  const std::string expected = "a sequence of " + std::to_string(count) + " numbers";
  if (!present(n, key, need, expected.c_str())) return std::nullopt;
  if (!n.is_seq() || n.size() != count) {
    problem(key, "found " + n.kind() + ", expected " + expected);
    return std::nullopt;
  }
  std::vector<double> out(count, 0.0);
  bool ok = true;
  for (std::size_t i = 0; i < count; ++i) {
    const auto v = number(n[i], key + "[" + std::to_string(i) + "]", Need::kRequired);
    if (v) out[i] = *v;
    ok = ok && v.has_value();
  }
  if (!ok) return std::nullopt;
  return out;
}

bool YamlReader::map(const YamlNode& n, const std::string& key, Need need) {
  if (!present(n, key, need, "a map")) return false;
  if (n.is_map()) return true;
  problem(key, "found " + n.kind() + ", expected a map");
  return false;
}

bool YamlReader::sequence(const YamlNode& n, const std::string& key, Need need) {
  if (!present(n, key, need, "a sequence")) return false;
  if (n.is_seq()) return true;
  problem(key, "found " + n.kind() + ", expected a sequence");
  return false;
}

namespace {

/// Edit distance with adjacent transpositions (optimal string alignment): "activites" and
/// "frist_frame" are one edit from the keys they misspell.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i)
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[a.size()][b.size()];
}

/// The allowed key closest to `name` when it is a likely typo (at most 2 edits, and fewer edits than
/// half the key's length), else "".
std::string closest_key(const std::string& name, const std::set<std::string>& allowed) {
  constexpr std::size_t kMaxTypoLength = 64;  // the table is quadratic: no suggestion for long keys
  if (name.size() > kMaxTypoLength) return {};
  std::string best;
  std::size_t best_distance = 3;
  for (const auto& a : allowed) {
    const std::size_t dist = edit_distance(name, a);
    if (dist < best_distance && 2 * dist < a.size()) {
      best = a;
      best_distance = dist;
    }
  }
  return best;
}

}  // namespace

void YamlReader::check_keys(const YamlNode& map, const std::string& key,
                            const std::set<std::string>& allowed) {
  for (const std::string& name : map.keys()) {
    if (allowed.count(name) != 0) continue;
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    const std::string guess = closest_key(name, allowed);
    const std::string shown = excerpt(name);
    problem(key.empty() ? shown : key + "." + shown,
            "unknown key (" + (guess.empty() ? "" : "did you mean '" + guess + "'? ") +
                "expected one of: " + list + ")");
  }
}

void YamlReader::throw_if_problems() const {
  if (problems_.empty()) return;
  std::string msg = label_ + ": " + std::to_string(problems_.size()) + " problem(s):";
  for (const std::string& p : problems_) msg += "\n  - " + p;
  throw FormatError(msg);
}

}  // namespace imupose::io
