// Replanning around unmapped static objects (issue 19, replan.h, replan_supervisor.h): the local
// layer, the path helpers (predicted start, splice, truncation), the patience and the supervisor on
// PlannerCore with a blocked open hall (replanned around) and a blocked corridor (stop, wait,
// BLOCKED after the patience; the transport continues when the object leaves).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "test_maps.h"
#include "test_planning.h"
#include "trolley_common/param_drift.h"
#include "trolley_hybrid_astar/replan_supervisor.h"

using namespace trolley_hybrid_astar;
using Outcome = ReplanSupervisor::Outcome;

namespace
{
std::vector<Pose2> straight(double x0, double x1, double y)
{
  std::vector<Pose2> p;
  for (double x = x0; x <= x1 + 1e-9; x += 0.25)
    p.push_back({ x, y, 0.0 });
  return p;
}

ObservedObstacle staticAt(std::uint32_t id, double x, double y, double r)
{
  return { id, true, x, y, r };
}

int occupiedCells(const trolley::Grid& g)
{
  int n = 0;
  for (int8_t v : g.data)
    n += v >= 65;
  return n;
}

/// Smallest distance from any waypoint (reference point) to (x, y) [m].
double minDistance(const std::vector<Pose2>& path, double x, double y)
{
  double d = 1e9;
  for (const Pose2& p : path)
    d = std::min(d, std::hypot(p.x - x, p.y - y));
  return d;
}
}  // namespace

TEST(LocalLayer, OnlyStaticFiniteObjectsEnterAndMovesAreNoticed)
{
  LocalLayer layer;
  EXPECT_TRUE(layer.update({ staticAt(1, 5.0, 2.0, 0.3),
                             { 2, false, 6.0, 2.0, 0.3 },
                             staticAt(3, NAN, 1.0, 0.3),
                             staticAt(4, 1.0, 1.0, -1.0) },
                           10.0));
  ASSERT_EQ(layer.obstacles().size(), 1u);
  EXPECT_EQ(layer.obstacles()[0].id, 1u);
  EXPECT_FALSE(layer.update({ staticAt(1, 5.05, 2.0, 0.3) }, 10.1)) << "jitter below move_tolerance";
  EXPECT_DOUBLE_EQ(layer.obstacles()[0].last_seen, 10.1);
  EXPECT_TRUE(layer.update({ staticAt(1, 5.5, 2.0, 0.3) }, 10.2)) << "moved by 0.5 m";
  EXPECT_DOUBLE_EQ(layer.obstacles()[0].x, 5.5);
  EXPECT_TRUE(layer.update({ staticAt(1, 5.5, 2.0, 0.8) }, 10.3)) << "grew by 0.5 m";
  EXPECT_TRUE(layer.update({ staticAt(1, 5.5, 2.0, 0.3) }, 10.4)) << "shrank in place by 0.5 m: stamped smaller";
  EXPECT_FALSE(layer.update({ staticAt(1, 5.5, 2.0, 0.2) }, 10.5)) << "shrank by 0.1 m only";
  EXPECT_DOUBLE_EQ(layer.obstacles()[0].radius, 0.3);
  double gap = 0.0;
  ASSERT_NE(layer.nearest(5.5, 3.0, &gap), nullptr);
  EXPECT_NEAR(gap, 1.0 - 0.3 - ReplanParams().inflation, 1e-12);
}

TEST(LocalLayer, ClearedWhenNoLongerReportedAsStatic)
{
  ReplanParams p;
  p.clear_time = 1.0;
  LocalLayer layer(p);
  layer.update({ staticAt(7, 5.0, 2.0, 0.3) }, 0.0);
  layer.update({ { 7, false, 5.0, 2.0, 0.3 } }, 0.5);  // still tracked, but moving again: not refreshed
  EXPECT_FALSE(layer.expire(0.9));
  EXPECT_TRUE(layer.expire(1.1));
  EXPECT_TRUE(layer.empty());
}

TEST(LocalLayer, MaxObstacles)
{
  ReplanParams p;
  p.max_obstacles = 2;
  LocalLayer layer(p);
  layer.update({ staticAt(1, 1, 1, 0.2), staticAt(2, 2, 1, 0.2), staticAt(3, 3, 1, 0.2) }, 0.0);
  EXPECT_EQ(layer.obstacles().size(), 2u);
}

