// Implementation of the BVH reader/writer declared in imupose/motion/bvh.hpp, which includes this file
// at its end; the include below makes this header compile on its own as well (#pragma once on both
// stops the cycle).
//
// Speed: the file is parsed from one buffer with a hand-written tokenizer and std::from_chars (no
// iostream per value, no locale), so a 600-frame, 96-channel CMU file (~360 kB) parses in about a
// millisecond (tests/bench/bench_bvh.cpp).
#pragma once

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "imupose/core/angles.hpp"
#include "imupose/core/error.hpp"
#include "imupose/motion/bvh.hpp"

namespace imupose {
namespace detail {

inline constexpr double kBvhDegToRad = kPi / 180.0;
inline constexpr int kBvhMaxJoints = 100000;
inline constexpr int kBvhMaxChannelsPerJoint = 64;

inline bool bvh_is_space(char c) noexcept {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
}

inline bool bvh_iequals(std::string_view a, std::string_view b) noexcept {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i]))) {
      return false;
    }
  }
  return true;
}

/// Parses one finite double from exactly the characters of `tok` (optional leading '+'). Returns
/// false on anything else (empty, trailing garbage, NaN/Inf, out of range).
inline bool bvh_parse_double(std::string_view tok, double& out) noexcept {
  const char* b = tok.data();
  const char* e = tok.data() + tok.size();
  if (b != e && *b == '+') ++b;
  if (b == e) return false;
  const auto res = std::from_chars(b, e, out, std::chars_format::general);
  if (res.ec != std::errc() || res.ptr != e) return false;
  return std::isfinite(out);
}

/// Token stream over the HIERARCHY part with line tracking.
class BvhTokenizer {
 public:
  BvhTokenizer(std::string_view text, const std::string& source) : text_(text), source_(source) {}

  /// Skips whitespace; returns false at end of input.
  bool skip_space() noexcept {
    while (pos_ < text_.size() && bvh_is_space(text_[pos_])) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
    return pos_ < text_.size();
  }
  /// Next whitespace-delimited token; empty at end of input. Braces are tokens of their own.
  std::string_view next() noexcept {
    if (!skip_space()) return {};
    token_line_ = line_;
    const std::size_t start = pos_;
    if (text_[pos_] == '{' || text_[pos_] == '}') {
      ++pos_;
      return text_.substr(start, 1);
    }
    while (pos_ < text_.size() && !bvh_is_space(text_[pos_]) && text_[pos_] != '{' && text_[pos_] != '}')
      ++pos_;
    return text_.substr(start, pos_ - start);
  }
  std::string_view peek() noexcept {
    const std::size_t p = pos_;
    const int l = line_;
    const std::string_view t = next();
    pos_ = p;
    line_ = l;
    return t;
  }
  /// Rest of the current line after the last token (trimmed), consuming it; used for joint names,
  /// which may contain spaces. Stops before a '{' on the same line.
  std::string_view rest_of_line() noexcept {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t')) ++pos_;
    token_line_ = line_;
    const std::size_t start = pos_;
    while (pos_ < text_.size() && text_[pos_] != '\n' && text_[pos_] != '\r' && text_[pos_] != '{') ++pos_;
    std::size_t end = pos_;
    while (end > start && (text_[end - 1] == ' ' || text_[end - 1] == '\t')) --end;
    return text_.substr(start, end - start);
  }
  double number(const char* what) {
    const std::string_view t = next();
    double v = 0.0;
    if (t.empty()) fail(std::string("unexpected end of file; expected ") + what);
    if (!bvh_parse_double(t, v)) fail("'" + std::string(t) + "' is not a finite number; expected " + what);
    return v;
  }
  void expect(std::string_view word, const char* context) {
    const std::string_view t = next();
    if (!bvh_iequals(t, word)) {
      fail((t.empty() ? std::string("unexpected end of file") : "found '" + std::string(t) + "'") +
           "; expected '" + std::string(word) + "' " + context);
    }
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw FormatError(source_ + ":" + std::to_string(token_line_) + ": " + what);
  }
  int line() const noexcept { return line_; }
  std::size_t pos() const noexcept { return pos_; }

 private:
  std::string_view text_;
  const std::string& source_;
  std::size_t pos_ = 0;
  int line_ = 1;
  int token_line_ = 1;
};

