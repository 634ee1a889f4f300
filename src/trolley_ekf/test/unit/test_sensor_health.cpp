/// Per-sensor health as /diagnostics reports it (SensorHealthMonitor), without a master.
#include <gtest/gtest.h>

#include "trolley_ekf/sensor_health.h"

using trolley::ClockReading;
using trolley_ekf::AsyncFilter;
using trolley_ekf::EkfParams;
using trolley_ekf::HealthLevel;
using trolley_ekf::Robot;
using trolley_ekf::Sensor;
using trolley_ekf::SensorHealthMonitor;

namespace
{
Eigen::Matrix3d poseCov()
{
  return Eigen::Vector3d(0.0025, 0.0025, 0.001).asDiagonal();
}
ClockReading at(double t)
{
  return ClockReading{ t, t };
}
}  // namespace

TEST(SensorHealth, NeverReceivedIsAnErrorForRequiredAndAWarningForOptionalStreams)
{
  AsyncFilter f{ EkfParams() };  // marker optional, odometry required
  SensorHealthMonitor m;
  const auto pose = m.report(f, Sensor::kLeaderPose, at(1.0));
  EXPECT_EQ(pose.level, HealthLevel::kError);
  EXPECT_TRUE(pose.required);
  EXPECT_EQ(pose.message, "never received");
  EXPECT_EQ(pose.age, -1.0);
  const auto marker = m.report(f, Sensor::kMarker, at(1.0));
  EXPECT_EQ(marker.level, HealthLevel::kWarn);
  EXPECT_FALSE(marker.required);
  EXPECT_EQ(m.report(f, Sensor::kLeaderOdom, at(1.0)).level, HealthLevel::kError);
  EkfParams p;
  p.odom_required = false;
  p.marker_required = true;
  AsyncFilter g{ p };
  EXPECT_EQ(m.report(g, Sensor::kLeaderOdom, at(1.0)).level, HealthLevel::kWarn);
  EXPECT_EQ(m.report(g, Sensor::kMarker, at(1.0)).level, HealthLevel::kError);
}

TEST(SensorHealth, RateSinceTheLastReportAndStaleness)
{
  AsyncFilter f{ EkfParams() };
  SensorHealthMonitor m;
  EXPECT_EQ(m.report(f, Sensor::kLeaderOdom, at(1.0)).rate, 0.0);  // first report: no rate yet
  for (int k = 1; k <= 50; ++k)
    f.addOdometry(1.0 + 0.02 * k, Robot::kLeader, 0.0, 0.0, at(1.0 + 0.02 * k));
  const auto h = m.report(f, Sensor::kLeaderOdom, at(2.0));
  EXPECT_EQ(h.level, HealthLevel::kOk);
  EXPECT_EQ(h.message, "ok");
  EXPECT_DOUBLE_EQ(h.rate, 50.0);
  EXPECT_NEAR(h.age, 0.0, 1e-9);
  // No more messages: 0 Hz, and stale once older than odom_timeout (0.2 s).
  const auto s = m.report(f, Sensor::kLeaderOdom, at(3.0));
  EXPECT_EQ(s.rate, 0.0);
  EXPECT_EQ(s.level, HealthLevel::kError);
  EXPECT_EQ(s.message, "stale 1.00 s (wall 1.00 s)");
}

TEST(SensorHealth, RejectionsSinceTheLastReportWarn)
{
  AsyncFilter f{ EkfParams() };
  SensorHealthMonitor m;
  f.addPose(1.0, Robot::kLeader, Eigen::Vector3d(0.0, 0.0, 0.0), poseCov(), at(1.0));
  f.addPose(1.1, Robot::kLeader, Eigen::Vector3d(NAN, 0.0, 0.0), poseCov(), at(1.1));  // invalid
  const auto h = m.report(f, Sensor::kLeaderPose, at(1.2));
  EXPECT_EQ(h.level, HealthLevel::kWarn);
  EXPECT_EQ(h.rejected_since_last, 1u);
  EXPECT_EQ(h.message, "1 rejected since last report");
  f.addPose(1.3, Robot::kLeader, Eigen::Vector3d(0.0, 0.0, 0.0), poseCov(), at(1.3));
  const auto g = m.report(f, Sensor::kLeaderPose, at(1.4));
  EXPECT_EQ(g.level, HealthLevel::kOk);  // counted once
  EXPECT_EQ(g.rejected_since_last, 0u);
}
