# imupose_eval: the experiments of the paper's Section 3 (poseeval) on in-memory datasets, their
# report (markdown, JSON, SVG), and — once the dataset builder exists — loading from manifests.
add_library(imupose_eval STATIC eval_data.cpp metrics.cpp activity_weights.cpp study.cpp study_report.cpp)
add_library(imupose::eval ALIAS imupose_eval)
target_include_directories(imupose_eval PUBLIC "${PROJECT_SOURCE_DIR}/src")
target_link_libraries(imupose_eval PUBLIC imupose::imupose nlohmann_json::nlohmann_json PRIVATE imupose_report)
imupose_set_warnings(imupose_eval)

# Loading datasets from manifests needs the io library (manifest, dataset builder, body-model YAML).
if(EXISTS "${PROJECT_SOURCE_DIR}/src/io/training_data.cpp" AND EXISTS "${PROJECT_SOURCE_DIR}/src/io/body_model_yaml.hpp"
   AND EXISTS "${PROJECT_SOURCE_DIR}/src/io/CMakeLists.txt")
  add_library(imupose_eval_data STATIC data_loader.cpp person_trainer.cpp)
  target_link_libraries(imupose_eval_data PUBLIC imupose_eval imupose_io imupose_train)
  imupose_set_warnings(imupose_eval_data)
endif()
