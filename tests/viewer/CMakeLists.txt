# poseview's library in-process: view model, site states, access rules, the log player on files it
# writes, the figure of a published body, and the HTTP server on a loopback port the kernel picks (no
# multicast: nothing uses LCM).
imupose_add_gtest(test_viewer
                  SOURCES test_access_policy.cpp test_cli.cpp test_figure_model.cpp test_http_server.cpp test_lcm_datagrams.cpp
                          test_log_player.cpp test_site_state.cpp test_skeleton_figure.cpp test_view_model.cpp
                  LIBS imupose::viewer imupose::server CppHttplib::CppHttplib nlohmann_json::nlohmann_json LABELS unit)
