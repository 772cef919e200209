#include "cli/tool_main.hpp"

#include "imupose/core/error.hpp"

#include <iostream>
#include <new>

#include "io/message_text.hpp"

namespace imupose::cli {

void standard_options(CLI::App& app, const std::string& tool) {
  app.option_defaults()->always_capture_default();
  app.set_version_flag("--version", tool + " " + IMUPOSE_VERSION);
}

std::optional<int> parse(CLI::App& app, int argc, const char* const* argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitBadInput;
  }
  return std::nullopt;
}

void print_error(const std::string& tool, const std::string& message) {
  std::cerr << tool << ": error: " << io::printable_message(message) << "\n";
}

int run_tool(const std::string& tool, const std::function<int()>& body) {
  try {
    return body();
  } catch (const NumericalError& e) {
    std::cerr << tool << ": numerical failure: " << io::printable_message(e.what()) << "\n";
    return kExitInternal;
  } catch (const Error& e) {
    print_error(tool, e.what());
    return kExitBadInput;
  } catch (const std::bad_alloc&) {
    std::cerr << tool << ": out of memory\n";
    return kExitInternal;
  } catch (const std::exception& e) {
    std::cerr << tool << ": internal error (please report it with the command line): "
              << io::printable_message(e.what()) << "\n";
    return kExitInternal;
  }
}

}  // namespace imupose::cli
