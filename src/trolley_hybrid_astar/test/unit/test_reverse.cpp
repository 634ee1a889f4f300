// Unit tests of reverse planning (issue 19 part 3): goals that need reversing (a dead end, a tight
// turn-around) are planned with cusps that both robots can drive, checked by the independent
// validator; forward-only, the same goals are NO_PATH at once, not TIMEOUT after the budget.
#include <gtest/gtest.h>

#include <cmath>

#include "test_maps.h"
#include "test_planning.h"
#include "trolley_hybrid_astar/angles.h"
#include "trolley_hybrid_astar/path_validator.h"
#include "trolley_hybrid_astar/planner_core.h"

using namespace trolley_hybrid_astar;
using test_planning::assembly;

namespace
{
PlannerParams params(bool reverse)
{
  PlannerParams p;
  p.max_steer = 35.0 * M_PI / 180.0;  // config/planner.yaml
  p.allow_reverse = reverse;
  return p;
}

ValidationOptions options(const PlannerParams& p, const trolley::AssemblyParams& a)
{
  ValidationOptions o = test_planning::validation(p, a);
  o.allow_reverse = p.allow_reverse;
  return o;
}

/// A successful, valid path from start to goal with at least one cusp, every chord on either side
/// of every cusp within the steer limit (both robots stop there and re-steer, nothing jumps).
void expectDrivableReversePath(const trolley::Grid& g, const trolley::AssemblyParams& a, const PlannerParams& p,
                               const PlanResult& r, const Pose2& start, const Pose2& goal)
{
  ASSERT_EQ(r.code, PlanCode::SUCCEEDED) << r.message;
  ASSERT_GE(r.path.size(), 3u);
  EXPECT_NEAR(r.path.front().x, start.x, 1e-6);
  EXPECT_NEAR(r.path.front().y, start.y, 1e-6);
  EXPECT_LT(std::hypot(r.path.back().x - goal.x, r.path.back().y - goal.y), 0.06);
  EXPECT_LT(std::fabs(normalizeYaw(r.path.back().theta - goal.theta)), 0.06);
  for (std::size_t k = 1; k < r.path.size(); ++k)
    EXPECT_LE(std::hypot(r.path[k].x - r.path[k - 1].x, r.path[k].y - r.path[k - 1].y), p.waypoint_spacing + 1e-6) << k;
  const ValidationReport v = validatePath(g, a, r.path, options(p, a));
  EXPECT_TRUE(v.valid) << v.reason;
  EXPECT_LE(v.max_steer_rad, p.max_steer + 0.035);
  const std::vector<std::size_t> cusps = cuspIndices(r.path);
  ASSERT_GE(cusps.size(), 1u) << "the goal needs a direction change";
  for (std::size_t k : cusps)
  {
    SCOPED_TRACE("cusp at waypoint " + std::to_string(k));
    for (std::size_t i : { k - 1, k })
    {
      double pl = 0.0, pf = 0.0;
      ASSERT_TRUE(recoverSteers(r.path[i], r.path[i + 1], a.stackLength(), true, pl, pf));
      EXPECT_LE(std::fabs(pl), p.max_steer + 0.035) << i;
      EXPECT_LE(std::fabs(pf), p.max_steer + 0.035) << i;
    }
    // Forward on one side, reverse on the other.
    EXPECT_NE(travelDirection(r.path[k - 1], r.path[k]), travelDirection(r.path[k], r.path[k + 1]));
  }
}
}  // namespace

TEST(Reverse, BacksOutOfADeadEnd)
{
  // Facing the closed end of a corridor too narrow to turn in: back out, then drive to the goal.
  const trolley::Grid g = test_maps::deadEnd();
  const auto a = assembly(5);
  const PlannerParams p = params(true);
  PlannerCore core(a, p);
  core.setMap(g);
  const Pose2 s{ 11.0, 5.0, 0.0 }, goal{ 3.0, 5.0, M_PI };
  const PlanResult r = core.plan(s, goal);
  expectDrivableReversePath(g, a, p, r, s, goal);
}

