# poseserver unit/integration tests (support libraries; no hardware, no multicast: memq:// only).
if(NOT TARGET imupose_server)
  return()
endif()
imupose_add_gtest(test_server_rvc_parser SOURCES test_rvc_parser.cpp LABELS unit)
imupose_add_gtest(test_server_transports SOURCES test_transports.cpp LIBS imupose::sensors util LABELS unit)
imupose_add_gtest(test_server_core SOURCES test_config.cpp test_frames.cpp test_server_lcm.cpp test_model_loader.cpp
                  LIBS imupose::server LABELS unit)
