// The planner's transport monitor (transport_monitor.h): progress, goal reached, replanning after a
// map change or a blocked path; each verdict asserted as its enum.
#include <gtest/gtest.h>

#include <vector>

#include "trolley_hybrid_astar/transport_monitor.h"

using namespace trolley_hybrid_astar;
using V = TransportMonitor::Verdict;

namespace
{
/// A straight path along x every 0.25 m from 0 to `length` [m].
std::vector<Pose2> straight(double length)
{
  std::vector<Pose2> p;
  for (int k = 0; k * 0.25 <= length + 1e-9; ++k)
    p.push_back({ k * 0.25, 0.0, 0.0 });
  return p;
}

int neverBlocked(const std::vector<Pose2>&, std::size_t)
{
  return -1;
}

TransportMonitor monitorOn(double length)
{
  TransportMonitor m;
  m.start({ length, 0.0, 0.0 }, 0.3);
  m.setPath(straight(length));
  return m;
}
}  // namespace

TEST(TransportMonitor, IdleWithoutAPath)
{
  TransportMonitor m;
  m.start({ 5.0, 0.0, 0.0 }, 0.3);
  EXPECT_EQ(m.check({ 0.0, 0.0, 0.0 }, 0.0, 0.0, 0.05, neverBlocked).verdict, V::kIdle);
}

TEST(TransportMonitor, ProgressAndDistanceRemaining)
{
  auto m = monitorOn(10.0);
  EXPECT_DOUBLE_EQ(m.pathLength(), 10.0);
  const auto c = m.check({ 2.6, 0.1, 0.0 }, 0.5, 0.5, 0.05, neverBlocked);
  EXPECT_EQ(c.verdict, V::kOnTrack);
  EXPECT_EQ(c.progress, 10u) << "nearest waypoint (2.5, 0)";
  EXPECT_NEAR(c.distance_remaining, 7.5 + std::hypot(0.1, 0.1), 1e-12);
  EXPECT_NEAR(c.to_goal, std::hypot(7.4, 0.1), 1e-12);
}

TEST(TransportMonitor, ProgressLooksOnlyAWindowAhead)
{
  // A path that comes back past its start: at the start only the window ahead counts.
  TransportMonitor m;
  std::vector<Pose2> loop = straight(20.0);
  loop.push_back({ 0.0, 0.0, 0.0 });
  m.start({ 0.0, 0.0, 0.0 }, 0.3);
  m.setPath(loop);
  auto c = m.check({ 11.0, 0.0, 0.0 }, 0.5, 0.5, 0.05, neverBlocked);
  EXPECT_EQ(c.progress, TransportMonitor::kWindow - 1) << "the nearest waypoint within 40 of the last progress";
  c = m.check({ 11.0, 0.0, 0.0 }, 0.5, 0.5, 0.05, neverBlocked);
  EXPECT_EQ(c.progress, 44u);
}

TEST(TransportMonitor, ReachedOnlyWithinToleranceAndStopped)
{
  auto m = monitorOn(5.0);
  EXPECT_EQ(m.check({ 4.8, 0.0, 0.0 }, 0.2, 0.0, 0.05, neverBlocked).verdict, V::kOnTrack) << "leader moving";
  EXPECT_EQ(m.check({ 4.8, 0.0, 0.0 }, 0.0, -0.2, 0.05, neverBlocked).verdict, V::kOnTrack) << "follower moving";
  EXPECT_EQ(m.check({ 4.6, 0.0, 0.0 }, 0.0, 0.0, 0.05, neverBlocked).verdict, V::kOnTrack) << "0.4 m from the goal";
  const auto c = m.check({ 4.8, 0.0, 0.0 }, 0.01, -0.01, 0.05, neverBlocked);
  EXPECT_EQ(c.verdict, V::kReached);
  EXPECT_NEAR(c.to_goal, 0.2, 1e-12);
}

TEST(TransportMonitor, MapChangeReplansOnceAndReachedComesFirst)
{
  auto m = monitorOn(5.0);
  m.mapChanged();
  EXPECT_EQ(m.check({ 1.0, 0.0, 0.0 }, 0.5, 0.5, 0.05, neverBlocked).verdict, V::kReplanMapped);
  EXPECT_EQ(m.check({ 1.0, 0.0, 0.0 }, 0.5, 0.5, 0.05, neverBlocked).verdict, V::kOnTrack) << "reported once";
  m.mapChanged();
  EXPECT_EQ(m.check({ 5.0, 0.0, 0.0 }, 0.0, 0.0, 0.05, neverBlocked).verdict, V::kReached);
}

TEST(TransportMonitor, BlockedPathAheadReplansFromTheProgress)
{
  auto m = monitorOn(5.0);
  std::size_t asked_from = 99;
  const auto c = m.check({ 1.0, 0.0, 0.0 }, 0.5, 0.5, 0.05, [&asked_from](const std::vector<Pose2>&, std::size_t from) {
    asked_from = from;
    return 12;
  });
  EXPECT_EQ(c.verdict, V::kReplanBlocked);
  EXPECT_EQ(c.blocked, 12);
  EXPECT_EQ(asked_from, 4u) << "checked from the waypoint reached";
}

TEST(TransportMonitor, NewGoalClearsPathAndPendingMapChange)
{
  auto m = monitorOn(5.0);
  m.mapChanged();
  m.start({ 3.0, 0.0, 0.0 }, 0.5);
  EXPECT_TRUE(m.path().empty());
  EXPECT_DOUBLE_EQ(m.tolerance(), 0.5);
  m.setPath(straight(3.0));
  EXPECT_EQ(m.check({ 0.0, 0.0, 0.0 }, 0.5, 0.5, 0.05, neverBlocked).verdict, V::kOnTrack);
}
