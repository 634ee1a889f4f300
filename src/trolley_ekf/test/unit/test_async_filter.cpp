#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "tandem_sim.h"
#include "trolley_ekf/async_filter.h"

using trolley_ekf::AsyncFilter;
using trolley_ekf::EkfParams;
using trolley_ekf::Outcome;
using trolley_ekf::Robot;
using trolley_ekf::Sensor;
namespace sim = trolley_ekf::test;

namespace
{
constexpr double kReplayTol = 1e-9;  ///< out-of-order vs in-order [same units as the state]
const double kNaN = std::numeric_limits<double>::quiet_NaN();

Eigen::Matrix3d poseCov()
{
  return Eigen::Vector3d(0.0025, 0.0025, 0.001).asDiagonal();
}

/// Both poses, both odometries, at t = 0.
void initialise(AsyncFilter& f)
{
  f.addOdometry(0.0, Robot::kLeader, 0.0, 0.0);
  f.addOdometry(0.0, Robot::kFollower, 0.0, 0.0);
  f.addPose(0.0, Robot::kLeader, Eigen::Vector3d(1.6, 0.0, 0.0), poseCov());
  f.addPose(0.0, Robot::kFollower, Eigen::Vector3d(0.0, 0.0, 0.0), poseCov());
}
}  // namespace

TEST(EkfParams, ValidateNamesTheBadParameter)
{
  EkfParams p;
  EXPECT_NO_THROW(p.validate());
  p.pose_gate_chi2 = -1.0;
  try
  {
    p.validate();
    FAIL() << "no throw";
  }
  catch (const std::invalid_argument& e)
  {
    EXPECT_NE(std::string(e.what()).find("pose_gate_chi2"), std::string::npos) << e.what();
  }
  p = EkfParams();
  p.process.linear_per_speed2 = kNaN;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = EkfParams();
  p.stuck_rejections = 1;
  p.jump_confirmations = 3;
  EXPECT_THROW(AsyncFilter f(p), std::invalid_argument);
}

TEST(AsyncFilter, InitialisesFromFirstPosesAndReportsMissingSensors)
{
  AsyncFilter f;
  auto h = f.health(0.0);
  EXPECT_FALSE(h.valid);
  EXPECT_NE(h.status.find("leader pose never received"), std::string::npos) << h.status;
  EXPECT_EQ(f.addPose(0.0, Robot::kLeader, Eigen::Vector3d(1.6, 0.0, 0.1), poseCov()).outcome, Outcome::kInitialized);
  EXPECT_EQ(f.addMarker(0.01, Eigen::Vector2d(1.6, 0.0), Eigen::Matrix2d::Identity() * 1e-4).outcome,
            Outcome::kNotReady);
  h = f.health(0.02);
  EXPECT_FALSE(h.valid);
  EXPECT_NE(h.status.find("follower pose never received"), std::string::npos) << h.status;
  initialise(f);
  h = f.health(0.05);
  EXPECT_TRUE(h.valid) << h.status;
  EXPECT_TRUE(f.estimate(0.05).initialized);
}

