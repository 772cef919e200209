#include "eval/method_fits.hpp"

#include "imupose/learn/baselines.hpp"

#include <algorithm>
#include <chrono>

namespace imupose::eval {

using dataset::Dataset;
using dataset::Take;

TrainSet gather_frames(const Dataset& d, const std::vector<int>& takes, const std::vector<int>& cols,
                       int cap) {
  const auto take = [&](std::size_t i) -> const Take& { return d.takes[static_cast<std::size_t>(takes[i])]; };
  Eigen::Index total = 0;
  for (std::size_t i = 0; i < takes.size(); ++i) total += take(i).x.rows();
  const auto keep = dataset::even_subsample(total, cap);
  const Take& first = d.takes.at(static_cast<std::size_t>(takes.at(0)));
  const Eigen::Index dcols = cols.empty() ? first.x.cols() : static_cast<Eigen::Index>(cols.size());
  TrainSet s;
  s.x.resize(static_cast<Eigen::Index>(keep.size()), dcols);
  s.y.resize(static_cast<Eigen::Index>(keep.size()), first.y.cols());
  std::size_t ti = 0;
  Eigen::Index base = 0;
  for (std::size_t k = 0; k < keep.size(); ++k) {
    while (keep[k] >= base + take(ti).x.rows()) base += take(ti++).x.rows();
    const Take& t = take(ti);
    const Eigen::Index r = keep[k] - base;
    const auto row = static_cast<Eigen::Index>(k);
    if (cols.empty()) {
      s.x.row(row) = t.x.row(r);
    } else {
      for (std::size_t c = 0; c < cols.size(); ++c) s.x(row, static_cast<Eigen::Index>(c)) = t.x(r, cols[c]);
    }
    s.y.row(row) = t.y.row(r);
    s.groups.push_back(takes[ti]);
  }
  return s;
}

GpTrainOptions gp_train_options(const StudyOptions& o) {
  GpTrainOptions g;
  g.kernel = o.ard ? KernelKind::kArd : KernelKind::kIsotropic;
  return g;
}

MethodFits fit_methods(const std::string& label, const TrainSet& train,
                       const std::vector<Eigen::MatrixXd>& tests, const StudyOptions& o, bool baselines,
                       std::size_t baseline_tests) {
  using Clock = std::chrono::steady_clock;
  MethodFits out;
  out.pred.assign(kMethods, {});
  out.train_frames = train.x.rows();
  const auto t0 = Clock::now();
  GpTrainResult gp = train_gp(label, train.x, train.y, gp_train_options(o));
  out.gp_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  for (const auto& x : tests) out.pred[kGp].push_back(predict_mean(gp.model, x));
  out.gp = std::move(gp.model);
  if (!baselines) return out;
  const std::size_t nb = std::min(tests.size(), baseline_tests);
  const MeanPoseModel mp = fit_mean_pose(train.x, train.y);
  const NearestNeighborModel nn = fit_nearest_neighbor(train.x, train.y);
  const RidgeModel rg = fit_ridge(train.x, train.y, {}, train.groups);
  for (std::size_t i = 0; i < nb; ++i) {
    out.pred[kMeanPose].push_back(predict_mean(mp, tests[i]));
    out.pred[kNearest].push_back(predict_mean(nn, tests[i]));
    out.pred[kRidge].push_back(predict_mean(rg, tests[i]));
  }
  return out;
}

}  // namespace imupose::eval
