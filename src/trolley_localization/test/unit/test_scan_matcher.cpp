#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <random>

#include "synthetic.h"
#include "trolley_localization/scan_matcher.h"

using namespace trolley;
using namespace trolley::localization;

namespace
{
/// A 12 x 8 m room with a few boxes: well constrained everywhere.
Grid testMap()
{
  Grid g = test::room(12.0, 8.0, 0.05);
  test::box(g, 3.0, 2.0, 3.5, 2.6);
  test::box(g, 7.0, 5.0, 8.2, 5.4);
  test::box(g, 9.0, 1.0, 9.3, 3.0);
  return g;
}

DistanceFieldParams fieldParams()
{
  DistanceFieldParams p;
  p.max_distance = 1.0;
  return p;
}
}  // namespace

TEST(ScanMatcher, ConvergesFromOffsets)
{
  const Grid g = testMap();
  const DistanceField field(g, fieldParams());
  const ScanMatcher matcher;
  std::mt19937_64 rng(11);
  const Pose2 truth{ 5.2, 3.7, 0.4 };
  const Scan2D scan = test::simulateScan(g, truth, 720, 20.0, 0.0, rng);
  const double offsets[][3] = { { 0.3, 0.0, 0.0 }, { 0.0, -0.3, 0.0 }, { 0.2, 0.2, 0.08 }, { -0.25, 0.1, -0.1 } };
  for (const auto& o : offsets)
  {
    const MatchResult r = matcher.match(field, scan, { truth.x + o[0], truth.y + o[1], truth.yaw + o[2] });
    ASSERT_TRUE(r.usable()) << toString(r.status);
    EXPECT_NEAR(r.pose.x, truth.x, 0.005);
    EXPECT_NEAR(r.pose.y, truth.y, 0.005);
    EXPECT_NEAR(r.pose.yaw, truth.yaw, 0.002);
    EXPECT_GT(r.inlier_ratio, 0.95);
    EXPECT_GT(r.score, 0.9);
    EXPECT_LE(r.iterations, matcher.params().max_iterations);
  }
}

TEST(ScanMatcher, NoisyScanWithinCentimetres)
{
  const Grid g = testMap();
  const DistanceField field(g, fieldParams());
  const ScanMatcher matcher;
  std::mt19937_64 rng(5);
  const Pose2 truth{ 2.0, 5.5, -1.0 };
  const Scan2D scan = test::simulateScan(g, truth, 1024, 20.0, 0.025, rng);
  const MatchResult r = matcher.match(field, scan, { truth.x + 0.1, truth.y - 0.1, truth.yaw + 0.05 });
  ASSERT_TRUE(r.converged()) << toString(r.status);
  EXPECT_NEAR(r.pose.x, truth.x, 0.01);
  EXPECT_NEAR(r.pose.y, truth.y, 0.01);
  EXPECT_NEAR(r.pose.yaw, truth.yaw, 0.003);
  // the residual sigma estimates the range noise
  EXPECT_NEAR(r.residual_sigma, 0.025, 0.01);
}

TEST(ScanMatcher, RejectsOutliers)
{
  const Grid g = testMap();
  const DistanceField field(g, fieldParams());
  std::mt19937_64 rng(9);
  const Pose2 truth{ 6.0, 2.5, 0.2 };
  Scan2D scan = test::simulateScan(g, truth, 720, 20.0, 0.01, rng);
  // 40 % extra points: people standing around the robot (clusters 0.5-2 m away)
  std::uniform_real_distribution<double> ang(-M_PI, M_PI), rad(0.5, 2.0), jit(-0.15, 0.15);
  const std::size_t n_out = scan.size() * 4 / 10;
  for (std::size_t k = 0; k < n_out / 20; ++k)
  {
    const double a = ang(rng), d = rad(rng);
    for (int j = 0; j < 20; ++j)
      scan.push(static_cast<float>(d * std::cos(a) + jit(rng)), static_cast<float>(d * std::sin(a) + jit(rng)));
  }
  for (RobustLoss loss : { RobustLoss::kCauchy, RobustLoss::kHuber })
  {
    ScanMatcherParams p;
    p.loss = loss;
    const ScanMatcher matcher(p);
    const MatchResult r = matcher.match(field, scan, { truth.x + 0.15, truth.y + 0.1, truth.yaw - 0.05 });
    ASSERT_TRUE(r.usable());
    const double tol = loss == RobustLoss::kCauchy ? 0.01 : 0.03;
    EXPECT_NEAR(r.pose.x, truth.x, tol);
    EXPECT_NEAR(r.pose.y, truth.y, tol);
    EXPECT_NEAR(r.pose.yaw, truth.yaw, 0.01);
    EXPECT_LT(r.inlier_ratio, 0.85);  // the people are counted as outliers
    EXPECT_GT(r.inlier_ratio, 0.6);
  }
}