TEST(AsyncFilter, RejectsNonFiniteAndOutOfRangeInputWithoutTouchingState)
{
  AsyncFilter f;
  initialise(f);
  const auto before = f.estimate(0.0);
  EXPECT_EQ(f.addPose(0.1, Robot::kLeader, Eigen::Vector3d(kNaN, 0.0, 0.0), poseCov()).outcome,
            Outcome::kRejectedInvalid);
  Eigen::Matrix3d bad = poseCov();
  bad(1, 1) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(f.addPose(0.1, Robot::kFollower, Eigen::Vector3d::Zero(), bad).outcome, Outcome::kRejectedInvalid);
  EXPECT_EQ(f.addOdometry(0.1, Robot::kLeader, kNaN, 0.0).outcome, Outcome::kRejectedInvalid);
  EXPECT_EQ(f.addOdometry(0.1, Robot::kLeader, 50.0, 0.0).outcome, Outcome::kRejectedInvalid);
  EXPECT_EQ(f.addOdometry(kNaN, Robot::kLeader, 0.1, 0.0).outcome, Outcome::kRejectedInvalid);
  EXPECT_EQ(f.addMarker(0.1, Eigen::Vector2d(kNaN, 0.0), Eigen::Matrix2d::Identity()).outcome,
            Outcome::kRejectedInvalid);
  EXPECT_EQ(f.stats(Sensor::kLeaderOdom).rejected_invalid, 3u);
  EXPECT_EQ(f.stats(Sensor::kLeaderPose).rejected_invalid, 1u);
  EXPECT_EQ(f.stats(Sensor::kMarker).rejected_invalid, 1u);
  const auto after = f.estimate(0.0);
  EXPECT_EQ(before.x, after.x);
  EXPECT_EQ(before.P, after.P);
  EXPECT_TRUE(after.P.allFinite());
}

TEST(AsyncFilter, UnusableCovarianceFallsBackToDefault)
{
  EkfParams p;
  AsyncFilter f(p);
  initialise(f);
  // An all-zero covariance (common from drivers) must not make the filter infinitely confident.
  const auto r = f.addPose(0.1, Robot::kLeader, Eigen::Vector3d(1.62, 0.0, 0.0), Eigen::Matrix3d::Zero());
  EXPECT_EQ(r.outcome, Outcome::kAccepted);
  const auto est = f.estimate(0.1);
  EXPECT_GT(est.P(0, 0), 0.5 * p.default_pose_stddev_xy * p.default_pose_stddev_xy * 0.5);
  EXPECT_LT(std::abs(est.x(0) - 1.61), 0.01);
}

TEST(AsyncFilter, LateMeasurementsReplayToTheInOrderEstimate)
{
  sim::SimConfig cfg;
  cfg.duration = 6.0;
  const auto events = sim::simulate(cfg, 7u);

  AsyncFilter in_order;
  for (const auto& e : events)
    sim::feed(in_order, e);

  // Random arrival delays up to 0.3 s (history is 1 s), including odometry.
  std::mt19937 rng(11u);
  std::uniform_real_distribution<double> delay(0.0, 0.3);
  std::vector<std::pair<double, std::size_t>> arrival;
  for (std::size_t i = 0; i < events.size(); ++i)
    arrival.emplace_back(events[i].stamp + (i % 3 == 0 ? 0.0 : delay(rng)), i);
  std::sort(arrival.begin(), arrival.end());
  AsyncFilter shuffled;
  int late = 0;
  for (const auto& a : arrival)
  {
    const auto r = sim::feed(shuffled, events[a.second]);
    EXPECT_NE(r.outcome, Outcome::kRejectedTooOld);
    late += r.replayed ? 1 : 0;
  }
  EXPECT_GT(late, 100);

  const double t_end = events.back().stamp;
  const auto a = in_order.estimate(t_end);
  const auto b = shuffled.estimate(t_end);
  for (int i = 0; i < 6; ++i)
    EXPECT_NEAR(a.x(i), b.x(i), kReplayTol) << "state " << i;
  EXPECT_LT((a.P - b.P).cwiseAbs().maxCoeff(), kReplayTol);
  for (int s = 0; s < trolley_ekf::kSensorCount; ++s)
    EXPECT_EQ(in_order.stats(static_cast<Sensor>(s)).received, shuffled.stats(static_cast<Sensor>(s)).received);
}

