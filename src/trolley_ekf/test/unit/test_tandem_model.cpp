#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include <cmath>

#include "trolley_ekf/tandem_model.h"

using trolley_ekf::MarkerJacobian;
using trolley_ekf::Matrix6d;
using trolley_ekf::Robot;
using trolley_ekf::UpdateStatus;
using trolley_ekf::Vector6d;

namespace
{
constexpr double kJacobianTol = 1e-7;
const bool kOdomOk[2] = { true, true };

Vector6d sampleState()
{
  Vector6d x;
  x << 2.1, -0.4, 0.7, 0.6, -1.3, 0.3;
  return x;
}
}  // namespace

TEST(TandemModel, MarkerJacobianMatchesFiniteDifferences)
{
  const Vector6d x = sampleState();
  MarkerJacobian H;
  trolley_ekf::markerModel(x, &H);
  const double h = 1e-6;
  for (int j = 0; j < 6; ++j)
  {
    Vector6d xp = x, xm = x;
    xp(j) += h;
    xm(j) -= h;
    const Eigen::Vector2d d = (trolley_ekf::markerModel(xp, nullptr) - trolley_ekf::markerModel(xm, nullptr)) /
                              (2.0 * h);
    EXPECT_NEAR(d(0), H(0, j), kJacobianTol) << "column " << j;
    EXPECT_NEAR(d(1), H(1, j), kJacobianTol) << "column " << j;
  }
}

TEST(TandemModel, MarkerIsLeaderInFollowerFrame)
{
  Vector6d x;
  x << 1.0, 1.0, 0.0, 0.0, 0.0, M_PI / 2.0;  // follower looks along +y; leader at (1, 1)
  const Eigen::Vector2d z = trolley_ekf::markerModel(x, nullptr);
  EXPECT_NEAR(z(0), 1.0, 1e-12);   // 1 m ahead
  EXPECT_NEAR(z(1), -1.0, 1e-12);  // 1 m to the right
}

TEST(TandemModel, PredictionIsExactOnArcsAndGrowsNoiseWithSpeed)
{
  // Constant (v, w): many mid-point steps follow the circle of radius v / w.
  Vector6d x = Vector6d::Zero();
  Matrix6d P = Matrix6d::Identity() * 1e-4;
  const Eigen::Vector4d u(0.5, 0.5, 0.0, 0.0);
  trolley_ekf::ProcessNoise q;
  for (int k = 0; k < 100; ++k)
    trolley_ekf::predict(x, P, u, 0.02, kOdomOk, q);
  const double t = 2.0, R = 1.0;
  EXPECT_NEAR(x(0), R * std::sin(0.5 * t), 1e-4);
  EXPECT_NEAR(x(1), R * (1.0 - std::cos(0.5 * t)), 1e-4);
  EXPECT_NEAR(x(2), 0.5 * t, 1e-12);
  EXPECT_TRUE(P.isApprox(P.transpose(), 0.0));
  // The moving leader accumulated more uncertainty than the standing follower.
  const double leader_trace = P.topLeftCorner<3, 3>().trace();
  const double follower_trace = P.bottomRightCorner<3, 3>().trace();
  EXPECT_GT(leader_trace, 2.0 * follower_trace);
  // At rest only the base densities act: trace grows by t (2 q_p + q_th + q_v0 + q_w0).
  EXPECT_NEAR(follower_trace, 3e-4 + t * (2.0 * q.position + q.yaw + q.linear + q.angular), 1e-12);

  // Stale odometry: no motion, more noise.
  Vector6d y = Vector6d::Zero();
  Matrix6d Py = Matrix6d::Identity() * 1e-4;
  const bool stale[2] = { false, true };
  trolley_ekf::predict(y, Py, u, 0.1, stale, q);
  EXPECT_DOUBLE_EQ(y(0), 0.0);
  EXPECT_GT(Py(0, 0), 1e-4 + 0.1 * q.no_odometry * 0.99);
}

