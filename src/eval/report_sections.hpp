// The pieces of poseeval's report (study_report.hpp), each rendered from the typed results: markdown
// sections and SVG plots. Private to the eval library.
#pragma once

#include <string>

#include "eval/study.hpp"

namespace imupose::eval::report_sections {

// Reference numbers: a reference implementation of the paper's method on this data (scikit-learn GP +
// SVC, 1° white noise), against which the report sets ours; the paper's own are on other activities.
constexpr double kRefKnownMean = 1.7, kRefMeanPose = 5.4, kRefSvm = 0.94, kRefCombinedCorrect = 0.94,
                 kRefCombinedError = 1.8, kRefCombinedOracle = 1.6;

std::string header(const StudyResult& s);
std::string known_activity(const StudyResult& s);
std::string classification(const StudyResult& s);
std::string combined(const StudyResult& s);
std::string sensors(const StudyResult& s);
std::string training_size(const StudyResult& s);
std::string chronological(const StudyResult& s);
std::string calibration(const StudyResult& s);

// SVG plots; empty when the result holds nothing to plot.
std::string plot_known_activity(const KnownActivityResult& k);
std::string plot_confusion(const ClassificationResult& c);
std::string plot_window_weights(const CombinedResult& c, const std::vector<std::string>& activities);
std::string plot_window_error(const CombinedResult& c);
std::string plot_traces(const CombinedResult& c);
/// Fig. 4 skeletons at the frames marked in plot_traces(): estimate red, ground truth blue, front and
/// side views; empty without snapshots.
std::string plot_skeletons(const CombinedResult& c);
std::string plot_sensors(const std::vector<SensorCountRow>& rows);
/// Reliability diagram: observed vs nominal coverage of the central Gaussian interval, one line per
/// uncertainty variant, the diagonal = calibrated.
std::string plot_calibration(const CalibrationResult& c);
std::string plot_training_size(const std::vector<TrainingSizeRow>& rows);

}  // namespace imupose::eval::report_sections
