#include "dataset/dataset.hpp"

#include "imupose/core/error.hpp"

#include <algorithm>

namespace imupose::dataset {

std::vector<std::string> Dataset::actors() const {
  std::vector<std::string> out;
  for (const auto& t : takes)
    if (std::find(out.begin(), out.end(), t.actor) == out.end()) out.push_back(t.actor);
  return out;
}

std::vector<std::string> Dataset::activities() const {
  std::vector<std::string> out;
  for (const auto& t : takes)
    if (std::find(out.begin(), out.end(), t.activity) == out.end()) out.push_back(t.activity);
  return out;
}

std::vector<int> Dataset::takes_of(const std::string& actor, const std::string& activity) const {
  std::vector<int> out;
  for (std::size_t i = 0; i < takes.size(); ++i)
    if (takes[i].actor == actor && takes[i].activity == activity) out.push_back(static_cast<int>(i));
  std::stable_sort(out.begin(), out.end(), [&](int a, int b) {
    return takes[static_cast<std::size_t>(a)].order < takes[static_cast<std::size_t>(b)].order;
  });
  return out;
}

std::vector<int> feature_columns(const Dataset& data, const std::vector<std::string>& sites) {
  std::vector<int> cols;
  for (const auto& site : sites) {
    const std::string prefix = site + ".";
    bool any = false;
    for (std::size_t c = 0; c < data.feature_names.size(); ++c) {
      if (data.feature_names[c].compare(0, prefix.size(), prefix) == 0) {
        cols.push_back(static_cast<int>(c));
        any = true;
      }
    }
    if (!any)
      throw InvalidArgument("dataset '" + data.name + "' has no feature column for site '" + site + "'");
  }
  std::sort(cols.begin(), cols.end());
  return cols;
}

Eigen::MatrixXd select_columns(const Eigen::MatrixXd& m, const std::vector<int>& cols) {
  if (cols.empty()) return m;
  Eigen::MatrixXd out(m.rows(), static_cast<Eigen::Index>(cols.size()));
  for (std::size_t c = 0; c < cols.size(); ++c) out.col(static_cast<Eigen::Index>(c)) = m.col(cols[c]);
  return out;
}

std::vector<Eigen::Index> even_subsample(Eigen::Index n, Eigen::Index cap) {
  std::vector<Eigen::Index> idx;
  if (n <= 0) return idx;
  if (cap <= 0 || n <= cap) {
    for (Eigen::Index i = 0; i < n; ++i) idx.push_back(i);
    return idx;
  }
  for (Eigen::Index k = 0; k < cap; ++k) idx.push_back(k * n / cap);
  return idx;
}

}  // namespace imupose::dataset
