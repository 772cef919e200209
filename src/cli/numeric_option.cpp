#include "cli/numeric_option.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "io/message_text.hpp"

namespace imupose::cli {
namespace {

// Shortest text that reads back as v (the ranges in --help and messages are printed with it).
std::string number_text(double v) {
  if (std::floor(v) == v && std::abs(v) < 1e15) return std::to_string(static_cast<long long>(v));
  char buf[64];
  for (int digits = 1; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

std::string with_unit(const std::string& text, const std::string& unit) {
  return unit.empty() ? text : text + " " + unit;
}

std::string real_range_text(const RealRange& r) {
  return with_unit("[" + number_text(r.min) + ", " + number_text(r.max) + "]", r.unit);
}

[[noreturn]] void reject(const std::string& option, const std::string& text, const std::string& kind,
                         const std::string& range, const Sentinel* sentinel) {
  std::string expected = "expected " + kind + " in " + range;
  if (sentinel != nullptr) expected += ", or '" + sentinel->word + "' (" + sentinel->meaning + ")";
  throw CLI::ValidationError(option, "got '" + io::excerpt(text) + "', " + expected);
}

// The whole of `text` as a double (strtod syntax: "1e7", "0x10", "nan", "inf"), or nullopt.
std::optional<double> whole_double(const std::string& text) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size()) return std::nullopt;
  return v;
}

}  // namespace

double parse_real(const std::string& option, const std::string& text, const RealRange& range,
                  const Sentinel* sentinel) {
  const auto v = whole_double(text);
  // Overflowing text ("1e999") reads as inf: out of range, like nan.
  if (!v || !std::isfinite(*v) || *v < range.min || *v > range.max)
    reject(option, text, "a number", real_range_text(range), sentinel);
  return *v;
}

std::int64_t parse_integer(const std::string& option, const std::string& text, const IntegerRange& range,
                           const Sentinel* sentinel) {
  std::int64_t n = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), n);
  if (text.empty() || ec != std::errc() || ptr != text.data() + text.size()) {
    // "1e9" is an integer written as a real; anything else that is not an integer is rejected with
    // the same range, so a user sees at once what would be accepted.
    const auto v = whole_double(text);
    if (!v || !std::isfinite(*v) || std::floor(*v) != *v || *v < static_cast<double>(range.min) ||
        *v > static_cast<double>(range.max))
      reject(option, text, "an integer", detail::range_text(range), sentinel);
    n = static_cast<std::int64_t>(*v);
  }
  if (n < range.min || n > range.max) reject(option, text, "an integer", detail::range_text(range), sentinel);
  return n;
}

CLI::Option* add_real(CLI::App& app, const std::string& names, double& value, const RealRange& range,
                      const std::string& help) {
  auto parse = [&value, range, option = detail::long_name(names)](const std::string& text) {
    value = parse_real(option, text, range);
  };
  return detail::add_parsed(app, names, parse, help + " range " + real_range_text(range), "FLOAT",
                            number_text(value));
}

CLI::Option* add_real(CLI::App& app, const std::string& names, std::optional<double>& value,
                      const RealRange& range, const Sentinel& sentinel, const std::string& help) {
  auto parse = detail::with_sentinel(
      value, sentinel, [range, sentinel, option = detail::long_name(names)](const std::string& text) {
        return parse_real(option, text, range, &sentinel);
      });
  return detail::add_parsed(app, names, parse,
                            help + " range " + real_range_text(range) + detail::sentinel_help(sentinel),
                            "FLOAT|" + sentinel.word, value ? number_text(*value) : sentinel.word);
}

namespace detail {

std::string range_text(const IntegerRange& r) {
  return with_unit("[" + std::to_string(r.min) + ", " + std::to_string(r.max) + "]", r.unit);
}

std::string long_name(const std::string& names) {
  std::string best;
  for (const auto& n : CLI::detail::split(names, ',')) {
    const std::string name = CLI::detail::trim_copy(n);
    if (name.rfind("--", 0) == 0 || best.empty()) best = name;
  }
  return best;
}

std::string sentinel_help(const Sentinel& sentinel) {
  return ", or " + sentinel.word + " (" + sentinel.meaning + ")";
}

CLI::Option* add_parsed(CLI::App& app, const std::string& names,
                        std::function<void(const std::string&)> parse, const std::string& help,
                        const std::string& type_name, const std::string& default_text) {
  CLI::Option* opt = app.add_option_function<std::string>(names, std::move(parse), help);
  opt->type_name(type_name);
  opt->default_str(default_text);
  return opt;
}

}  // namespace detail
}  // namespace imupose::cli
