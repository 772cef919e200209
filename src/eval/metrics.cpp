#include "eval/metrics.hpp"

#include "imupose/core/error.hpp"
#include "imupose/motion/pose_error.hpp"

#include <cmath>
#include <limits>

namespace imupose::eval {

// Eq. 8 and its wrapping come from the header library (imupose/motion/pose_error.hpp); here only the
// per-chain and per-dof reductions poseeval reports.
Eigen::VectorXd frame_errors_deg(const Eigen::MatrixXd& pred, const Eigen::MatrixXd& truth) {
  return ::imupose::frame_errors_deg(pred, truth);
}

PositionErrors frame_position_errors_cm(const BodySkeleton& body, const Eigen::MatrixXd& pred,
                                        const Eigen::MatrixXd& truth) {
  if (pred.rows() != truth.rows() || pred.cols() != truth.cols())
    throw InvalidArgument("frame_position_errors_cm: prediction and truth differ in shape");
  const BodyKinematics kin(body);
  BodyPose p = kin.make_pose();
  BodyPose t = kin.make_pose();
  PositionErrors out;
  out.joints_cm.resize(pred.rows());
  out.end_effectors_cm.resize(pred.rows());
  for (Eigen::Index f = 0; f < pred.rows(); ++f) {
    kin.compute(pred.row(f).transpose(), p);
    kin.compute(truth.row(f).transpose(), t);
    double joints = 0.0;
    for (std::size_t j = 0; j < p.position.size(); ++j) joints += (p.position[j] - t.position[j]).norm();
    double ends = 0.0;
    for (std::size_t e = 0; e < p.end_site_position.size(); ++e)
      ends += (p.end_site_position[e] - t.end_site_position[e]).norm();
    out.joints_cm(f) = 100.0 * joints / static_cast<double>(p.position.size());
    out.end_effectors_cm(f) = p.end_site_position.empty()
                                  ? std::numeric_limits<double>::quiet_NaN()
                                  : 100.0 * ends / static_cast<double>(p.end_site_position.size());
  }
  return out;
}

Eigen::MatrixXd chain_errors_deg(const Eigen::MatrixXd& pred, const Eigen::MatrixXd& truth,
                                 const std::vector<int>& dof_chain, int n_chains) {
  if (static_cast<Eigen::Index>(dof_chain.size()) != pred.cols())
    throw InvalidArgument("chain_errors_deg: " + std::to_string(dof_chain.size()) + " chain ids for " +
                          std::to_string(pred.cols()) + " dofs");
  const Eigen::MatrixXd e = abs_angle_errors_deg(pred, truth);
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(pred.rows(), n_chains);
  Eigen::VectorXd n = Eigen::VectorXd::Zero(n_chains);
  for (Eigen::Index c = 0; c < e.cols(); ++c) {
    const int ch = dof_chain[static_cast<std::size_t>(c)];
    if (ch < 0 || ch >= n_chains) continue;
    n(ch) += 1;
    out.col(ch) += e.col(c);
  }
  for (int ch = 0; ch < n_chains; ++ch) {
    if (n(ch) > 0) {
      out.col(ch) /= n(ch);
    } else {
      out.col(ch).setConstant(std::numeric_limits<double>::quiet_NaN());
    }
  }
  return out;
}

Eigen::VectorXd dof_errors_deg(const Eigen::MatrixXd& pred, const Eigen::MatrixXd& truth) {
  return abs_angle_errors_deg(pred, truth).colwise().mean().transpose();
}

void Stats::add(double v) {
  if (!std::isfinite(v)) return;
  ++n_;
  sum_ += v;
  sum_sq_ += v * v;
}

void Stats::add(const Eigen::VectorXd& v) {
  for (Eigen::Index i = 0; i < v.size(); ++i) add(v(i));
}

void Stats::merge(const Stats& o) {
  n_ += o.n_;
  sum_ += o.sum_;
  sum_sq_ += o.sum_sq_;
}

double Stats::mean() const {
  return n_ ? sum_ / static_cast<double>(n_) : std::numeric_limits<double>::quiet_NaN();
}

double Stats::sd() const {
  if (!n_) return std::numeric_limits<double>::quiet_NaN();
  const double m = mean();
  return std::sqrt(std::max(0.0, sum_sq_ / static_cast<double>(n_) - m * m));
}

Confusion::Confusion(std::size_t classes)
    : counts_(Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(classes), static_cast<Eigen::Index>(classes))) {
}

void Confusion::add(int truth, int predicted) {
  if (truth < 0 || predicted < 0 || truth >= counts_.rows() || predicted >= counts_.cols())
    throw InvalidArgument("Confusion::add: class index out of range");
  counts_(truth, predicted) += 1;
}

void Confusion::merge(const Confusion& o) {
  if (o.counts_.rows() != counts_.rows()) throw InvalidArgument("Confusion::merge: class counts differ");
  counts_ += o.counts_;
}

double Confusion::total() const {
  return counts_.sum();
}

double Confusion::accuracy() const {
  const double t = total();
  return t > 0 ? counts_.trace() / t : std::numeric_limits<double>::quiet_NaN();
}

double Confusion::recall(std::size_t k) const {
  const auto i = static_cast<Eigen::Index>(k);
  const double r = counts_.row(i).sum();
  return r > 0 ? counts_(i, i) / r : std::numeric_limits<double>::quiet_NaN();
}

double Confusion::precision(std::size_t k) const {
  const auto i = static_cast<Eigen::Index>(k);
  const double c = counts_.col(i).sum();
  return c > 0 ? counts_(i, i) / c : std::numeric_limits<double>::quiet_NaN();
}

Eigen::MatrixXd Confusion::row_normalised() const {
  Eigen::MatrixXd out = counts_;
  for (Eigen::Index r = 0; r < out.rows(); ++r) {
    const double s = out.row(r).sum();
    if (s > 0) out.row(r) /= s;
  }
  return out;
}

}  // namespace imupose::eval