TEST(LocalLayer, ComposeStampsInflatedDiscsInsideTheGrid)
{
  const trolley::Grid map = test_maps::walled(10.0, 6.0);
  const int walls = occupiedCells(map);
  LocalLayer layer;  // inflation 0.15
  layer.update({ staticAt(1, 5.0, 3.0, 0.35), staticAt(2, 0.1, 0.1, 0.5) /* at the corner, half outside */ }, 0.0);
  const trolley::Grid g = layer.compose(map);
  ASSERT_EQ(g.data.size(), map.data.size());
  int cx, cy;
  ASSERT_TRUE(g.worldToCell(5.0, 3.0, cx, cy));
  EXPECT_GE(g.at(cx, cy), 65);
  ASSERT_TRUE(g.worldToCell(5.0 + 0.45, 3.0, cx, cy));
  EXPECT_GE(g.at(cx, cy), 65) << "inside radius + inflation (0.5 m)";
  ASSERT_TRUE(g.worldToCell(5.0 + 0.6, 3.0, cx, cy));
  EXPECT_EQ(g.at(cx, cy), 0) << "outside the inflated disc";
  // Disc 1: pi (0.5 m)^2 / (0.05 m)^2 ~ 314 cells; disc 2 (r 0.65 m, centre 0.1 m inside the corner)
  // adds its part inside the grid, ~0.47 m^2 = 190 cells less the border walls.
  const int added = occupiedCells(g) - walls;
  EXPECT_GT(added, 290 + 130);
  EXPECT_LT(added, 340 + 220);
  EXPECT_EQ(occupiedCells(layer.compose(map)), occupiedCells(g)) << "the static map itself is not changed";
  LocalLayer off_map;
  off_map.update({ staticAt(3, -50.0, 80.0, 0.5) }, 0.0);
  EXPECT_EQ(occupiedCells(off_map.compose(map)), walls);
}

TEST(ReplanPath, IndexAheadTruncateSplice)
{
  const std::vector<Pose2> path = straight(0.0, 10.0, 0.0);  // 41 waypoints, 0.25 m apart
  EXPECT_EQ(indexAhead(path, 4, 1.0), 8u);
  EXPECT_EQ(indexAhead(path, 4, 0.0), 4u);
  EXPECT_EQ(indexAhead(path, 4, 100.0), 40u);
  // Blocked at waypoint 24 (x = 6): the truncated path from 4 (x = 1) ends 0.5 m before, at x = 5.5.
  const std::vector<Pose2> t = truncateBefore(path, 4, 24, 0.5);
  ASSERT_EQ(t.size(), 19u);
  EXPECT_DOUBLE_EQ(t.front().x, 1.0);
  EXPECT_DOUBLE_EQ(t.back().x, 5.5);
  EXPECT_TRUE(truncateBefore(path, 22, 24, 0.5).empty()) << "already within stop_distance: stop where it is";
  EXPECT_TRUE(truncateBefore(path, 24, 24, 0.5).empty());
  const std::vector<Pose2> tail{ { 3.0, 0.0, 0.0 }, { 3.2, 0.3, 0.3 }, { 3.4, 0.6, 0.3 } };
  const std::vector<Pose2> s = splice(path, 4, 12, tail);
  ASSERT_EQ(s.size(), 9u + 2u);
  EXPECT_DOUBLE_EQ(s[8].x, 3.0);
  EXPECT_DOUBLE_EQ(s[9].y, 0.3);
}

TEST(ReplanPath, PredictedStartMovingAndCurrentPoseStanding)
{
  const std::vector<Pose2> path = straight(0.0, 10.0, 0.0);
  ReplanParams p;
  p.lookahead_time = 2.0;
  const Pose2 current{ 1.05, 0.02, 0.01 };
  const ReplanStart standing = replanStart(path, 4, current, 0.01, -0.01, 0.02, p);
  EXPECT_FALSE(standing.moving());
  EXPECT_DOUBLE_EQ(standing.pose.x, 1.05);
  const ReplanStart moving = replanStart(path, 4, current, 0.5, 0.5, 0.02, p);
  ASSERT_TRUE(moving.moving());
  EXPECT_EQ(moving.index, 8u) << "0.5 m/s x 2 s = 1 m = 4 waypoints ahead";
  EXPECT_DOUBLE_EQ(moving.pose.x, 2.0);
}

