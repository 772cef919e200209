# imupose_cli: what every tool's command line shares: numeric options with a documented range, the
# progress lines of long runs, the boundary that turns errors into messages and exit codes, and the
# training tools' allocator settings.
imupose_add_support_library(cli
  SOURCES batch_memory.cpp numeric_option.cpp stage_progress.cpp tool_main.cpp
  PUBLIC imupose::io CLI11::CLI11)
target_compile_definitions(imupose_cli PRIVATE IMUPOSE_VERSION="${PROJECT_VERSION}")
