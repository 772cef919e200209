// One leave-one-take-out fold of a single activity (Section 3.5's sensor-count and training-size
// experiments): train on the other takes of (actor, activity), test on take `fold`.
#pragma once

#include <string>
#include <vector>

#include "dataset/dataset.hpp"
#include "eval/error_cell.hpp"
#include "eval/study_options.hpp"

namespace imupose::eval {

struct TakeFold {
  const dataset::Dataset* data = nullptr;
  std::string actor, activity;
  int fold = 0;           ///< index of the held-out take in takes_of(actor, activity)
  std::vector<int> cols;  ///< feature columns (the sensor layout)
  int cap = 0;            ///< training frames (even subsample)
};

struct TakeFoldResult {
  ErrorCell cell;
  std::string take;  ///< name of the held-out take
};

/// Fits the GP (and with `baselines` the three baselines) and records their errors on the held-out take.
TakeFoldResult run_take_fold(const TakeFold& f, const StudyOptions& o, bool baselines);

}  // namespace imupose::eval
