// The chronological split: per actor × activity, train on the first takes and test on the later ones
// (a later session). Beside the GP and the baselines: the same split with the ARD kernel, and
// leave-one-take-out within the first takes only (as much training data, none of the later session):
// the gap between that and the chronological error is drift across takes, the rest is less training data.
#pragma once

#include <nlohmann/json.hpp>

#include <map>
#include <string>

#include "eval/study_options.hpp"
#include "eval/summaries.hpp"

namespace imupose::eval {

struct ChronologicalCell {
  CellSummary errors;             ///< GP and baselines on the later takes
  ErrorStats gp_ard;              ///< ARD GP on the later takes
  ErrorStats gp_loo_first_takes;  ///< GP, leave-one-take-out within the first takes
};
void to_json(nlohmann::json& j, const ChronologicalCell& c);
void from_json(const nlohmann::json& j, ChronologicalCell& c);

struct ChronologicalResult {
  int train_takes = 0;
  std::map<std::string, std::map<std::string, ChronologicalCell>> cells;  ///< [actor][activity]
  CellSummary overall;                                                    ///< all test frames
  MethodMeans mean_of_cells;
  ErrorStats gp_ard_mean_of_cells, gp_loo_first_takes_mean_of_cells;
};
void to_json(nlohmann::json& j, const ChronologicalResult& r);
void from_json(const nlohmann::json& j, ChronologicalResult& r);

ChronologicalResult run_chronological_experiment(const StudyInputs& in, const StudyOptions& o,
                                                 ProgressLog& log);

}  // namespace imupose::eval
