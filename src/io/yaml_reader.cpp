#include "io/yaml_reader.hpp"

#include <opencv2/core.hpp>

#include <cmath>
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
  if (is_string()) return "the string '" + as_string() + "'";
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

YamlDocument YamlDocument::open_file(const std::string& path, const std::string& label) {
  auto storage = std::make_shared<detail::YamlStorage>();
  try {
    storage->fs.open(path, cv::FileStorage::READ | cv::FileStorage::FORMAT_YAML);
  } catch (const cv::Exception& e) {
    throw FormatError(label + ": not a valid YAML file: " + e.what());
  }
  if (!storage->fs.isOpened()) throw FormatError(label + ": not a valid YAML file");
  return YamlDocument(std::move(storage));
}

YamlDocument YamlDocument::parse_text(const std::string& text, const std::string& label) {
  // FileStorage wants the YAML directive; accept text without it (a document start may follow).
  const std::string yaml = text.rfind("%YAML", 0) == 0 ? text : "%YAML:1.0\n" + text;
  auto storage = std::make_shared<detail::YamlStorage>();
  try {
    storage->fs.open(yaml, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  } catch (const cv::Exception& e) {
    throw FormatError(label + ": not a valid YAML file: " + e.what());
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

void YamlReader::check_keys(const YamlNode& map, const std::string& key,
                            const std::set<std::string>& allowed) {
  for (const std::string& name : map.keys()) {
    if (allowed.count(name) != 0) continue;
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    problem(key.empty() ? name : key + "." + name, "unknown key (expected one of: " + list + ")");
  }
}

void YamlReader::throw_if_problems() const {
  if (problems_.empty()) return;
  std::string msg = label_ + ": " + std::to_string(problems_.size()) + " problem(s):";
  for (const std::string& p : problems_) msg += "\n  - " + p;
  throw FormatError(msg);
}

}  // namespace imupose::io