TEST(BlockagePatience, RetryPeriodPatienceAndReplans)
{
  ReplanParams p;
  p.retry_period = 1.0;
  p.patience = 5.0;
  BlockagePatience b;
  EXPECT_FALSE(b.waiting());
  EXPECT_FALSE(b.retryDue(100.0, p));
  b.failed(10.0);
  EXPECT_TRUE(b.waiting());
  EXPECT_FALSE(b.retryDue(10.5, p));
  EXPECT_TRUE(b.retryDue(11.0, p));
  b.failed(11.0);
  EXPECT_FALSE(b.retryDue(11.5, p));
  EXPECT_FALSE(b.exhausted(14.9, p));
  EXPECT_TRUE(b.exhausted(15.0, p)) << "measured from the first failure, not the last retry";
  EXPECT_DOUBLE_EQ(b.waited(13.0), 3.0);
  b.succeeded();
  EXPECT_FALSE(b.waiting());
  EXPECT_EQ(b.replans(), 1u);
  b.reset();
  EXPECT_EQ(b.replans(), 0u);
}

TEST(ReplanParams, TableValidatesAndPlannerYamlBlockMatches)
{
  EXPECT_NO_THROW(ReplanParams().validate());
  ReplanParams p;
  p.retry_period = 0.0;
  try
  {
    p.validate();
    FAIL() << "retry_period 0 accepted";
  }
  catch (const std::invalid_argument& e)
  {
    EXPECT_TRUE(test_planning::contains(e.what(), "retry_period")) << e.what();
  }
  const auto yaml = trolley::yamlValues(TROLLEY_PLANNER_YAML, "replanning");
  EXPECT_EQ(yaml.size(), replanParamTable().entries().size());
  EXPECT_EQ(trolley::yamlDrift(yaml, replanParamTable()), "");
}

// ---- the supervisor on the real planner --------------------------------------------------------

class Supervisor : public ::testing::Test
{
protected:
  void SetUpFor(const trolley::Grid& map, const Pose2& start, const Pose2& goal)
  {
    ReplanParams rp;
    rp.retry_period = 1.0;
    rp.patience = 5.0;
    core = std::make_unique<PlannerCore>(test_planning::assembly(3), PlannerParams());
    sup = std::make_unique<ReplanSupervisor>(*core, monitor, rp);
    sup->setStaticMap(map);
    const PlanResult r = core->plan(start, goal);
    ASSERT_EQ(r.code, PlanCode::SUCCEEDED) << r.message;
    monitor.start(goal, 0.3);
    monitor.setPath(r.path);
    planned = r.path;
  }
  TransportMonitor::Check check(const Pose2& ref)
  {
    return monitor.check(ref, 0.0, 0.0, 0.02,
                         [this](const std::vector<Pose2>& p, std::size_t from) { return core->firstBlocked(p, from); });
  }
  TransportMonitor monitor;
  std::unique_ptr<PlannerCore> core;
  std::unique_ptr<ReplanSupervisor> sup;
  std::vector<Pose2> planned;  ///< the path before any blockage
};

TEST_F(Supervisor, OpenHallBlockageIsReplannedAroundFromThePredictedPose)
{
  const Pose2 start{ 3.0, 5.0, 0.0 }, goal{ 21.0, 5.0, 0.0 };
  SetUpFor(test_maps::walled(24.0, 10.0), start, goal);
  EXPECT_EQ(check(start).verdict, TransportMonitor::Verdict::kOnTrack);
  sup->observe({ staticAt(12, 12.0, 5.0, 0.4) }, 0.0);
  EXPECT_EQ(check(start).verdict, TransportMonitor::Verdict::kOnTrack) << "not applied before sync()";
  ASSERT_TRUE(sup->sync(0.1));
  const std::vector<Pose2> old_path = monitor.path();
  const TransportMonitor::Check c = check(start);
  ASSERT_EQ(c.verdict, TransportMonitor::Verdict::kReplanBlocked);
  // Moving at 0.5 m/s: the new path keeps the old one for the 1 s lookahead (0.5 m) and goes on from there.
  const ReplanSupervisor::Result r = sup->onBlocked(c, start, 0.5, 0.5, 0.02, 0.1);
  ASSERT_EQ(r.outcome, Outcome::kReplanned) << r.status;
  EXPECT_TRUE(test_planning::contains(r.status, "static obstacle 12")) << r.status;
  EXPECT_EQ(sup->replans(), 1u);
  const std::vector<Pose2>& p = monitor.path();
  ASSERT_GT(p.size(), 3u);
  for (std::size_t k = 0; k <= 2; ++k)
    EXPECT_DOUBLE_EQ(p[k].x, old_path[c.progress + k].x) << "the part being driven is kept";
  EXPECT_EQ(core->firstBlocked(p, 0), -1) << "free on map + layer";
  EXPECT_GT(minDistance(p, 12.0, 5.0), 0.4 + 0.15);
  EXPECT_NEAR(p.back().x, goal.x, 0.06);
  EXPECT_FALSE(sup->waiting());
}

