#include "eval/error_cell.hpp"

namespace imupose::eval {

ErrorCell::ErrorCell(const dataset::Dataset& d)
    : chains_(d.chain_names.size()),
      dof_sum_(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(d.dof_names.size()))) {}

void ErrorCell::add_errors(Method method, const Eigen::MatrixXd& pred, const Eigen::MatrixXd& truth,
                           const dataset::Dataset& d) {
  method_[method].add(frame_errors_deg(pred, truth));
  if (method != kGp) return;
  const auto nch = static_cast<int>(d.chain_names.size());
  const Eigen::MatrixXd ce = chain_errors_deg(pred, truth, d.dof_chain, nch);
  for (int k = 0; k < nch; ++k) chains_[static_cast<std::size_t>(k)].add(Eigen::VectorXd(ce.col(k)));
  dof_sum_ += dof_errors_deg(pred, truth) * static_cast<double>(pred.rows());
  dof_frames_ += static_cast<double>(pred.rows());
}

void ErrorCell::add_fit(double gp_seconds, Eigen::Index train_frames) {
  gp_seconds_.add(gp_seconds);
  train_frames_.add(static_cast<double>(train_frames));
}

void ErrorCell::merge(const ErrorCell& o) {
  for (int m = 0; m < kMethods; ++m) method_[m].merge(o.method_[m]);
  for (std::size_t c = 0; c < chains_.size(); ++c) chains_[c].merge(o.chains_[c]);
  gp_seconds_.merge(o.gp_seconds_);
  train_frames_.merge(o.train_frames_);
  dof_sum_ += o.dof_sum_;
  dof_frames_ += o.dof_frames_;
}

Eigen::VectorXd ErrorCell::dof_means() const {
  return dof_frames_ > 0 ? Eigen::VectorXd(dof_sum_ / dof_frames_)
                         : Eigen::VectorXd::Constant(dof_sum_.size(), kNan);
}

CellSummary ErrorCell::summary(const dataset::Dataset& d) const {
  CellSummary s;
  std::optional<ErrorStats>* const out[kMethods] = {&s.gp, &s.mean_pose, &s.nn, &s.ridge};
  for (int m = 0; m < kMethods; ++m)
    if (method_[m].count()) *out[m] = ErrorStats::of(method_[m]);
  s.gp_over_mean_pose = method_[kGp].mean() / method_[kMeanPose].mean();
  for (std::size_t k = 0; k < chains_.size(); ++k) s.gp_chains[d.chain_names[k]] = ErrorStats::of(chains_[k]);
  s.gp_fit_seconds = gp_seconds_.mean();
  s.train_frames = train_frames_.mean();
  return s;
}

}  // namespace imupose::eval
