#include "viewer/figure_model.hpp"

#include <cmath>

namespace imupose::viewer {

std::vector<double> point_position_sigma(const FigureModel& model, const std::vector<Eigen::Vector3d>& points,
                                         const std::vector<double>& variance) {
  const std::vector<int>& parents = model.point_parents();
  const std::vector<std::vector<int>>& angles = model.point_angles();
  std::vector<double> sigma(points.size(), 0.0);
  if (variance.empty()) return sigma;
  auto angle_variance = [&](int d) {
    if (variance.size() == 1) return variance[0];
    return d >= 0 && static_cast<std::size_t>(d) < variance.size() ? variance[static_cast<std::size_t>(d)]
                                                                   : 0.0;
  };
  for (std::size_t p = 0; p < points.size() && p < parents.size(); ++p) {
    double var = 0;
    for (int a = parents[p]; a >= 0; a = parents[static_cast<std::size_t>(a)]) {
      const auto ua = static_cast<std::size_t>(a);
      double v = 0;
      if (ua < angles.size()) {
        for (int d : angles[ua]) v += angle_variance(d);
      }
      var += v * (points[p] - points[ua]).squaredNorm();
    }
    sigma[p] = std::sqrt(var);
  }
  return sigma;
}

}  // namespace imupose::viewer