TEST_F(Supervisor, BlockedCorridorStopsWaitsAndEndsBlockedOrContinuesWhenTheObjectLeaves)
{
  trolley::Grid map = test_maps::walled(24.0, 10.0);
  test_maps::fill(map, 0.0, 0.0, 24.0, 3.9);  // corridor y in [3.9, 6.1]
  test_maps::fill(map, 0.0, 6.1, 24.0, 10.0);
  const Pose2 start{ 3.0, 5.0, 0.0 }, goal{ 21.0, 5.0, 0.0 };
  SetUpFor(map, start, goal);
  sup->observe({ staticAt(5, 12.0, 5.0, 0.9) }, 0.0);
  ASSERT_TRUE(sup->sync(0.0));
  TransportMonitor::Check c = check(start);
  ASSERT_EQ(c.verdict, TransportMonitor::Verdict::kReplanBlocked);
  const double blocked_x = monitor.path()[c.blocked].x;
  ReplanSupervisor::Result r = sup->onBlocked(c, start, 0.0, 0.0, 0.02, 0.0);
  ASSERT_EQ(r.outcome, Outcome::kWaiting) << r.status;
  EXPECT_TRUE(sup->waiting());
  EXPECT_TRUE(test_planning::contains(r.status, "no way around")) << r.status;
  ASSERT_FALSE(monitor.path().empty());
  EXPECT_NEAR(monitor.path().front().x, start.x, 0.2);
  EXPECT_LE(monitor.path().back().x, blocked_x - 0.5 + 1e-9) << "stops stop_distance before the blockage";
  EXPECT_EQ(core->firstBlocked(monitor.path(), 0), -1);
  // Retries every second; the patience (5 s) runs out: BLOCKED naming the object.
  EXPECT_EQ(sup->whileWaiting(start, 0.0, 0.0, 0.02, 0.5).outcome, Outcome::kNone);
  r = sup->whileWaiting(start, 0.0, 0.0, 0.02, 1.0);
  EXPECT_EQ(r.outcome, Outcome::kNone);
  EXPECT_TRUE(test_planning::contains(r.status, "still blocked")) << r.status;
  r = sup->whileWaiting(start, 0.0, 0.0, 0.02, 5.0);
  ASSERT_EQ(r.outcome, Outcome::kBlocked);
  EXPECT_TRUE(test_planning::contains(r.status, "static obstacle 5")) << r.status;
  EXPECT_TRUE(test_planning::contains(r.status, "patience 5.0 s")) << r.status;

  // Same again, but the cart leaves after 2 s: the next retry finds the way, the transport goes on.
  sup->reset();
  monitor.setPath(planned);
  sup->observe({ staticAt(5, 12.0, 5.0, 0.9) }, 10.0);
  sup->sync(10.0);
  c = check(start);
  ASSERT_EQ(sup->onBlocked(c, start, 0.0, 0.0, 0.02, 10.0).outcome, Outcome::kWaiting);
  EXPECT_FALSE(sup->sync(11.0)) << "still within clear_time";
  EXPECT_TRUE(sup->sync(12.0)) << "not reported for clear_time: cleared";
  r = sup->whileWaiting(start, 0.0, 0.0, 0.02, 12.0);
  ASSERT_EQ(r.outcome, Outcome::kReplanned) << r.status;
  EXPECT_FALSE(sup->waiting());
  EXPECT_NEAR(monitor.path().back().x, goal.x, 0.06);  // the search goal region
  EXPECT_EQ(core->firstBlocked(monitor.path(), 0), -1);
}
