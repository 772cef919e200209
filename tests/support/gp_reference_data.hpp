// Reader for the scikit-learn reference vectors in tests/data/gp_reference/*.txt, written by
// tests/peer/sklearn_gp_reference.py: one "key v1 v2 ..." line per quantity, '#' comments.
#pragma once

#include <Eigen/Core>

#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace imupose::testing {

struct GpReference {
  std::string name;
  std::string kind;
  int m = 0, d = 0, dd = 0, n = 0;
  std::map<std::string, std::vector<double>> values;

  [[nodiscard]] Eigen::MatrixXd matrix(const std::string& key, int rows, int cols) const {
    const auto& v = values.at(key);
    if (static_cast<int>(v.size()) != rows * cols) throw std::runtime_error(name + ": bad size of " + key);
    Eigen::MatrixXd out(rows, cols);
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) out(r, c) = v[static_cast<std::size_t>(r * cols + c)];
    return out;
  }
  [[nodiscard]] Eigen::VectorXd vector(const std::string& key) const {
    const auto& v = values.at(key);
    return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
  }
  [[nodiscard]] double scalar(const std::string& key) const { return values.at(key).at(0); }
  [[nodiscard]] Eigen::MatrixXd x() const { return matrix("X", m, d); }
  [[nodiscard]] Eigen::MatrixXd y() const { return matrix("Y", m, dd); }
  [[nodiscard]] Eigen::MatrixXd x_test() const { return matrix("Xtest", n, d); }
};

inline GpReference load_gp_reference(const std::string& name) {
  const std::string path = std::string(IMUPOSE_SOURCE_DIR) + "/tests/data/gp_reference/" + name + ".txt";
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  GpReference ref;
  ref.name = name;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key == "kind") {
      ls >> ref.kind;
    } else if (key == "dims") {
      ls >> ref.m >> ref.d >> ref.dd >> ref.n;
    } else {
      std::vector<double> v;
      double x = 0;
      while (ls >> x) v.push_back(x);
      ref.values[key] = v;
    }
  }
  return ref;
}

inline const std::vector<std::string>& gp_reference_names() {
  static const std::vector<std::string> names{"iso_small", "iso_mid", "iso_tiny_noise", "ard"};
  return names;
}

}  // namespace imupose::testing