TEST(AsyncFilter, MeasurementsOlderThanTheHistoryAreRejected)
{
  EkfParams p;
  p.history_length = 0.5;
  AsyncFilter f(p);
  initialise(f);
  for (int k = 1; k <= 50; ++k)
  {
    f.addOdometry(0.02 * k, Robot::kLeader, 0.0, 0.0);
    f.addOdometry(0.02 * k, Robot::kFollower, 0.0, 0.0);
  }
  const auto r = f.addPose(0.3, Robot::kLeader, Eigen::Vector3d(1.6, 0.0, 0.0), poseCov());
  EXPECT_EQ(r.outcome, Outcome::kRejectedTooOld);
  EXPECT_NE(r.reason.find("older"), std::string::npos);
  EXPECT_EQ(f.stats(Sensor::kLeaderPose).rejected_old, 1u);
  EXPECT_LE(f.historySize(), 2u * 26u + 1u);
  EXPECT_EQ(f.addPose(0.8, Robot::kLeader, Eigen::Vector3d(1.6, 0.0, 0.0), poseCov()).outcome, Outcome::kAccepted);
}

TEST(AsyncFilter, StalePoseStreamInvalidatesAndNamesTheSensor)
{
  AsyncFilter f;
  initialise(f);
  for (int k = 1; k <= 100; ++k)
  {
    const double t = 0.02 * k;
    f.addOdometry(t, Robot::kLeader, 0.0, 0.0);
    f.addOdometry(t, Robot::kFollower, 0.0, 0.0);
    if (k % 5 == 0)
    {
      f.addPose(t, Robot::kLeader, Eigen::Vector3d(1.6, 0.0, 0.0), poseCov());
      if (t <= 1.0)
        f.addPose(t, Robot::kFollower, Eigen::Vector3d(0.0, 0.0, 0.0), poseCov());
    }
  }
  EXPECT_TRUE(f.health(1.2).valid) << f.health(1.2).status;
  const auto h = f.health(2.0);
  EXPECT_FALSE(h.valid);
  EXPECT_NE(h.status.find("follower pose stale 1.00 s"), std::string::npos) << h.status;
  EXPECT_EQ(h.status.find("leader pose"), std::string::npos) << h.status;
  // The marker is optional by default: its absence is reported but does not invalidate.
  EXPECT_NE(f.health(1.2).status.find("marker never received"), std::string::npos);
  // Stale odometry invalidates too.
  const auto h2 = f.health(2.5);
  EXPECT_NE(h2.status.find("leader odom stale"), std::string::npos) << h2.status;
}

TEST(AsyncFilter, EstimateIsPredictedToTheQueryTime)
{
  AsyncFilter f;
  initialise(f);
  f.addOdometry(0.0, Robot::kLeader, 0.5, 0.0);
  const auto e = f.estimate(0.1);
  EXPECT_NEAR(e.stamp, 0.1, 1e-12);
  EXPECT_NEAR(e.x(0), 1.65, 1e-9);
  EXPECT_NEAR(e.u(0), 0.5, 1e-12);
  const auto late = f.estimate(0.5);  // odometry older than odom_timeout: input dropped
  EXPECT_DOUBLE_EQ(late.u(0), 0.0);
  EXPECT_NEAR(f.time(), 0.0, 1e-12);  // the query did not modify the filter
}

namespace
{
/// Sim time [s] -> wall clock [s] of a simulation at `rtf` times real time.
double wallAt(double t, double rtf)
{
  return 1000.0 + t / rtf;
}

/// Both robots' odometry at 50 Hz and poses at 10 Hz for the 20 ms steps k0..k1 of sim time, each
/// arriving at its stamp (both clocks). `follower` false: the follower's streams are silent (its
/// process starved).
void feed(AsyncFilter& f, int k0, int k1, double rtf, bool follower)
{
  for (int k = k0; k <= k1; ++k)
  {
    const double t = 0.02 * k;
    const trolley::ClockReading at{ t, wallAt(t, rtf) };
    f.addOdometry(t, Robot::kLeader, 0.0, 0.0, at);
    if (follower)
      f.addOdometry(t, Robot::kFollower, 0.0, 0.0, at);
    if (k % 5 == 0)
    {
      f.addPose(t, Robot::kLeader, Eigen::Vector3d(1.6, 0.0, 0.0), poseCov(), at);
      if (follower)
        f.addPose(t, Robot::kFollower, Eigen::Vector3d(0.0, 0.0, 0.0), poseCov(), at);
    }
  }
}
}  // namespace

