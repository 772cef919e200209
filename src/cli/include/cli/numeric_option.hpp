// Numeric command-line options with a documented valid range, the one way every tool declares them.
// The value is checked while the command line is parsed, before any work: out of range, not a number,
// nan or inf → CLI::ValidationError "--opt: got '<value>', expected <kind> in [min, max] <unit>", which
// the tools turn into exit 2. --help shows the range and the default. A meaningful special value is a
// word (`--max-frames all`), never a number such as -1 or 0 that would also be a plausible mistake.
#pragma once

#include <CLI/CLI.hpp>

#include <cstdint>
#include <optional>
#include <string>

namespace imupose::cli {

/// The closed range an option accepts, and its unit for --help and messages ("Hz", "s", "" ...).
struct RealRange {
  double min = 0;
  double max = 0;
  std::string unit;
};
struct IntegerRange {
  std::int64_t min = 0;
  std::int64_t max = 0;
  std::string unit;
};

/// A word accepted instead of a number, and what it means (shown in --help), e.g. {"all", "every frame"}.
struct Sentinel {
  std::string word;
  std::string meaning;
};

/// Parses `text` as a finite real number in `range`. Throws CLI::ValidationError naming `option`, the
/// value (shortened, printable) and the range; `sentinel`, when given, is named as the alternative.
double parse_real(const std::string& option, const std::string& text, const RealRange& range,
                  const Sentinel* sentinel = nullptr);
/// Parses `text` as an integer in `range` ("1e3" is the integer 1000; "1.5", nan and inf are not
/// integers). Throws CLI::ValidationError as parse_real does.
std::int64_t parse_integer(const std::string& option, const std::string& text, const IntegerRange& range,
                           const Sentinel* sentinel = nullptr);

/// A real option; the current value of `value` is the default shown in --help.
CLI::Option* add_real(CLI::App& app, const std::string& names, double& value, const RealRange& range,
                      const std::string& help);
/// A real option that also takes `sentinel.word`, stored as nullopt (also the default when `value` is).
CLI::Option* add_real(CLI::App& app, const std::string& names, std::optional<double>& value,
                      const RealRange& range, const Sentinel& sentinel, const std::string& help);

/// An integer option of any integer type; the range must fit the type.
template <class Int>
CLI::Option* add_integer(CLI::App& app, const std::string& names, Int& value, const IntegerRange& range,
                         const std::string& help);
/// An integer option that also takes `sentinel.word`, stored as nullopt.
template <class Int>
CLI::Option* add_integer(CLI::App& app, const std::string& names, std::optional<Int>& value,
                         const IntegerRange& range, const Sentinel& sentinel, const std::string& help);

namespace detail {
/// "[1, 1000] Hz" for --help.
std::string range_text(const IntegerRange& range);
/// The long name of "-n,--count": "--count".
std::string long_name(const std::string& names);
std::string sentinel_help(const Sentinel& sentinel);
/// The parser of an option with a sentinel: the word resets `value`, anything else goes to `parse`.
template <class T, class Parse>
std::function<void(const std::string&)> with_sentinel(std::optional<T>& value, const Sentinel& sentinel,
                                                      Parse parse) {
  return [&value, word = sentinel.word, parse](const std::string& text) {
    if (text == word)
      value.reset();
    else
      value = parse(text);
  };
}
CLI::Option* add_parsed(CLI::App& app, const std::string& names,
                        std::function<void(const std::string&)> parse, const std::string& help,
                        const std::string& type_name, const std::string& default_text);
}  // namespace detail

template <class Int>
CLI::Option* add_integer(CLI::App& app, const std::string& names, Int& value, const IntegerRange& range,
                         const std::string& help) {
  auto parse = [&value, range, option = detail::long_name(names)](const std::string& text) {
    value = static_cast<Int>(parse_integer(option, text, range));
  };
  return detail::add_parsed(app, names, parse, help + " range " + detail::range_text(range), "INT",
                            std::to_string(value));
}

template <class Int>
CLI::Option* add_integer(CLI::App& app, const std::string& names, std::optional<Int>& value,
                         const IntegerRange& range, const Sentinel& sentinel, const std::string& help) {
  auto parse = detail::with_sentinel(
      value, sentinel, [range, sentinel, option = detail::long_name(names)](const std::string& text) {
        return static_cast<Int>(parse_integer(option, text, range, &sentinel));
      });
  return detail::add_parsed(app, names, parse,
                            help + " range " + detail::range_text(range) + detail::sentinel_help(sentinel),
                            "INT|" + sentinel.word, value ? std::to_string(*value) : sentinel.word);
}

}  // namespace imupose::cli