inline bool bvh_parse_channel(std::string_view t, ChannelType& out) noexcept {
  constexpr std::string_view kNames[] = {"Xposition", "Yposition", "Zposition",
                                         "Xrotation", "Yrotation", "Zrotation"};
  for (int i = 0; i < 6; ++i) {
    if (bvh_iequals(t, kNames[i])) {
      out = static_cast<ChannelType>(i);
      return true;
    }
  }
  return false;
}

inline Eigen::Vector3d bvh_read_offset(BvhTokenizer& tok) {
  tok.expect("OFFSET", "(a joint block starts with OFFSET x y z)");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) v[i] = tok.number("an OFFSET coordinate");
  return v;
}

/// Parses "{ OFFSET ... CHANNELS ... (JOINT ... | End Site {...})* }" after a ROOT/JOINT name.
inline void bvh_parse_joint_body(BvhTokenizer& tok, Skeleton& skel, Joint joint, int depth) {
  if (depth > 1000) tok.fail("hierarchy nested deeper than 1000 joints");
  tok.expect("{", "after the joint name");
  joint.offset = bvh_read_offset(tok);
  if (bvh_iequals(tok.peek(), "CHANNELS")) {
    tok.next();
    const double n = tok.number("the channel count");
    if (n < 0 || n > kBvhMaxChannelsPerJoint || n != std::floor(n)) {
      tok.fail("channel count " + std::to_string(n) + " is not an integer in 0.." +
               std::to_string(kBvhMaxChannelsPerJoint));
    }
    bool seen_pos[3] = {false, false, false};
    for (int i = 0; i < static_cast<int>(n); ++i) {
      const std::string_view t = tok.next();
      ChannelType c{};
      if (t.empty()) tok.fail("unexpected end of file in CHANNELS; expected a channel name");
      if (!bvh_parse_channel(t, c)) {
        tok.fail("unknown channel '" + std::string(t) +
                 "'; expected Xposition, Yposition, Zposition, Xrotation, Yrotation or Zrotation");
      }
      if (is_position(c)) {
        if (seen_pos[channel_axis(c)]) tok.fail("channel '" + std::string(t) + "' listed twice");
        seen_pos[channel_axis(c)] = true;
      }
      joint.channels.push_back(c);
    }
  }
  if (skel.num_joints() >= kBvhMaxJoints) tok.fail("more than " + std::to_string(kBvhMaxJoints) + " joints");
  const std::string name = joint.name;
  int index = -1;
  try {
    index = skel.add_joint(std::move(joint));
  } catch (const InvalidArgument&) {
    tok.fail("duplicate joint name '" + name + "'; joint names must be unique");
  }
  while (true) {
    const std::string_view t = tok.next();
    if (t == "}") return;
    if (t.empty())
      tok.fail("unexpected end of file inside joint '" + name + "'; expected '}' (unbalanced braces)");
    if (bvh_iequals(t, "JOINT")) {
      Joint child;
      child.name = std::string(tok.rest_of_line());
      if (child.name.empty()) tok.fail("JOINT without a name");
      child.parent = index;
      bvh_parse_joint_body(tok, skel, std::move(child), depth + 1);
    } else if (bvh_iequals(t, "End")) {
      tok.expect("Site", "after 'End'");
      tok.expect("{", "after 'End Site'");
      const Eigen::Vector3d e = bvh_read_offset(tok);
      tok.expect("}", "closing the End Site block (unbalanced braces)");
      skel.add_end_site(index, e);
    } else if (bvh_iequals(t, "MOTION")) {
      tok.fail("found 'MOTION' inside joint '" + name +
               "' (unbalanced braces: a '}' is missing); expected JOINT, End Site or '}'");
    } else {
      tok.fail("found '" + std::string(t) + "' in joint '" + name + "'; expected JOINT, End Site or '}'");
    }
  }
}

}  // namespace detail