// Issue 17: at 5x real time a 120 ms scheduling hiccup of the follower's process is 0.6 s of sim
// time. By default (ROS time, the clock of the simulated robots and their watchdogs) that is stale,
// and the status tells it from a dead stream by the wall age; with stale_on_both_clocks it is not.
TEST(AsyncFilter, StalenessByDefaultInRosTimeReportsTheWallAge)
{
  AsyncFilter f;
  initialise(f);
  const double rtf = 5.0;
  feed(f, 1, 50, rtf, true);
  feed(f, 51, 80, rtf, false);
  const trolley::ClockReading hiccup{ 1.6, wallAt(1.6, rtf) };
  const auto h = f.health(hiccup);
  EXPECT_FALSE(h.valid);
  EXPECT_NE(h.status.find("follower odom stale 0.60 s (wall 0.12 s)"), std::string::npos) << h.status;
  EXPECT_EQ(h.status.find("leader"), std::string::npos) << h.status;
}

TEST(AsyncFilter, StalenessOnBothClocksOption)
{
  EkfParams p;
  p.stale_on_both_clocks = true;
  AsyncFilter f(p);
  initialise(f);
  const double rtf = 5.0;
  feed(f, 1, 50, rtf, true);    // all streams until 1.0 s
  feed(f, 51, 80, rtf, false);  // follower silent from 1.0 to 1.6 s of sim time = 0.12 s of wall time
  const trolley::ClockReading hiccup{ 1.6, wallAt(1.6, rtf) };
  const auto h = f.health(hiccup);
  EXPECT_TRUE(h.valid) << h.status;
  const auto a = f.age(Sensor::kFollowerOdom, hiccup);
  EXPECT_EQ(a.freshness, trolley::Freshness::Fresh);
  EXPECT_NEAR(a.ros, 0.6, 1e-9);
  EXPECT_NEAR(a.wall, 0.12, 1e-9);
  // Without a wall clock: ROS time only, stale.
  EXPECT_FALSE(f.health(1.6).valid);
  EXPECT_NE(f.health(1.6).status.find("follower odom stale 0.60 s"), std::string::npos) << f.health(1.6).status;
  // Really gone: stale once the timeout has passed on the wall clock as well (0.5 s wall = 2.5 s sim).
  feed(f, 81, 180, rtf, false);
  const trolley::ClockReading gone{ 3.6, wallAt(3.6, rtf) };
  const auto g = f.health(gone);
  EXPECT_FALSE(g.valid);
  EXPECT_NE(g.status.find("follower odom stale 2.60 s (wall 0.52 s)"), std::string::npos) << g.status;
  EXPECT_NE(g.status.find("follower pose stale"), std::string::npos) << g.status;
  EXPECT_EQ(g.status.find("leader"), std::string::npos) << g.status;
}

TEST(AsyncFilter, StalenessUnchangedWhenTheClocksAgree)
{
  // On a robot ROS time is the wall clock: the two-clock rule gives exactly the old age check.
  AsyncFilter f;
  initialise(f);
  feed(f, 1, 50, 1.0, true);
  feed(f, 51, 100, 1.0, false);
  const double last = f.stats(Sensor::kFollowerOdom).last_stamp;
  for (int i = 0; i <= 100; ++i)
  {
    const double now = last + 0.01 * i;
    const trolley::ClockReading clocks{ now, wallAt(now, 1.0) };
    const bool old_rule = now - last > f.params().odom_timeout;
    EXPECT_EQ(f.age(Sensor::kFollowerOdom, clocks).freshness == trolley::Freshness::Stale, old_rule) << now;
    EXPECT_EQ(f.health(clocks).valid, f.health(now).valid) << now;
  }
}
