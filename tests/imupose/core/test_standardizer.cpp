#include "imupose/core/standardizer.hpp"

#include <gtest/gtest.h>

namespace imupose {
namespace {

TEST(Standardizer, FitsPopulationMeanAndStd) {
  Eigen::MatrixXd x(4, 2);
  x << 1, 10, 2, 10, 3, 10, 4, 10;
  const Standardizer s = Standardizer::fit(x);
  EXPECT_TRUE(s.enabled);
  EXPECT_DOUBLE_EQ(s.mean(0), 2.5);
  EXPECT_DOUBLE_EQ(s.scale(0), std::sqrt(1.25));  // ddof = 0
  EXPECT_DOUBLE_EQ(s.mean(1), 10.0);
  EXPECT_DOUBLE_EQ(s.scale(1), 1.0);  // constant feature: centred, not scaled
  const Eigen::MatrixXd z = s.apply(x);
  EXPECT_NEAR(z.col(0).mean(), 0.0, 1e-15);
  EXPECT_NEAR(z.col(0).squaredNorm() / 4, 1.0, 1e-15);
  EXPECT_TRUE(s.inverse(z).isApprox(x, 1e-15));
  Eigen::VectorXd one(2);
  s.apply_to(x.row(2).transpose(), one);
  EXPECT_EQ(one, z.row(2).transpose());
}

TEST(Standardizer, DisabledIsIdentity) {
  const Eigen::MatrixXd x = Eigen::MatrixXd::Random(5, 3) * 7.0;
  const Standardizer s = Standardizer::fit(x, false);
  EXPECT_FALSE(s.enabled);
  EXPECT_EQ(s.dim(), 3);
  EXPECT_EQ(s.apply(x), x);
}

TEST(Standardizer, RejectsBadInput) {
  Eigen::MatrixXd x = Eigen::MatrixXd::Ones(3, 2);
  x(1, 1) = std::nan("");
  EXPECT_THROW(Standardizer::fit(x), InvalidArgument);
  const Standardizer s = Standardizer::identity(2);
  EXPECT_THROW((void)s.apply(Eigen::MatrixXd::Zero(2, 3)), InvalidArgument);
  Standardizer bad = s;
  bad.scale(0) = 0.0;
  EXPECT_THROW(bad.validate(), InvalidArgument);
}

TEST(Standardizer, AbsurdMagnitudesAreNamedBeforeFitting) {
  // 1e300 used to overflow the squared deviations to an infinite scale, caught only much later.
  Eigen::MatrixXd x = Eigen::MatrixXd::Ones(4, 2);
  x(2, 1) = 1e300;
  try {
    (void)Standardizer::fit(x);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(
        e.what(),
        "Standardizer::fit: row 2, feature column 1 is 1e+300; features must be finite with |x| <= 1e100");
  }
  try {
    Standardizer::check_inputs(x, "train", {"a.pitch", "a.roll"});
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("row 2, feature 'a.roll' is 1e+300"), std::string::npos) << e.what();
  }
  x(2, 1) = -Standardizer::kMaxMagnitude;  // the bound itself is accepted
  const Standardizer s = Standardizer::fit(x);
  EXPECT_TRUE(s.scale.allFinite());
  EXPECT_NO_THROW(s.validate());
}

}  // namespace
}  // namespace imupose
