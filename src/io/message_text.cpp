#include "io/message_text.hpp"

#include <cstdio>

namespace imupose::io {
namespace {

// Length of the valid UTF-8 sequence starting at text[i] (multi-byte only), or 0.
std::size_t utf8_sequence_length(std::string_view text, std::size_t i) {
  const auto lead = static_cast<unsigned char>(text[i]);
  std::size_t n = 0;
  if (lead >= 0xC2 && lead <= 0xDF)
    n = 2;
  else if (lead >= 0xE0 && lead <= 0xEF)
    n = 3;
  else if (lead >= 0xF0 && lead <= 0xF4)
    n = 4;
  else
    return 0;
  if (i + n > text.size()) return 0;
  for (std::size_t k = 1; k < n; ++k)
    if ((static_cast<unsigned char>(text[i + k]) & 0xC0) != 0x80) return 0;
  return n;
}

void append_escaped(std::string& out, unsigned char byte) {
  char buf[5];
  std::snprintf(buf, sizeof buf, "\\x%02x", byte);
  out += buf;
}

// Appends `text` with unprintable bytes escaped, until the output has grown by `max_out` characters;
// returns the number of input bytes consumed. `keep_layout` keeps newlines and tabs.
std::size_t append_printable(std::string& out, std::string_view text, bool keep_layout,
                             std::size_t max_out = std::string::npos) {
  const std::size_t start = out.size();
  std::size_t i = 0;
  while (i < text.size() && out.size() - start < max_out) {
    const auto c = static_cast<unsigned char>(text[i]);
    if ((c >= 0x20 && c < 0x7F) || (keep_layout && (c == '\n' || c == '\t'))) {
      out += static_cast<char>(c);
      ++i;
    } else if (const std::size_t n = c >= 0x80 ? utf8_sequence_length(text, i) : 0; n > 0) {
      out.append(text.substr(i, n));
      i += n;
    } else {
      append_escaped(out, c);
      ++i;
    }
  }
  return i;
}

// Text of which more than a tenth is neither printable nor UTF-8 is binary: quoting it helps no one.
bool looks_binary(std::string_view text) {
  const std::string_view head = text.substr(0, 4 * kMaxExcerptBytes);
  std::size_t odd = 0;
  for (std::size_t i = 0; i < head.size(); ++i) {
    const auto c = static_cast<unsigned char>(head[i]);
    if (c >= 0x80) {
      const std::size_t n = utf8_sequence_length(head, i);
      if (n == 0)
        ++odd;
      else
        i += n - 1;
    } else if (c < 0x20 && c != '\n' && c != '\t' && c != '\r') {
      ++odd;
    }
  }
  return odd > 2 && odd * 10 > head.size();
}

std::string size_note(std::size_t bytes) {
  return "... (" + std::to_string(bytes) + " bytes)";
}

}  // namespace

std::string excerpt(std::string_view text, std::size_t max_bytes) {
  if (looks_binary(text)) return "(binary data, " + std::to_string(text.size()) + " bytes)";
  std::string out;
  const std::size_t used = append_printable(out, text, false, max_bytes);
  if (used < text.size()) out += size_note(text.size());
  return out;
}

std::string printable_message(std::string_view message) {
  // Beyond this the message is an echo of input whatever its quotes say (binary has many of them).
  constexpr std::size_t kMaxMessage = 32 * kMaxExcerptBytes;
  std::string out;
  std::size_t i = 0;
  while (i < message.size()) {
    if (out.size() > kMaxMessage) {
      out += size_note(message.size());
      return out;
    }
    const std::size_t open = message.find('\'', i);
    if (open == std::string_view::npos) break;
    const std::size_t close = message.find('\'', open + 1);
    if (close == std::string_view::npos) break;
    append_printable(out, message.substr(i, open + 1 - i), true, kMaxMessage);
    // An excerpt made where the input was read ("..." and its size) is kept as it is.
    const std::string_view quoted = message.substr(open + 1, close - open - 1);
    if (quoted.size() <= 2 * kMaxExcerptBytes && !looks_binary(quoted))
      append_printable(out, quoted, false);
    else
      out += excerpt(quoted);
    out += '\'';
    i = close + 1;
  }
  // An unbalanced quote or plain text: still bounded, as a library may echo input without quotes.
  const std::string_view rest = message.substr(i);
  if (looks_binary(rest)) {
    out += "(binary data, " + std::to_string(rest.size()) + " bytes)";
  } else if (append_printable(out, rest, true, 16 * kMaxExcerptBytes) < rest.size()) {
    out += size_note(rest.size());
  }
  return out;
}

}  // namespace imupose::io
