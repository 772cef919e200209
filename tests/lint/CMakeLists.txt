# Formatting is part of the test suite: CI fails on unformatted code.
find_program(CLANG_FORMAT_EXECUTABLE clang-format)
if(CLANG_FORMAT_EXECUTABLE)
  add_test(NAME lint_clang_format COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/check_format.sh" "${PROJECT_SOURCE_DIR}")
  set_tests_properties(lint_clang_format PROPERTIES LABELS "lint")
else()
  message(WARNING "clang-format not found: the formatting check is not registered (scripts/setup-deps installs it)")
endif()

# The layers of docs/architecture.md: no include from a lower layer to a higher one.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME lint_layers COMMAND Python3::Interpreter "${PROJECT_SOURCE_DIR}/scripts/check-layers" "${PROJECT_SOURCE_DIR}")
set_tests_properties(lint_layers PROPERTIES LABELS "lint")
