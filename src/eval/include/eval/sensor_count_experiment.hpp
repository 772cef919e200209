// Section 3.5, number of sensors: walking with the 4-, 3- and 2-sensor layouts, leave-one-take-out per
// person, on the per-person walking data and on the benchmark's walking activity.
#pragma once

#include <nlohmann/json.hpp>

#include <cstddef>
#include <string>
#include <vector>

#include "eval/study_options.hpp"
#include "eval/summaries.hpp"

namespace imupose::eval {

/// One held-out take: a leave-one-out mean hides whether one unusual take or every take is hard.
struct TakeError {
  std::string take;
  std::size_t frames = 0;
  double gp = kNan, ridge = kNan;  ///< mean Eq. 8 error over the take's frames
};
void to_json(nlohmann::json& j, const TakeError& t);
void from_json(const nlohmann::json& j, TakeError& t);

/// One (dataset, person, layout): the errors of all its folds, and per held-out take.
struct SensorCountRow {
  std::string dataset, actor;
  std::string sensors;  ///< layout name, e.g. "4"
  CellSummary errors;
  std::vector<TakeError> per_take;
};
void to_json(nlohmann::json& j, const SensorCountRow& r);
void from_json(const nlohmann::json& j, SensorCountRow& r);

/// Rows in the order person × layout, the walking dataset's persons first.
std::vector<SensorCountRow> run_sensor_count_experiment(const StudyInputs& in, const StudyOptions& o,
                                                        ProgressLog& log);

}  // namespace imupose::eval
