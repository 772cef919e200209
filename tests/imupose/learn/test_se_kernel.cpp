#include "imupose/learn/se_kernel.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace imupose {
namespace {

TEST(SeKernel, CovarianceIsEquationOne) {
  const SeKernelParams p = SeKernelParams::isotropic(1.5, 0.7, 0.2);
  Eigen::Vector3d a(0.1, -0.4, 2.0);
  Eigen::Vector3d b(0.5, 0.3, 1.0);
  const double r2 = (a - b).squaredNorm();
  EXPECT_NEAR(se_covariance(p, a, b), 1.5 * 1.5 * std::exp(-r2 / (2 * 0.7 * 0.7)), 1e-15);
  EXPECT_DOUBLE_EQ(se_covariance(p, a, a), 1.5 * 1.5);  // noise-free part only
}

TEST(SeKernel, ArdWithEqualLengthScalesEqualsIsotropic) {
  const SeKernelParams iso = SeKernelParams::isotropic(0.8, 1.3, 0.1);
  const SeKernelParams ard = SeKernelParams::ard(0.8, Eigen::Vector3d::Constant(1.3), 0.1);
  const Eigen::MatrixXd x = Eigen::MatrixXd::Random(6, 3);
  EXPECT_TRUE(se_kernel_matrix(iso, x).isApprox(se_kernel_matrix(ard, x), 1e-14));
}

TEST(SeKernel, ArdScalesEachInput) {
  const SeKernelParams p = SeKernelParams::ard(1.0, Eigen::Vector2d(0.5, 4.0), 0.1);
  Eigen::Vector2d a(0.0, 0.0);
  Eigen::Vector2d b(1.0, 2.0);
  EXPECT_NEAR(se_covariance(p, a, b), std::exp(-0.5 * (1.0 / 0.25 + 4.0 / 16.0)), 1e-15);
}

TEST(SeKernel, KernelMatrixIsSymmetricWithNoiseOnTheDiagonal) {
  const SeKernelParams p = SeKernelParams::isotropic(2.0, 0.9, 0.3);
  const Eigen::MatrixXd x = Eigen::MatrixXd::Random(7, 2);
  const Eigen::MatrixXd k = se_kernel_matrix(p, x);
  EXPECT_TRUE(k.isApprox(k.transpose(), 0.0));
  for (int i = 0; i < 7; ++i) EXPECT_NEAR(k(i, i), 4.0 + 0.09, 1e-14);
  EXPECT_NEAR(k(1, 4), se_covariance(p, x.row(1).transpose(), x.row(4).transpose()), 1e-15);
  const Eigen::MatrixXd cross = se_cross_covariance(p, x.topRows(3), x);
  EXPECT_EQ(cross.rows(), 3);
  EXPECT_EQ(cross.cols(), 7);
  EXPECT_NEAR(cross(2, 2), 4.0, 1e-14);
}

TEST(SeKernel, VectorRoundTripAndLayout) {
  const SeKernelParams p = SeKernelParams::ard(0.5, Eigen::Vector3d(1, 2, 3), 0.25);
  const Eigen::VectorXd v = p.to_vector();
  ASSERT_EQ(v.size(), 5);
  EXPECT_DOUBLE_EQ(v(0), std::log(0.5));
  EXPECT_DOUBLE_EQ(v(2), std::log(2.0));
  EXPECT_DOUBLE_EQ(v(4), std::log(0.25));
  const SeKernelParams q = SeKernelParams::from_vector(KernelKind::kArd, v);
  EXPECT_EQ(q.to_vector(), v);
  EXPECT_EQ(q.kind, KernelKind::kArd);
  EXPECT_DOUBLE_EQ(q.beta(1), 2.0);
  EXPECT_THROW(SeKernelParams::from_vector(KernelKind::kIsotropic, v), InvalidArgument);
}

TEST(SeKernel, ValidateNamesTheProblem) {
  SeKernelParams p = SeKernelParams::ard(1.0, Eigen::Vector2d(1, 1), 0.1);
  EXPECT_NO_THROW(p.validate(2));
  try {
    p.validate(3);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("length-scales"), std::string::npos) << e.what();
  }
  p.log_alpha = std::nan("");
  EXPECT_THROW(p.validate(2), InvalidArgument);
  EXPECT_THROW(
      se_cross_covariance(SeKernelParams{}, Eigen::MatrixXd::Zero(2, 2), Eigen::MatrixXd::Zero(2, 3)),
      InvalidArgument);
}

}  // namespace
}  // namespace imupose
