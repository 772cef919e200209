# imupose_eval: the experiments of the paper's Section 3 (poseeval), one file each with a typed result,
# the fold machinery they share, and the report rendered from the results.
imupose_add_support_library(eval
  SOURCES activity_weights.cpp metrics.cpp summaries.cpp error_cell.cpp method_fits.cpp take_fold.cpp
          activity_fold.cpp calibration.cpp combined_sequence.cpp activity_experiment.cpp sensor_count_experiment.cpp
          training_size_experiment.cpp chronological_experiment.cpp study.cpp
          report_markdown.cpp report_plots.cpp study_report.cpp
  PUBLIC imupose::train imupose::dataset nlohmann_json::nlohmann_json
  PRIVATE imupose::report)
