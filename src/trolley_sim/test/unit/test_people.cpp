// Social-force people avoid walls, each other and the assembly.
#include <gtest/gtest.h>

#include <cmath>

#include "test_helpers.h"

using namespace trolley_sim;

TEST(People, WalkTheirRouteAndKeepOffTheWalls)
{
  // Corridor 12 x 2.4 m; the route runs along it close to one wall.
  trolley::Grid g = test::room(12, 2.4);
  World world(g, 2.0);
  world.buildDistanceField(2.0);
  PeopleParams pp;
  Crowd crowd(pp);
  crowd.add({ 1.0, 0.45 }, { { 11.0, 0.45 }, { 1.0, 0.45 } }, 1.2);
  double min_wall = 1e9, max_x = 0.0;
  for (int i = 0; i < 1000; ++i)
  {
    crowd.step(0.01, world, {});
    const Person& p = crowd.people()[0];
    min_wall = std::min(min_wall, world.wallDistance(p.position));
    max_x = std::max(max_x, p.position.x);
    ASSERT_FALSE(world.discHitsWall(p.position, pp.radius)) << "step " << i;
  }
  EXPECT_GT(max_x, 9.5);                  // walked the corridor
  EXPECT_GT(min_wall, pp.radius);          // never touched a wall
}

TEST(People, PassEachOtherWithoutContact)
{
  trolley::Grid g = test::room(14, 4);
  World world(g, 2.0);
  world.buildDistanceField(2.0);
  PeopleParams pp;
  Crowd crowd(pp);
  crowd.add({ 1.0, 2.05 }, { { 13.0, 2.05 } }, 1.0);
  crowd.add({ 13.0, 1.95 }, { { 1.0, 1.95 } }, 1.0);
  double min_d = 1e9;
  for (int i = 0; i < 1600; ++i)
  {
    crowd.step(0.01, world, {});
    const auto& ps = crowd.people();
    min_d = std::min(min_d, std::hypot(ps[0].position.x - ps[1].position.x, ps[0].position.y - ps[1].position.y));
  }
  EXPECT_GT(min_d, 2.0 * pp.radius);
  EXPECT_GT(crowd.people()[0].position.x, 11.0);  // both got past
  EXPECT_LT(crowd.people()[1].position.x, 3.0);
}

TEST(People, StepAroundAStandingRobot)
{
  trolley::Grid g = test::room(14, 6);
  World world(g, 2.0);
  world.buildDistanceField(2.0);
  PeopleParams pp;
  Crowd crowd(pp);
  crowd.add({ 1.0, 3.05 }, { { 13.0, 3.05 } }, 1.0);
  const OrientedBox robot{ { 7.0, 3.0 }, 0.0, 0.3, 0.25 };
  double min_d = 1e9;
  for (int i = 0; i < 2000; ++i)
  {
    crowd.step(0.01, world, { robot });
    min_d = std::min(min_d, distanceToBox(robot, crowd.people()[0].position));
  }
  EXPECT_GT(min_d, pp.radius);
  EXPECT_GT(crowd.people()[0].position.x, 11.0);
}

TEST(People, SpawnAlongTheRouteIsSeeded)
{
  PersonGroup g;
  g.count = 4;
  g.route = { { 0, 0 }, { 10, 0 } };
  g.spacing = 3.0;
  std::mt19937_64 r1(5), r2(5);
  Crowd a, b;
  a.spawn({ g }, r1);
  b.spawn({ g }, r2);
  ASSERT_EQ(a.people().size(), 4u);
  for (std::size_t i = 0; i < 4; ++i)
  {
    EXPECT_DOUBLE_EQ(a.people()[i].desired_speed, b.people()[i].desired_speed);
    EXPECT_DOUBLE_EQ(a.people()[i].position.x, b.people()[i].position.x);
  }
  EXPECT_NEAR(a.people()[1].position.x, 3.0, 1e-9);
  EXPECT_NEAR(a.people()[3].position.x, 9.0, 1e-9);
}

