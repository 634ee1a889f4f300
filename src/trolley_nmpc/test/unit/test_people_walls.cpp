// Passing never trades wall clearance for person clearance (issue 19): with a corridor from the map, the
// people's reach is capped to the corridor's room and the workspace slack costs an exact penalty, so a
// person beside the path of a corridor is passed closer (never nearer than person_min_gap) or waited for,
// while the assembly keeps the corridor's wall clearance.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "trolley_nmpc/closed_loop.h"
#include "trolley_nmpc/corridor.h"
#include "trolley_nmpc/people.h"

using namespace trolley_nmpc;

namespace
{
constexpr double kHalfWidth = 1.5;  // the corridor's walls at y = +-kHalfWidth [m]

/// Open grid from x = -3 to 14 m with walls |y| >= half_width (5 cm cells).
trolley::Grid corridorMap(double half_width)
{
  trolley::Grid g;
  g.resolution = 0.05;
  g.origin_x = -3.0;
  g.origin_y = -3.0;
  g.width = 340;
  g.height = 120;
  g.data.assign(static_cast<std::size_t>(g.width * g.height), 0);
  for (int cy = 0; cy < g.height; ++cy)
  {
    const double y = g.origin_y + (cy + 0.5) * g.resolution;
    if (std::abs(y) >= half_width)
      for (int cx = 0; cx < g.width; ++cx)
        g.data[static_cast<std::size_t>(cy * g.width + cx)] = 100;
  }
  return g;
}

ClosedLoopConfig corridorConfig()
{
  ClosedLoopConfig cfg;
  for (int i = 0; i <= 40; ++i)
    cfg.path.push_back({ 0.25 * i, 0.0, 0.0 });
  cfg.params.max_cpu_time = 2.0;  // deterministic
  cfg.params.people_avoidance = true;
  cfg.params.real_time_iterations = 1;
  cfg.params.real_time_max_violation = 0.01;
  cfg.params.real_time_recovery = true;
  cfg.params.w_bearing = 3000.0;
  cfg.params.w_bearing_hard = 1.0e6;
  cfg.params.bearing_hard_limit = 0.70;
  cfg.params.w_turn = 20.0;
  cfg.params.max_bearing_rate = 0.8;
  cfg.params.w_max_leader = cfg.params.w_max_follower = 1.0;
  cfg.max_time = 40.0;
  cfg.map = corridorMap(kHalfWidth);
  return cfg;
}

PersonPrediction standing(double x, double y)
{
  PersonPrediction p;
  p.x = x;
  p.y = y;
  p.radius = 0.25;
  return p;
}

/// Smallest wall gap over the run of the corridor's three points, each with its footprint half-width (the
/// clearance the corridor keeps without its margin): robots' circumradius, the stack's half width [m].
double minWallGap(const ClosedLoopConfig& cfg, const ClosedLoopResult& r)
{
  const trolley::AssemblyParams& a = cfg.assembly;
  const double c_end = std::max(std::hypot(0.5 * a.robot_length, 0.5 * a.robot_width), 0.5 * a.trolley_width);
  const double c_mid = 0.5 * a.trolley_width;
  double gap = std::numeric_limits<double>::infinity();
  for (const State& x : r.states)
  {
    gap = std::min({ gap, kHalfWidth - std::abs(x[1]) - c_end, kHalfWidth - std::abs(x[4]) - c_end,
                     kHalfWidth - 0.5 * std::abs(x[1] + x[4]) - c_mid });
  }
  return gap;
}
}  // namespace

TEST(CapPeopleToCorridor, CapsTheReachToTheRoomBesideThePersonAndKeepsTheFloor)
{
  NmpcProblem p;
  p.horizon = 1;
  p.workspace = true;
  p.halfplanes.resize(1);
  // Leader and follower: -1.0 <= y <= 1.2 (left normal +y); the stack midpoint has more room.
  for (int point = 0; point < 3; ++point)
  {
    p.halfplanes[0][2 * point] = { 0.0, 1.0, point == 2 ? 1.3 : 1.2 };
    p.halfplanes[0][2 * point + 1] = { 0.0, -1.0, point == 2 ? 1.1 : 1.0 };
  }
  p.bodies = { { 0.0, 0.4 }, { 1.0, 0.4 }, { 0.5, 0.3 } };
  p.person_slots = 5;
  p.people = { { 3.0, 0.5, 1.5, 0.85 },    // 1.5 m of room to the right, 0.7 m to the left: 1.5 - 0.4
               { 3.0, -1.1, 1.9, 0.85 },   // beyond the right bound: 2.3 m to the left: 1.9 stays
               { 3.0, 0.0, 1.5, 0.85 },    // 1.2 m: 0.8, below the floor
               { 3.0, 0.0, 0.7, 0.7 },     // asks for less than the room
               { 3.0, 0.0, -1.0, 0.0 } };  // inactive
  EXPECT_EQ(capPeopleToCorridor(p), 2);
  EXPECT_NEAR(p.people[0].reach, 1.1, 1e-12);
  EXPECT_NEAR(p.people[1].reach, 1.9, 1e-12);
  EXPECT_NEAR(p.people[2].reach, 0.85, 1e-12);
  EXPECT_NEAR(p.people[3].reach, 0.7, 1e-12);
  EXPECT_LT(p.people[4].reach, 0.0);
  p.workspace = false;  // no corridor: nothing to cap to
  p.people[0].reach = 1.5;
  EXPECT_EQ(capPeopleToCorridor(p), 0);
  EXPECT_NEAR(p.people[0].reach, 1.5, 1e-12);
}

