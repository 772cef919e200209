#include "eval/summaries.hpp"

#include <cmath>

namespace imupose::eval {

using nlohmann::json;

json number_json(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

double number_at(const json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_number() ? it->get<double>() : kNan;
}

std::string string_at(const json& j, const char* key, const std::string& fallback) {
  const auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : fallback;
}

void to_json(json& j, const ErrorStats& s) {
  j = json{{"mean", number_json(s.mean)}, {"sd", number_json(s.sd)}, {"frames", s.frames}};
}

void from_json(const json& j, ErrorStats& s) {
  s.mean = number_at(j, "mean");
  s.sd = number_at(j, "sd");
  s.frames = value_at(j, "frames", std::size_t{0});
}

namespace {

// The methods in report.json's key order of a cell (imupose::eval::Method, error_cell.hpp).
template <class Cell, class Fn>
void for_methods(Cell& c, Fn&& f) {
  f("gp", c.gp);
  f("mean_pose", c.mean_pose);
  f("nn", c.nn);
  f("ridge", c.ridge);
}

}  // namespace

void to_json(json& j, const CellSummary& c) {
  j = json::object();
  for_methods(c, [&](const char* name, const std::optional<ErrorStats>& s) {
    if (s) j[name] = *s;
  });
  j["gp_over_mean_pose"] = number_json(c.gp_over_mean_pose);
  j["gp_chains"] = c.gp_chains.empty() ? json::object() : json(c.gp_chains);
  j["gp_fit_seconds"] = number_json(c.gp_fit_seconds);
  j["train_frames"] = number_json(c.train_frames);
}

void from_json(const json& j, CellSummary& c) {
  for_methods(c, [&](const char* name, std::optional<ErrorStats>& s) {
    if (j.contains(name)) s = j.at(name).get<ErrorStats>();
  });
  c.gp_over_mean_pose = number_at(j, "gp_over_mean_pose");
  if (j.contains("gp_chains")) c.gp_chains = j.at("gp_chains").get<std::map<std::string, ErrorStats>>();
  c.gp_fit_seconds = number_at(j, "gp_fit_seconds");
  c.train_frames = number_at(j, "train_frames");
}

void to_json(json& j, const MethodMeans& m) {
  j = json::object();
  for_methods(m, [&](const char* name, const ErrorStats& s) { j[name] = s; });
}

void from_json(const json& j, MethodMeans& m) {
  for_methods(m, [&](const char* name, ErrorStats& s) {
    if (j.contains(name)) s = j.at(name).get<ErrorStats>();
  });
}

ConfusionSummary ConfusionSummary::of(const Confusion& c, const std::vector<std::string>& names) {
  ConfusionSummary s;
  s.accuracy = c.accuracy();
  for (std::size_t k = 0; k < names.size(); ++k) {
    s.recall[names[k]] = c.recall(k);
    s.precision[names[k]] = c.precision(k);
  }
  const Eigen::MatrixXd rn = c.row_normalised();
  for (Eigen::Index r = 0; r < c.counts().rows(); ++r) {
    s.counts.emplace_back();
    s.row_normalised.emplace_back();
    for (Eigen::Index col = 0; col < c.counts().cols(); ++col) {
      s.counts.back().push_back(c.counts()(r, col));
      s.row_normalised.back().push_back(rn(r, col));
    }
  }
  return s;
}

namespace {

json numbers_json(const std::map<std::string, double>& m) {
  json j = json::object();
  for (const auto& [k, v] : m) j[k] = number_json(v);
  return j;
}

std::map<std::string, double> numbers_from(const json& j) {
  std::map<std::string, double> m;
  for (auto it = j.begin(); it != j.end(); ++it) m[it.key()] = it->is_number() ? it->get<double>() : kNan;
  return m;
}

json rows_json(const std::vector<std::vector<double>>& rows) {
  json a = json::array();
  for (const auto& r : rows) a.push_back(r);
  return a;
}

}  // namespace

void to_json(json& j, const ConfusionSummary& c) {
  j = json{{"accuracy", number_json(c.accuracy)},
           {"recall", numbers_json(c.recall)},
           {"precision", numbers_json(c.precision)},
           {"counts", rows_json(c.counts)},
           {"row_normalised", rows_json(c.row_normalised)}};
}

void from_json(const json& j, ConfusionSummary& c) {
  c.accuracy = number_at(j, "accuracy");
  if (j.contains("recall")) c.recall = numbers_from(j.at("recall"));
  if (j.contains("precision")) c.precision = numbers_from(j.at("precision"));
  if (j.contains("counts")) c.counts = j.at("counts").get<std::vector<std::vector<double>>>();
  if (j.contains("row_normalised"))
    c.row_normalised = j.at("row_normalised").get<std::vector<std::vector<double>>>();
}

json matrix_json(const Eigen::MatrixXd& m) {
  json a = json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    json row = json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(number_json(m(r, c)));
    a.push_back(row);
  }
  return a;
}

Eigen::MatrixXd matrix_from_json(const json& j) {
  const auto rows = static_cast<Eigen::Index>(j.size());
  const auto cols = rows > 0 ? static_cast<Eigen::Index>(j.at(0).size()) : 0;
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index r = 0; r < rows; ++r)
    for (Eigen::Index c = 0; c < cols; ++c) {
      const json& v = j.at(static_cast<std::size_t>(r)).at(static_cast<std::size_t>(c));
      m(r, c) = v.is_number() ? v.get<double>() : kNan;
    }
  return m;
}

json vector_json(const Eigen::VectorXd& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(number_json(v(i)));
  return a;
}

Eigen::VectorXd vector_from_json(const json& j) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(j.size()));
  for (std::size_t i = 0; i < j.size(); ++i) {
    const json& x = j.at(i);
    v(static_cast<Eigen::Index>(i)) = x.is_number() ? x.get<double>() : kNan;
  }
  return v;
}

}  // namespace imupose::eval
