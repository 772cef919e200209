#include "viewer/snapshot_json.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace imupose::viewer {

namespace {

/// A JSON text written in one pass into one string: a snapshot goes out up to 60 times a second per
/// stream, and a general DOM (build the tree, then dump it) costs several times this.
class JsonText {
 public:
  std::string text;

  void key(std::string_view k) {
    separate();
    quoted(k);
    text += ':';
    fresh_ = true;
  }
  /// key: value, with value() chosen by the type (text, number, integer, boolean).
  template <typename T>
  void field(std::string_view k, const T& v) {
    key(k);
    value(v);
  }
  void value(std::string_view v) { string(v); }
  void value(double v) { number(v); }
  void value(std::int64_t v) { integer(v); }
  void value(std::int32_t v) { integer(v); }
  void value(bool v) { boolean(v); }
  void open(char c) {
    separate();
    text += c;
    fresh_ = true;
  }
  void close(char c) {
    text += c;
    fresh_ = false;
  }
  void string(std::string_view s) {
    separate();
    quoted(s);
  }
  void number(double v) {
    separate();
    if (!std::isfinite(v)) {
      text += "null";  // JSON has no NaN or infinity
      return;
    }
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    text.append(buf, r.ptr);
  }
  void integer(std::int64_t v) {
    separate();
    text += std::to_string(v);
  }
  void boolean(bool v) {
    separate();
    text += v ? "true" : "false";
  }

 private:
  void quoted(std::string_view s) {
    text += '"';
    for (char c : s) {
      const auto u = static_cast<unsigned char>(c);
      if (c == '"' || c == '\\') {
        text += '\\';
        text += c;
      } else if (u < 0x20) {
        char esc[8];
        std::snprintf(esc, sizeof esc, "\\u%04x", u);
        text += esc;
      } else {
        text += c;
      }
    }
    text += '"';
  }
  void separate() {
    if (!fresh_ && !text.empty()) text += ',';
    fresh_ = false;
  }
  bool fresh_ = true;
};

std::string class_name(const Snapshot& s, int c) {
  if (c >= 0 && static_cast<std::size_t>(c) < s.activity_names.size())
    return s.activity_names[static_cast<std::size_t>(c)];
  return c < 0 ? std::string() : "class " + std::to_string(c);
}

}  // namespace

std::string snapshot_json(const Snapshot& s) {
  JsonText j;
  j.text.reserve(1024 + 160 * s.point_names.size());
  j.open('{');
  j.field("model_id", s.model_id);
  j.field("has_pose", s.has_pose);
  j.field("seq", s.seq);
  j.field("utime", s.utime);
  j.field("pose_age_s", s.pose_age_s);
  j.key("status");
  j.open('[');
  if (s.status & imupose::pose_t::STATUS_DEGRADED) j.string("degraded");
  if (s.status & imupose::pose_t::STATUS_CALIBRATING) j.string("calibrating");
  if (s.status & imupose::pose_t::STATUS_UNCALIBRATED) j.string("uncalibrated");
  if (s.status & imupose::pose_t::STATUS_HELD) j.string("held");
  if (s.status & imupose::pose_t::STATUS_LOW_CONFIDENCE) j.string("low_confidence");
  j.close(']');
  j.field("latency_us", s.latency_us);
  j.field("pose_rate_hz", s.pose_rate_hz);
  j.key("points");
  j.open('[');
  for (std::size_t i = 0; i < s.point_names.size(); ++i) {
    j.open('{');
    j.field("name", s.point_names[i]);
    j.field("parent", i < s.point_parents.size() ? s.point_parents[i] : -1);
    if (i < s.points.size()) {
      j.key("p");
      j.open('[');
      for (int k = 0; k < 3; ++k) j.number(s.points[i][k]);
      j.close(']');
    }
    if (i < s.point_sigma_m.size()) {
      j.field("sigma_m", s.point_sigma_m[i]);
    }
    j.close('}');
  }
  j.close(']');
  j.key("activities");
  j.open('[');
  for (std::size_t a = 0; a < std::max(s.activity_names.size(), s.activity_weights.size()); ++a) {
    j.open('{');
    j.field("name", class_name(s, static_cast<int>(a)));
    j.field("weight", a < s.activity_weights.size() ? s.activity_weights[a] : 0.0);
    j.close('}');
  }
  j.close(']');
  j.field("frame_class", class_name(s, s.frame_class));
  j.field("window_class", class_name(s, s.window_class));
  j.key("sites");
  j.open('[');
  for (std::size_t k = 0; k < s.site_names.size(); ++k) {
    j.open('{');
    j.field("name", s.site_names[k]);
    j.field("state", site_state_name(k < s.site_states.size() ? s.site_states[k] : SiteState::kMissing));
    if (k < s.site_age_s.size() && s.site_age_s[k] >= 0) {
      j.field("age_s", s.site_age_s[k]);
    }
    j.close('}');
  }
  j.close(']');
  j.field("problem", s.problem);
  j.key("source");
  j.open('{');
  j.field("kind", s.source.kind);
  j.field("name", s.source.name);
  j.field("paused", s.source.paused);
  j.field("ended", s.source.ended);
  j.field("position_s", s.source.position_s);
  j.field("duration_s", s.source.duration_s);
  j.close('}');
  j.close('}');
  return std::move(j.text);
}

}  // namespace imupose::viewer
