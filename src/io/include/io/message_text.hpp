// Text from input files in error messages: a message quotes at most a short excerpt of the offending
// input and never prints raw binary, so a 20 MB cell or a binary file given as text cannot flood a
// terminal or a log with bytes no one can read.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace imupose::io {

/// The longest excerpt of input a message quotes [bytes].
inline constexpr std::size_t kMaxExcerptBytes = 80;

/// `text` made printable and short: control bytes and bytes that are not valid UTF-8 become \xNN,
/// and the result is cut after about `max_bytes` characters with "... (N bytes)" appended. Text that
/// is mostly not printable becomes "(binary data, N bytes)".
std::string excerpt(std::string_view text, std::size_t max_bytes = kMaxExcerptBytes);

/// A whole message made safe to print at a tool's boundary: as excerpt() but without a length limit
/// for the message's own words: every single-quoted part (an echo of input) is shortened by excerpt(),
/// unquoted text after the last quote to 16 excerpts, and the whole to about 32. Newlines and tabs
/// are kept.
std::string printable_message(std::string_view message);

}  // namespace imupose::io
