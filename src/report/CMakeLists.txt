# imupose_report: self-contained SVG plots, markdown tables and a tiny XML check for poseeval's reports.
add_library(imupose_report STATIC svg_plot.cpp markdown.cpp xml_check.cpp)
add_library(imupose::report ALIAS imupose_report)
target_include_directories(imupose_report PUBLIC "${PROJECT_SOURCE_DIR}/src")
target_link_libraries(imupose_report PUBLIC imupose::imupose PRIVATE nlohmann_json::nlohmann_json)
imupose_set_warnings(imupose_report)