TEST(People, OneWayRouteEntersAtItsStartTimeAndLeavesAtItsLastWaypoint)
{
  trolley::Grid g = test::room(12, 4);
  World world(g, 2.0);
  world.buildDistanceField(2.0);
  PeopleParams pp;
  Crowd crowd(pp);
  // Enters at (2, 2) at t = 3 s, walks to (9, 2) once and leaves the scene there.
  crowd.add({ 2.0, 2.0 }, { { 2.0, 2.0 }, { 9.0, 2.0 } }, 1.0, 1, /*loop=*/false, /*start_time=*/3.0);
  EXPECT_TRUE(crowd.people()[0].gone);
  EXPECT_FALSE(g.inside(static_cast<int>(crowd.people()[0].position.x), 0)) << "parked outside the map";
  for (int i = 0; i < 290; ++i)
    crowd.step(0.01, world, {});
  EXPECT_TRUE(crowd.people()[0].gone) << "entered before its start time";
  double max_x = 0.0;
  bool entered = false, left = false;
  for (int i = 0; i < 2000 && !left; ++i)
  {
    crowd.step(0.01, world, {});
    const Person& p = crowd.people()[0];
    entered = entered || !p.gone;
    left = entered && p.gone;
    if (!p.gone)
    {
      max_x = std::max(max_x, p.position.x);
      ASSERT_GE(p.position.x, 1.9) << "entered somewhere else than its first waypoint";
    }
  }
  EXPECT_TRUE(left) << "did not leave at the end of its route";
  EXPECT_GT(max_x, 8.5);
  EXPECT_TRUE(crowd.people()[0].route.empty());
}

namespace
{
/// A person overtakes the moving assembly (leader box ahead of the stack box, both at `v` along +x)
/// from behind on its left (starting at y = start_y, the assembly's axis at y = 6) and walks on to a
/// waypoint ahead at y = cross_y. Returns the smallest clearance between the person's disc and
/// either body [m].
double overtakingClearance(bool tell_velocities, double start_y, double cross_y)
{
  trolley::Grid g = test::room(40, 12);
  World world(g, 2.0);
  world.buildDistanceField(2.0);
  PeopleParams pp;
  Crowd crowd(pp);
  const double v = 0.6;
  OrientedBox stack{ { 6.0, 6.0 }, 0.0, 0.99, 0.3 };
  OrientedBox leader{ { 7.25, 6.0 }, 0.0, 0.3, 0.25 };
  crowd.add({ 4.5, start_y }, { { 14.2, cross_y } }, 1.33);
  double clearance = 1e9;
  for (int i = 0; i < 1200; ++i)
  {
    std::vector<Vec2> vel;
    if (tell_velocities)
      vel = { { v, 0.0 }, { v, 0.0 } };
    crowd.step(0.01, world, { stack, leader }, vel);
    stack.centre.x += v * 0.01;
    leader.centre.x += v * 0.01;
    const Vec2 p = crowd.people()[0].position;
    clearance = std::min({ clearance, distanceToBox(stack, p) - pp.radius, distanceToBox(leader, p) - pp.radius });
  }
  return clearance;
}
}  // namespace

TEST(People, OvertakingPedestrianAnticipatesTheMovingAssembly)
{
  // An airport run's collision: a pedestrian overtook the assembly on its left at 1.3 m/s on a line
  // converging with the assembly's by 14 deg and walked into the stack beside the leader. Knowing
  // the bodies' velocities, the person evades the predicted closest approach and keeps clear;
  // without them (reacting to the current distance only) it comes within 5 cm.
  EXPECT_GT(overtakingClearance(true, 7.0, 5.5), 0.15);
  EXPECT_LT(overtakingClearance(false, 7.0, 5.5), 0.10);
  for (double cross_y : { 5.0, 4.5, 4.0 })
    EXPECT_GT(overtakingClearance(true, 7.64, cross_y), 0.15) << cross_y;
}
