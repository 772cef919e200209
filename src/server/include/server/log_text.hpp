// Text from elsewhere (an exception's message, a device's reason) inside one log event's quoted
// field. The log is one event per line, `event key=value ...`, for journald and for tools that split
// on lines: a message that carries a line break (a YAML file's list of problems, a library's text
// that ends in a newline) must not become two events.
#pragma once

#include <string>

namespace imupose::server {

/// `text` on one line: line breaks become " | " (a trailing one is dropped), other control bytes a
/// space, double quotes single ones (the field is written inside "..."); at most kMaxLogText bytes.
inline std::string one_line(const std::string& text) {
  constexpr std::size_t kMaxLogText = 1000;
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size() && out.size() < kMaxLogText; ++i) {
    const char c = text[i];
    if (c == '\n' || c == '\r') {
      while (i + 1 < text.size() && (text[i + 1] == '\n' || text[i + 1] == '\r')) ++i;
      if (i + 1 < text.size()) out += " | ";
    } else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      out += ' ';
    } else {
      out += c == '"' ? '\'' : c;
    }
  }
  if (out.size() >= kMaxLogText) out += "...";
  return out;
}

}  // namespace imupose::server
