# imupose_report: self-contained SVG plots, markdown tables and a small XML well-formedness check.
imupose_add_support_library(report
  SOURCES svg_plot.cpp markdown.cpp xml_check.cpp
  PUBLIC imupose::io
  PRIVATE nlohmann_json::nlohmann_json)