TEST(CorridorHalfPlanes, BoundAtRangeTurnsAnOpenSideIntoAWallAtTheSearchedRange)
{
  const trolley::Grid g = corridorMap(kHalfWidth);
  HalfPlane open[2], bounded[2];
  corridorHalfPlanes(g, 5.0, 0.0, 0.0, 0.4, 1.0, open);  // walls 1.5 m away: beyond the 1.0 m searched
  corridorHalfPlanes(g, 5.0, 0.0, 0.0, 0.4, 1.0, bounded, true);
  EXPECT_EQ(open[0].b, kUnbounded);
  EXPECT_EQ(open[1].b, kUnbounded);
  EXPECT_NEAR(bounded[0].b, 0.6, 1e-9);
  EXPECT_NEAR(bounded[1].b, 0.6, 1e-9);
}

/// A person standing 0.5 m left of the path in a 3 m corridor: keeping the social distance (0.8 m plus
/// the prediction's inflation) would need the assembly's right side beyond the right wall's margin.
TEST(PeopleWallsClosedLoop, APersonBesideTheCorridorNeverPushesTheAssemblyIntoTheWallMargin)
{
  ClosedLoopConfig cfg = corridorConfig();
  const std::vector<PersonPrediction> person = { standing(5.0, 0.5) };
  cfg.people = [person](double) { return person; };
  const State start = assemblyAt(cfg.path.front(), cfg.assembly.stackLength());
  const ClosedLoopResult r = runClosedLoop(cfg, start);
  const double gap = minWallGap(cfg, r);
  EXPECT_TRUE(r.reached) << "final distance " << r.final_goal_distance;
  EXPECT_EQ(r.bound_violations, 0) << r.first_violation;
  // The real-time iterations may leave real_time_max_violation (1 cm) and the constraint holds at the stages
  // only: up to 2 cm of the 5 cm margin (measured 3.4 cm from the wall), never the wall itself.
  EXPECT_GE(gap, cfg.params.clearance_margin - 0.02) << "the corridor's wall clearance is kept";
  EXPECT_GE(r.min_person_clearance, cfg.params.person_min_gap - 0.05) << "passed closer, but not too close";
  std::printf("[ walls ] min wall gap %.3f m, min person clearance %.3f m, time to goal %.2f s\n", gap,
              r.min_person_clearance, r.time_to_goal);
}

/// A person standing on the path in the same corridor: no way past at person_min_gap; the assembly keeps its
/// wall clearance and holds back (the behavior selector yields here).
TEST(PeopleWallsClosedLoop, APersonOnTheCorridorsPathHoldsTheAssemblyBackInsideTheCorridor)
{
  ClosedLoopConfig cfg = corridorConfig();
  cfg.max_time = 20.0;
  const std::vector<PersonPrediction> person = { standing(6.0, 0.0) };
  cfg.people = [person](double) { return person; };
  const State start = assemblyAt(cfg.path.front(), cfg.assembly.stackLength());
  const ClosedLoopResult r = runClosedLoop(cfg, start);
  EXPECT_EQ(r.bound_violations, 0) << r.first_violation;
  EXPECT_GE(minWallGap(cfg, r), cfg.params.clearance_margin - 0.01);
  // Soft terms against a reference that keeps running ahead: a few cm of slack (measured 0.54 m); issue 19's
  // target is 0.5 m (and the behavior selector yields here).
  EXPECT_GE(r.min_person_clearance, 0.5);
  EXPECT_GT(r.final_state[0], 2.0) << "it did drive toward the person";
  std::printf("[ walls ] on the path: min wall gap %.3f m, min person clearance %.3f m, leader at x %.2f\n",
              minWallGap(cfg, r), r.min_person_clearance, r.final_state[0]);
}
