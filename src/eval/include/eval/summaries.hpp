// The numbers every experiment reports, as plain structs with their JSON form (report.json): an error
// summary (mean ± s.d. of Eq. 8 over frames), one cell of errors per method, and a confusion matrix.
// Non-finite numbers are written as JSON null and read back as NaN, so report.json stays valid JSON and
// `poseeval --render` reproduces the report from it.
#pragma once

#include <nlohmann/json.hpp>

#include <cstddef>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "eval/metrics.hpp"

namespace imupose::eval {

inline constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

/// `v`, or null when it is not finite.
nlohmann::json number_json(double v);
/// j[key] as a double; NaN when the key is absent or not a number.
double number_at(const nlohmann::json& j, const char* key);
/// j[key] as a string; `fallback` when the key is absent or not a string.
std::string string_at(const nlohmann::json& j, const char* key, const std::string& fallback = {});
/// j[key] converted to T; `fallback` when the key is absent or null. (Instead of json::value(), whose
/// inlined lookup trips GCC's -Wnull-dereference.)
template <class T>
T value_at(const nlohmann::json& j, const char* key, T fallback) {
  const auto it = j.find(key);
  return it == j.end() || it->is_null() ? fallback : it->template get<T>();
}

/// Mean ± s.d. over `frames` values (errors in degrees, or per-cell means).
struct ErrorStats {
  double mean = kNan;
  double sd = kNan;
  std::size_t frames = 0;

  static ErrorStats of(const Stats& s) { return {s.mean(), s.sd(), s.count()}; }
};
void to_json(nlohmann::json& j, const ErrorStats& s);
void from_json(const nlohmann::json& j, ErrorStats& s);

/// Errors of the four methods on one cell of folds (an actor × activity, an activity, all of them).
/// A method that was not run on the cell is absent.
struct CellSummary {
  std::optional<ErrorStats> gp, mean_pose, nn, ridge;
  double gp_over_mean_pose = kNan;              ///< the paper's comparison with the mean pose
  std::map<std::string, ErrorStats> gp_chains;  ///< GP error per kinematic chain
  double gp_fit_seconds = kNan;                 ///< mean GP training time (θ optimisation included)
  double train_frames = kNan;                   ///< mean training frames per fit
};
void to_json(nlohmann::json& j, const CellSummary& c);
void from_json(const nlohmann::json& j, CellSummary& c);

/// Mean over cells of each method's cell mean (the paper's "mean over activities and actors").
struct MethodMeans {
  ErrorStats gp, mean_pose, nn, ridge;
};
void to_json(nlohmann::json& j, const MethodMeans& m);
void from_json(const nlohmann::json& j, MethodMeans& m);

/// A confusion matrix with recall and precision per class (by class name).
struct ConfusionSummary {
  double accuracy = kNan;
  std::map<std::string, double> recall, precision;
  std::vector<std::vector<double>> counts;          ///< counts[true][predicted]
  std::vector<std::vector<double>> row_normalised;  ///< counts / frames of the true class

  static ConfusionSummary of(const Confusion& c, const std::vector<std::string>& names);
};
void to_json(nlohmann::json& j, const ConfusionSummary& c);
void from_json(const nlohmann::json& j, ConfusionSummary& c);

/// Matrices and vectors of traces: rows of numbers, non-finite as null.
nlohmann::json matrix_json(const Eigen::MatrixXd& m);
Eigen::MatrixXd matrix_from_json(const nlohmann::json& j);
nlohmann::json vector_json(const Eigen::VectorXd& v);
Eigen::VectorXd vector_from_json(const nlohmann::json& j);

}  // namespace imupose::eval