inline Motion read_bvh(std::string_view text, const std::string& source, const BvhOptions& options) {
  if (!(options.length_scale > 0.0) || !std::isfinite(options.length_scale)) {
    throw InvalidArgument("read_bvh(" + source + "): length_scale must be a positive number");
  }
  Motion m;
  m.source = source;
  if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // UTF-8 BOM
  detail::BvhTokenizer tok(text, source);
  tok.expect("HIERARCHY", "at the start of a BVH file");
  Skeleton skel;
  while (true) {
    const std::string_view t = tok.next();
    if (detail::bvh_iequals(t, "ROOT")) {
      Joint root;
      root.name = std::string(tok.rest_of_line());
      if (root.name.empty()) tok.fail("ROOT without a name");
      detail::bvh_parse_joint_body(tok, skel, std::move(root), 0);
    } else if (detail::bvh_iequals(t, "MOTION")) {
      break;
    } else if (t.empty()) {
      tok.fail("unexpected end of file; expected MOTION after the hierarchy");
    } else if (t == "}") {
      tok.fail("unexpected '}' (unbalanced braces); expected ROOT or MOTION");
    } else {
      tok.fail("found '" + std::string(t) + "'; expected ROOT or MOTION");
    }
  }
  if (skel.num_joints() == 0) tok.fail("no ROOT joint before MOTION");
  if (skel.num_channels() == 0) tok.fail("the hierarchy declares no channels; expected at least one");
  tok.expect("Frames:", "after MOTION");
  const double declared_d = tok.number("the frame count after 'Frames:'");
  if (declared_d < 0 || declared_d > 1e9 || declared_d != std::floor(declared_d)) {
    tok.fail("frame count " + std::to_string(declared_d) + " is not a non-negative integer");
  }
  const auto declared = static_cast<Eigen::Index>(declared_d);
  tok.expect("Frame", "after the frame count ('Frame Time: seconds')");
  tok.expect("Time:", "after 'Frame'");
  const double frame_time = tok.number("the frame time in seconds");
  if (!(frame_time > 0.0)) tok.fail("frame time " + std::to_string(frame_time) + " s; expected > 0");

  // Motion lines: one frame per non-blank line.
  const Eigen::Index nc = skel.num_channels();
  std::size_t pos = tok.pos();
  int line = tok.line();
  // Skip the rest of the Frame Time line.
  while (pos < text.size() && text[pos] != '\n') {
    if (!detail::bvh_is_space(text[pos])) {
      throw FormatError(source + ":" + std::to_string(line) + ": unexpected text after the frame time");
    }
    ++pos;
  }
  // Never trust the declared count for the allocation: each value needs at least two bytes.
  const std::size_t remaining = text.size() - std::min(pos, text.size());
  const Eigen::Index cap = static_cast<Eigen::Index>(remaining / (2 * static_cast<std::size_t>(nc)) + 1);
  Motion::Frames frames(std::min(declared, cap), nc);
  Eigen::Index nf = 0;
  const double deg = detail::kBvhDegToRad;
  std::vector<char> is_rot(static_cast<std::size_t>(nc), 0);
  for (const Joint& j : skel.joints()) {
    for (int c = 0; c < j.num_channels(); ++c) {
      is_rot[static_cast<std::size_t>(j.first_channel) + static_cast<std::size_t>(c)] =
          is_rotation(j.channels[static_cast<std::size_t>(c)]);
    }
  }
  while (pos < text.size()) {
    ++pos;  // the '\n'
    ++line;
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string_view::npos) eol = text.size();
    const std::string_view row = text.substr(pos, eol - pos);
    std::size_t p = 0;
    Eigen::Index count = 0;
    bool blank = true;
    while (true) {
      while (p < row.size() && detail::bvh_is_space(row[p])) ++p;
      if (p >= row.size()) break;
      blank = false;
      std::size_t q = p;
      while (q < row.size() && !detail::bvh_is_space(row[q])) ++q;
      const std::string_view t = row.substr(p, q - p);
      double v = 0.0;
      if (!detail::bvh_parse_double(t, v)) {
        throw FormatError(source + ":" + std::to_string(line) + ": '" + std::string(t.substr(0, 40)) +
                          "' is not a finite number; expected " + std::to_string(nc) + " channel values");
      }
      if (count < nc) {
        if (nf >= declared) {
          throw FormatError(source + ":" + std::to_string(line) + ": more frames than the " +
                            std::to_string(declared) + " declared by 'Frames:'");
        }
        if (nf >= frames.rows())
          frames.conservativeResize(std::min<Eigen::Index>(declared, 2 * frames.rows() + 16), nc);
        const auto uc = static_cast<std::size_t>(count);
        frames(nf, count) = is_rot[uc] ? v * deg : v * options.length_scale;
      }
      ++count;
      p = q;
    }
    if (!blank) {
      if (count != nc) {
        throw FormatError(source + ":" + std::to_string(line) + ": motion line has " + std::to_string(count) +
                          " values; expected " + std::to_string(nc) + " (one per channel)");
      }
      ++nf;
    }
    pos = eol;
  }
  if (nf != declared) {
    throw FormatError(source + ":" + std::to_string(line) + ": 'Frames: " + std::to_string(declared) +
                      "' declared but " + std::to_string(nf) + " frame lines present");
  }
  frames.conservativeResize(nf, nc);
  skel.scale_lengths(options.length_scale);
  m.skeleton = std::move(skel);
  m.frames = std::move(frames);
  m.frame_time = frame_time;
  m.length_scale = options.length_scale;
  return m;
}

