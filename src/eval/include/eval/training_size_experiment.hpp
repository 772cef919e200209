// Section 3.5, training size: walking GPs trained on 25…800 frames (an even subsample of the training
// takes), leave-one-take-out per person: error and GP training time per size.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "eval/study_options.hpp"
#include "eval/summaries.hpp"

namespace imupose::eval {

struct TrainingSizeRow {
  std::string dataset, actor;
  int requested_frames = 0;
  double train_frames = kNan;  ///< mean frames used (fewer when the takes hold fewer)
  ErrorStats gp;
  double gp_fit_seconds = kNan, gp_fit_seconds_sd = kNan;
};
void to_json(nlohmann::json& j, const TrainingSizeRow& r);
void from_json(const nlohmann::json& j, TrainingSizeRow& r);

/// Rows in the order person × size. The per-person walking data when given, else the benchmark's walk.
std::vector<TrainingSizeRow> run_training_size_experiment(const StudyInputs& in, const StudyOptions& o,
                                                          ProgressLog& log);

}  // namespace imupose::eval
