// The boundary of every tool: command-line parsing and the mapping of errors to messages and exit
// codes (0 ok, 2 bad input or usage, 1 internal failure). Messages pass through
// io::printable_message, so they never print raw input bytes or a long echo of input.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <optional>
#include <string>

namespace imupose::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitInternal = 1;
inline constexpr int kExitBadInput = 2;

/// Every option's default shown in --help, and --version "<tool> <version>".
void standard_options(CLI::App& app, const std::string& tool);

/// Parses the command line. Returns the code to exit with now (0 after --help or --version, 2 after
/// a usage error, printed by CLI11), or nullopt to go on.
std::optional<int> parse(CLI::App& app, int argc, const char* const* argv);

/// Runs a tool's work and maps what it throws: imupose::Error (bad input, unreadable or unwritable
/// files) → "<tool>: error: ..." and 2; NumericalError, std::bad_alloc and other exceptions → 1, the
/// latter as "<tool>: internal error" with the library's text after it.
int run_tool(const std::string& tool, const std::function<int()>& body);

/// Prints "<tool>: error: <message>" (made printable) to stderr.
void print_error(const std::string& tool, const std::string& message);

}  // namespace imupose::cli