TEST(ScanMatcher, CovarianceReflectsGeometry)
{
  // A long featureless corridor: the pose along it is unobservable, across it is sharp.
  Grid g = test::room(60.0, 2.0, 0.05);
  const DistanceField field(g, fieldParams());
  const ScanMatcher matcher;
  std::mt19937_64 rng(1);
  const Pose2 truth{ 30.0, 1.0, 0.0 };
  const Scan2D scan = test::simulateScan(g, truth, 720, 8.0, 0.02, rng);  // ends out of range
  Eigen::Matrix3d prior = Eigen::Matrix3d::Zero();
  prior.diagonal() << 1.0 / (0.3 * 0.3), 1.0 / (0.3 * 0.3), 1.0 / (0.1 * 0.1);
  const MatchResult r = matcher.match(field, scan, { truth.x + 0.2, truth.y + 0.05, 0.01 }, &prior);
  ASSERT_TRUE(r.usable());
  EXPECT_NEAR(r.pose.y, truth.y, 0.01);
  EXPECT_GT(std::sqrt(r.covariance(0, 0)), 0.2);   // along: about the prior's 0.3 m
  EXPECT_LT(std::sqrt(r.covariance(1, 1)), 0.02);  // across: centimetres
  EXPECT_NEAR(r.pose.x, truth.x + 0.2, 0.05);      // held by the prior
  // symmetric positive definite
  EXPECT_TRUE(r.covariance.isApprox(r.covariance.transpose()));
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(r.covariance);
  EXPECT_GT(es.eigenvalues().minCoeff(), 0.0);
}

TEST(ScanMatcher, CovarianceIsHonestOverRepeatedScans)
{
  const Grid g = testMap();
  const DistanceField field(g, fieldParams());
  ScanMatcherParams p;
  p.covariance_floor_xy = 0.0;
  p.covariance_floor_yaw = 0.0;
  const ScanMatcher matcher(p);
  std::mt19937_64 rng(21);
  const Pose2 truth{ 4.5, 4.5, 0.7 };
  std::vector<double> ex;
  double predicted = 0.0;
  const int n = 40;
  for (int k = 0; k < n; ++k)
  {
    const Scan2D scan = test::simulateScan(g, truth, 360, 20.0, 0.03, rng);
    const MatchResult r = matcher.match(field, scan, { truth.x + 0.05, truth.y, truth.yaw });
    ASSERT_TRUE(r.usable());
    ex.push_back(r.pose.x - truth.x);
    predicted += r.covariance(0, 0) / n;
  }
  double var = 0.0;
  for (double e : ex)
    var += e * e / n;
  // the spread of the estimates is within a factor of 3 of the reported standard deviation
  EXPECT_LT(std::sqrt(var), 3.0 * std::sqrt(predicted));
  EXPECT_GT(std::sqrt(var), std::sqrt(predicted) / 3.0);
}

TEST(ScanMatcher, TypedFailures)
{
  const Grid g = testMap();
  const DistanceField field(g, fieldParams());
  const ScanMatcher matcher;
  Scan2D few;
  few.push(1.0f, 0.0f);
  EXPECT_EQ(matcher.match(field, few, { 5, 4, 0 }).status, MatchStatus::kTooFewPoints);
  EXPECT_EQ(matcher.match(DistanceField(), few, { 5, 4, 0 }).status, MatchStatus::kInvalidInput);
  std::mt19937_64 rng(2);
  const Scan2D scan = test::simulateScan(g, { 5, 4, 0 }, 360, 20.0, 0.0, rng);
  EXPECT_EQ(matcher.match(field, scan, { NAN, 4, 0 }).status, MatchStatus::kInvalidInput);
  // all points far away from any wall (outside the field's range): too few usable points
  Scan2D lost;
  for (int i = 0; i < 100; ++i)
    lost.push(0.01f * i, 0.0f);
  EXPECT_EQ(matcher.match(field, lost, { -50, -50, 0 }).status, MatchStatus::kTooFewPoints);
  ScanMatcherParams bad;
  bad.loss_scale = -1.0;
  EXPECT_THROW(ScanMatcher m(bad), std::invalid_argument);
}