TEST(Reverse, BacksIntoADeadEnd)
{
  // The goal faces out of the dead end: the assembly has to back into it.
  const trolley::Grid g = test_maps::deadEnd();
  const auto a = assembly(5);
  const PlannerParams p = params(true);
  PlannerCore core(a, p);
  core.setMap(g);
  const Pose2 s{ 3.0, 5.0, 0.0 }, goal{ 11.0, 5.0, M_PI };
  const PlanResult r = core.plan(s, goal);
  expectDrivableReversePath(g, a, p, r, s, goal);
}

TEST(Reverse, TurnsAroundInABay)
{
  const trolley::Grid g = test_maps::turnAround();
  const auto a = assembly(5);
  const PlannerParams p = params(true);
  PlannerCore core(a, p);
  core.setMap(g);
  const Pose2 s{ 6.0, 2.75, 0.0 }, goal{ 6.0, 2.75, M_PI };
  const PlanResult r = core.plan(s, goal);
  expectDrivableReversePath(g, a, p, r, s, goal);
}

TEST(Reverse, ForwardOnlyIsNoPathAtOnce)
{
  // The same three goals without reverse: NO_PATH with few expansions (the start's forward reach
  // or the goal's backward flood is exhausted), never TIMEOUT after the budget.
  const auto a = assembly(5);
  const struct
  {
    trolley::Grid grid;
    Pose2 start, goal;
  } cases[] = { { test_maps::deadEnd(), { 11.0, 5.0, 0.0 }, { 3.0, 5.0, M_PI } },
                { test_maps::deadEnd(), { 3.0, 5.0, 0.0 }, { 11.0, 5.0, M_PI } },
                { test_maps::turnAround(), { 6.0, 2.75, 0.0 }, { 6.0, 2.75, M_PI } } };
  int i = 0;
  for (const auto& c : cases)
  {
    SCOPED_TRACE(i++);
    PlannerParams p = params(false);
    p.time_budget = 10.0;
    PlannerCore core(a, p);
    core.setMap(c.grid);
    const PlanResult r = core.plan(c.start, c.goal);
    EXPECT_EQ(r.code, PlanCode::NO_PATH) << r.message;
    EXPECT_TRUE(r.path.empty());
    EXPECT_LT(r.expansions, 2000) << r.message;
    EXPECT_LT(r.plan_ms, 2000.0) << "a fraction of the budget even on a loaded machine";
  }
}

TEST(Reverse, ValidatorRejectsAChordAcrossACusp)
{
  // Forward 0.25 m on a left arc, then back 0.20 m on a right arc: as waypoints (with the cusp)
  // every chord is within the limit; dropping the cusp waypoint leaves one chord that no
  // constant-steer arc drives within the limit (what the old resampling produced).
  const auto a = assembly(5);
  const AssemblyKinematics kin(a.stackLength(), 35.0 * M_PI / 180.0);
  const double m = kin.maxSteer();
  const Pose2 p0{ 0.0, 0.0, 0.0 };
  const Pose2 p1 = kin.propagate(p0, m, -m, 0.25);
  const Pose2 p2 = kin.propagate(p1, -m, m, -0.20);
  double pl = 0.0, pf = 0.0;
  for (const auto& chord : { std::make_pair(p0, p1), std::make_pair(p1, p2) })
  {
    ASSERT_TRUE(recoverSteers(chord.first, chord.second, a.stackLength(), true, pl, pf));
    EXPECT_LE(std::max(std::fabs(pl), std::fabs(pf)), m + 1e-6);
  }
  ASSERT_EQ(cuspIndices({ p0, p1, p2 }), std::vector<std::size_t>{ 1 });
  const bool feasible = recoverSteers(p0, p2, a.stackLength(), true, pl, pf);
  EXPECT_TRUE(!feasible || std::max(std::fabs(pl), std::fabs(pf)) > m + 0.035) << pl << " " << pf;
}