TEST(TandemModel, PoseUpdateWrapsYawAndShrinksCovariance)
{
  Vector6d x = Vector6d::Zero();
  x(5) = M_PI - 0.01;
  Matrix6d P = Matrix6d::Identity() * 0.01;
  const Eigen::Matrix3d R = Eigen::Matrix3d::Identity() * 0.01;
  const Eigen::Vector3d z(0.0, 0.0, -M_PI + 0.01);  // 0.02 rad away across the cut
  const auto out = trolley_ekf::updatePose(x, P, Robot::kFollower, z, R, 16.27);
  ASSERT_EQ(out.status, UpdateStatus::kAccepted);
  EXPECT_NEAR(out.innovation(2), 0.02, 1e-12);
  EXPECT_GT(std::abs(x(5)), M_PI - 0.001);  // moved half-way across the cut, still wrapped
  EXPECT_LE(x(5), M_PI);
  EXPECT_NEAR(P(5, 5), 0.005, 1e-12);
  EXPECT_NEAR(P(0, 0), 0.01, 1e-15);  // leader untouched (no cross-covariance)
}

TEST(TandemModel, GateRejectsOutliersWithoutTouchingState)
{
  Vector6d x = sampleState();
  Matrix6d P = Matrix6d::Identity() * 1e-4;
  const Vector6d x0 = x;
  const Matrix6d P0 = P;
  const auto out = trolley_ekf::updatePose(x, P, Robot::kLeader, Eigen::Vector3d(2.6, -0.4, 0.7),
                                           Eigen::Matrix3d::Identity() * 1e-4, 16.27);
  EXPECT_EQ(out.status, UpdateStatus::kGated);
  EXPECT_NEAR(out.mahalanobis2, 0.25 / 2e-4, 1e-6);
  EXPECT_EQ(x, x0);
  EXPECT_EQ(P, P0);

  const auto m = trolley_ekf::updateMarker(x, P, Eigen::Vector2d(10.0, 0.0), Eigen::Matrix2d::Identity() * 1e-4, 13.82);
  EXPECT_EQ(m.status, UpdateStatus::kGated);
  EXPECT_EQ(x, x0);
}

TEST(TandemModel, MarkerUpdateCorrelatesRobots)
{
  Vector6d x = sampleState();
  Matrix6d P = Matrix6d::Identity() * 1e-2;
  const Eigen::Vector2d z = trolley_ekf::markerModel(x, nullptr) + Eigen::Vector2d(0.01, -0.01);
  const auto out = trolley_ekf::updateMarker(x, P, z, Eigen::Matrix2d::Identity() * 1e-4, 13.82);
  ASSERT_EQ(out.status, UpdateStatus::kAccepted);
  EXPECT_GT(std::abs(P(0, 3)), 1e-4);
  EXPECT_TRUE(P.isApprox(P.transpose(), 0.0));
  EXPECT_EQ(Eigen::LLT<Matrix6d>(P).info(), Eigen::Success);  // positive definite
  // The residual shrank.
  EXPECT_LT((z - trolley_ekf::markerModel(x, nullptr)).norm(), 0.01);
}

TEST(TandemModel, SingularInnovationIsReported)
{
  Vector6d x = Vector6d::Zero();
  Matrix6d P = Matrix6d::Zero();
  const auto out = trolley_ekf::updatePose(x, P, Robot::kLeader, Eigen::Vector3d(0.1, 0.0, 0.0),
                                           Eigen::Matrix3d::Zero(), 16.27);
  EXPECT_EQ(out.status, UpdateStatus::kSingular);
}

TEST(TandemModel, GeometryMatchesDesignDefinitions)
{
  Vector6d x;
  x << 2.0, 1.0, 0.2, 0.0, 1.0, -0.3;
  const auto g = trolley_ekf::geometry(x);
  EXPECT_NEAR(g.r, 2.0, 1e-12);
  EXPECT_NEAR(g.ref_theta, 0.0, 1e-12);
  EXPECT_NEAR(g.phi_leader, 0.2, 1e-12);
  EXPECT_NEAR(g.phi_follower, -0.3, 1e-12);
  EXPECT_NEAR(g.ref_x, 1.0, 1e-12);
  EXPECT_NEAR(g.ref_y, 1.0, 1e-12);
}
