// A planar chain of unit-length links for the viewer's tests: point 0 at the origin, point i at the
// end of link i; angle i (radians, about Z) bends the chain at point i, so positions are known in
// closed form.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "viewer/figure_model.hpp"

namespace imupose::viewer::test {

class ChainFigure final : public FigureModel {
 public:
  explicit ChainFigure(int links) {
    for (int i = 0; i <= links; ++i) {
      names_.push_back("p" + std::to_string(i));
      parents_.push_back(i - 1);
      angles_.push_back(i < links ? std::vector<int>{i} : std::vector<int>{});
    }
  }
  [[nodiscard]] const std::vector<std::string>& point_names() const override { return names_; }
  [[nodiscard]] const std::vector<int>& point_parents() const override { return parents_; }
  [[nodiscard]] const std::vector<std::vector<int>>& point_angles() const override { return angles_; }
  [[nodiscard]] int num_angles() const override { return static_cast<int>(names_.size()) - 1; }
  void compute(const std::vector<double>& angles, std::vector<Eigen::Vector3d>& points) const override {
    points.assign(names_.size(), Eigen::Vector3d::Zero());
    double heading = 0;
    for (std::size_t i = 1; i < names_.size(); ++i) {
      heading += angles[i - 1];
      points[i] = points[i - 1] + Eigen::Vector3d(std::cos(heading), std::sin(heading), 0);
    }
  }

 private:
  std::vector<std::string> names_;
  std::vector<int> parents_;
  std::vector<std::vector<int>> angles_;
};

}  // namespace imupose::viewer::test
