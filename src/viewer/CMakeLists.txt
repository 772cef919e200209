# imupose_viewer: poseview's view model, its sources (LCM subscription, lcm-logger player) and its HTTP
# server with the page assets of web/ compiled in (only those are ever served). It uses the server
# library only for the skeleton_t <-> BodySkeleton conversion poseserver publishes with.
include(ImuposeEmbedFiles)
set(viewer_web_files index.html poseview.css poseview.js)
set(viewer_assets_cpp "${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp")
imupose_embed_files("${viewer_assets_cpp}" NAMESPACE imupose::viewer FUNCTION web_assets
                    BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/web" HEADER viewer/web_assets.hpp
                    FILES ${viewer_web_files})
imupose_add_support_library(viewer
  SOURCES access_policy.cpp cli.cpp figure_model.cpp http_server.cpp lcm_datagrams.cpp lcm_follower.cpp
          log_player.cpp message_router.cpp site_state.cpp skeleton_figure.cpp snapshot_json.cpp udpm_receiver.cpp
          view_model.cpp "${viewer_assets_cpp}"
  PUBLIC imupose::lcmtypes
  PRIVATE imupose::server CppHttplib::CppHttplib nlohmann_json::nlohmann_json CLI11::CLI11)
# poseview --version
set_property(SOURCE cli.cpp APPEND PROPERTY COMPILE_DEFINITIONS IMUPOSE_VERSION="${PROJECT_VERSION}")
