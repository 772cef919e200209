# imupose_server: poseserver's config, frame assembly, calibration, loop and LCM publishing.
imupose_add_support_library(server
  SOURCES builtin_source_factories.cpp calibration.cpp cli.cpp config.cpp cpu_latency.cpp
          frame_assembler.cpp model_loader.cpp server.cpp
  PUBLIC imupose::sensors imupose::lcmtypes spdlog::spdlog
  PRIVATE imupose::io CLI11::CLI11)
