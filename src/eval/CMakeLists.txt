# imupose_eval: the experiments of the paper's Section 3 (poseeval) and their report.
imupose_add_support_library(eval
  SOURCES activity_weights.cpp metrics.cpp study.cpp study_report.cpp
  PUBLIC imupose::train imupose::dataset nlohmann_json::nlohmann_json
  PRIVATE imupose::report)
