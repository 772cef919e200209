# poseserver's library in-process (no hardware, no multicast: memq:// only).
imupose_add_gtest(test_server
                  SOURCES test_body_message.cpp test_builtin_source_factories.cpp test_calibration.cpp test_config.cpp
                          test_frame_assembler.cpp test_lcm_reach.cpp test_lcm_url.cpp test_log_text.cpp
                          test_loop_wakeup.cpp test_model_loader.cpp test_realtime.cpp test_server.cpp
                          test_source_slot.cpp
                  LIBS imupose::server LABELS unit)
imupose_add_gtest(test_server_allocations SOURCES test_server_allocations.cpp LIBS imupose::server LABELS unit)
imupose_add_gtest(test_server_hid SOURCES test_server_hid.cpp LIBS imupose::hid_fake imupose::server LABELS unit)