inline Motion read_bvh(std::istream& in, const std::string& source, const BvhOptions& options) {
  // Chunked read (istreambuf_iterator trips GCC 12's -Wnull-dereference).
  std::string text;
  char buf[1 << 16];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) text.append(buf, static_cast<std::size_t>(in.gcount()));
  if (in.bad()) throw Error(source + ": read error");
  return read_bvh(std::string_view(text), source, options);
}

inline Motion load_bvh(const std::filesystem::path& path, const BvhOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path.string() + ": cannot open BVH file for reading");
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(0, std::ios::beg);
  std::string text;
  if (size > 0) {
    text.resize(static_cast<std::size_t>(size));
    in.read(text.data(), size);
    if (!in) throw Error(path.string() + ": read error");
  }
  return read_bvh(std::string_view(text), path.string(), options);
}

namespace detail {
inline void bvh_write_joint(std::ostringstream& os, const Motion& m, int j, int depth, int digits) {
  const Joint& joint = m.skeleton.joint(j);
  const std::string ind(static_cast<std::size_t>(depth), '\t');
  const double inv = 1.0 / m.length_scale;
  os << ind << (joint.parent < 0 ? "ROOT " : "JOINT ") << joint.name << "\n" << ind << "{\n";
  os.precision(digits);
  os << ind << "\tOFFSET " << joint.offset.x() * inv << ' ' << joint.offset.y() * inv << ' '
     << joint.offset.z() * inv << "\n";
  os << ind << "\tCHANNELS " << joint.num_channels();
  for (ChannelType c : joint.channels) os << ' ' << channel_name(c);
  os << "\n";
  for (int child : joint.children) bvh_write_joint(os, m, child, depth + 1, digits);
  for (const Eigen::Vector3d& e : joint.end_sites) {
    os << ind << "\tEnd Site\n"
       << ind << "\t{\n"
       << ind << "\t\tOFFSET " << e.x() * inv << ' ' << e.y() * inv << ' ' << e.z() * inv << "\n"
       << ind << "\t}\n";
  }
  os << ind << "}\n";
}
}  // namespace detail

inline std::string write_bvh(const Motion& m, int digits) {
  std::ostringstream os;
  os.imbue(std::locale::classic());
  os << "HIERARCHY\n";
  for (int j = 0; j < m.skeleton.num_joints(); ++j) {
    if (m.skeleton.joint(j).parent < 0) detail::bvh_write_joint(os, m, j, 0, digits);
  }
  os.precision(digits);
  os << "MOTION\nFrames: " << m.num_frames() << "\nFrame Time: " << m.frame_time << "\n";
  std::vector<double> factor(static_cast<std::size_t>(m.skeleton.num_channels()), 1.0 / m.length_scale);
  for (const Joint& j : m.skeleton.joints()) {
    for (int c = 0; c < j.num_channels(); ++c) {
      if (is_rotation(j.channels[static_cast<std::size_t>(c)])) {
        factor[static_cast<std::size_t>(j.first_channel) + static_cast<std::size_t>(c)] =
            1.0 / detail::kBvhDegToRad;
      }
    }
  }
  for (Eigen::Index f = 0; f < m.frames.rows(); ++f) {
    for (Eigen::Index c = 0; c < m.frames.cols(); ++c) {
      if (c) os << ' ';
      os << m.frames(f, c) * factor[static_cast<std::size_t>(c)];
    }
    os << "\n";
  }
  return os.str();
}

}  // namespace imupose
