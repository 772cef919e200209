# imupose_server: poseserver's config, frame assembly, calibration, loop and LCM publishing.
imupose_add_support_library(server
  SOURCES body_message.cpp builtin_source_factories.cpp calibration.cpp cli.cpp config.cpp cpu_latency.cpp
          frame_assembler.cpp lcm_link.cpp lcm_reach.cpp lcm_url.cpp loop_wakeup.cpp model_loader.cpp
          huge_pages.cpp realtime.cpp realtime_config.cpp runtime.cpp server.cpp session_log.cpp
          site_states.cpp source_slot.cpp status_report.cpp
  PUBLIC imupose::sensors imupose::lcmtypes spdlog::spdlog
  PRIVATE imupose::io CLI11::CLI11)
# poseserver --version
set_property(SOURCE cli.cpp APPEND PROPERTY COMPILE_DEFINITIONS IMUPOSE_VERSION="${PROJECT_VERSION}")
