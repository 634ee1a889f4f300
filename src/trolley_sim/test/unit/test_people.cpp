// Social-force people avoid walls, each other and the assembly.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "test_helpers.h"
#include "trolley_map_server/map_loader.h"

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
  EXPECT_GT(max_x, 9.5);           // walked the corridor
  EXPECT_GT(min_wall, pp.radius);  // never touched a wall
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
/// An airport run's collision, rebuilt: the assembly (stack 1.98 m and the leader ahead of it)
/// drives at 0.58 m/s on a heading `axis` across a pedestrian lane (along +x) while a person walks
/// the lane at 1.33 m/s and overtakes it, starting at (-2.56, 2.80) m from the stack's centre in
/// the assembly's frame (left, behind). Returns the smallest clearance between the person's disc
/// and either body over 8 s [m].
double overtakingClearance(bool tell_velocities, double axis)
{
  trolley::Grid g = test::room(40, 20);
  World world(g, 2.0);
  world.buildDistanceField(2.0);
  PeopleParams pp;
  Crowd crowd(pp);
  const double v = 0.58, c = std::cos(axis), s = std::sin(axis);
  const Vec2 centre{ 10.0, 8.0 };
  OrientedBox stack{ centre, axis, 0.99, 0.3 };
  OrientedBox leader{ { centre.x + 1.25 * c, centre.y + 1.25 * s }, axis, 0.3, 0.25 };
  const Vec2 start{ centre.x - 2.56 * c - 2.80 * s, centre.y - 2.56 * s + 2.80 * c };
  crowd.add(start, { { 38.0, start.y } }, 1.33);
  double clearance = 1e9;
  for (int i = 0; i < 800; ++i)
  {
    std::vector<Vec2> vel;
    if (tell_velocities)
      vel = { { v * c, v * s }, { v * c, v * s } };
    crowd.step(0.01, world, { stack, leader }, vel);
    for (OrientedBox* b : { &stack, &leader })
    {
      b->centre.x += v * c * 0.01;
      b->centre.y += v * s * 0.01;
    }
    const Vec2 p = crowd.people()[0].position;
    clearance = std::min({ clearance, distanceToBox(stack, p) - pp.radius, distanceToBox(leader, p) - pp.radius });
  }
  return clearance;
}
}  // namespace

TEST(People, OvertakingPedestrianAnticipatesTheMovingAssembly)
{
  // Knowing the bodies' velocities, the overtaking person evades the predicted closest approach
  // and keeps about twice the clearance (0.50 instead of 0.23 m at the airport run's 28 deg).
  const double axis = 28.0 * M_PI / 180.0;
  EXPECT_GT(overtakingClearance(true, axis), 0.4);
  EXPECT_LT(overtakingClearance(false, axis), 0.3);
  for (double deg : { 10.0, 20.0, 35.0, 45.0 })
    EXPECT_GE(overtakingClearance(true, deg * M_PI / 180.0), overtakingClearance(false, deg * M_PI / 180.0)) << deg;
}

namespace
{
/// The smallest clearance between the person's disc and the assembly's bodies [m], and when the
/// person's back passed the leader's front (-1: never) [s].
struct Overtaking
{
  double clearance{ 1e9 };
  double passed_at{ -1.0 };
};

/// The assembly's bodies (leader, follower, stack) as the simulator builds them, with the robots
/// placed at L and F {x, y, yaw}.
std::vector<OrientedBox> assemblyBodies(Simulator& sim, const double* L, const double* F)
{
  sim.placeRobot(RobotId::Leader, { L[0], L[1], L[2] });
  sim.placeRobot(RobotId::Follower, { F[0], F[1], F[2] });
  return { sim.robotBody(RobotId::Leader), sim.robotBody(RobotId::Follower), sim.stack().body };
}

/// An airport run's collision (scenario airport, seed 4), replayed on the real map from the
/// robots' true poses and speeds (test/data/airport_squeeze.csv, 50 Hz, 17-29 s): the assembly
/// crossed the landside pedestrian lane (y = 7.5 m) toward the gap between a check-in island
/// (y >= 9 m) and a pillar; the traveller walking the lane at 1.33 m/s caught up and squeezed
/// between the leader and the island (contact at t = 26.2 s).
Overtaking replayAirportSqueeze(const PeopleParams& pp)
{
  std::ifstream in(std::string(TROLLEY_SIM_TEST_DATA_DIR) + "/airport_squeeze.csv");
  std::vector<std::array<double, 9>> truth;  // t, xL, yL, thL, vL, xF, yF, thF, vF
  for (std::string line; std::getline(in, line);)
  {
    std::array<double, 9> r{};
    if (!line.empty() && line[0] != '#' &&
        std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &r[0], &r[1], &r[2], &r[3], &r[4], &r[5],
                    &r[6], &r[7], &r[8]) == 9)
      truth.push_back(r);
  }
  EXPECT_GT(truth.size(), 500u) << "test/data/airport_squeeze.csv";
  if (truth.empty())
    return {};
  World world(trolley::loadMap(std::string(TROLLEY_SIM_MAPS_DIR) + "/airport_terminal.yaml"), 2.0);
  world.buildDistanceField(2.0);
  trolley::AssemblyParams airport;  // the scenario's 5 trolleys
  airport.trolley_count = 5;
  Simulator geometry(test::idealParams(), airport, test::scenarioAt(truth[0][1], truth[0][2], truth[0][3]), world);
  Crowd crowd(pp);
  crowd.add({ 56.84, 7.862 }, { { 150.0, 7.5 } }, 1.33);
  crowd.people()[0].velocity = { 1.33, 0.0 };
  Overtaking r;
  for (std::size_t k = 0; k + 1 < truth.size(); ++k)
  {
    const std::array<double, 9>& s = truth[k];
    const double L[3] = { s[1], s[2], s[3] }, F[3] = { s[5], s[6], s[7] };
    const Vec2 vL{ s[4] * std::cos(s[3]), s[4] * std::sin(s[3]) }, vF{ s[8] * std::cos(s[7]), s[8] * std::sin(s[7]) };
    const std::vector<OrientedBox> bodies = assemblyBodies(geometry, L, F);
    for (int i = 0; i < 2; ++i)  // the simulator's 100 Hz between the 50 Hz samples
      crowd.step(0.01, world, bodies, { vL, vF, { 0.5 * (vL.x + vF.x), 0.5 * (vL.y + vF.y) } });
    const Vec2 p = crowd.people()[0].position;
    for (const OrientedBox& b : bodies)
      r.clearance = std::min(r.clearance, distanceToBox(b, p) - pp.radius);
  }
  return r;
}

/// An open hall: the assembly (stack 1.98 m, the leader ahead) drives along +x at 0.58 m/s and a
/// person walking 1.33 m/s on a lane 0.15 m left of its centre line overtakes it. Runs 20 s.
Overtaking overtakeInTheOpen(const PeopleParams& pp)
{
  trolley::Grid g = test::room(40, 20);
  World world(g, 2.0);
  world.buildDistanceField(2.0);
  Crowd crowd(pp);
  const double v = 0.58;
  OrientedBox stack{ { 10.0, 8.3 }, 0.0, 0.99, 0.3 };
  OrientedBox leader{ { 11.25, 8.3 }, 0.0, 0.3, 0.25 };
  crowd.add({ 5.0, 8.45 }, { { 39.0, 8.45 } }, 1.33);
  Overtaking r;
  for (int i = 0; i < 2000; ++i)
  {
    crowd.step(0.01, world, { stack, leader }, { { v, 0.0 }, { v, 0.0 } });
    stack.centre.x += v * 0.01;
    leader.centre.x += v * 0.01;
    const Vec2 p = crowd.people()[0].position;
    r.clearance = std::min({ r.clearance, distanceToBox(stack, p) - pp.radius, distanceToBox(leader, p) - pp.radius });
    if (r.passed_at < 0.0 && p.x - pp.radius > leader.centre.x + leader.half_length)
      r.passed_at = (i + 1) * 0.01;
  }
  return r;
}
}  // namespace

TEST(People, QueueBehindTheAssemblyWhereTheWallsLeaveNoRoomToPass)
{
  PeopleParams pp;
  PeopleParams no_queue = pp;
  no_queue.follow_lookahead = 0.0;
  // The airport run: the person walks behind the stack at its speed instead of drawing level with
  // the leader 0.45 m below the island; without queueing the same replay comes within 0.3 m
  // (the run itself: contact).
  const double queued = replayAirportSqueeze(pp).clearance, squeezing = replayAirportSqueeze(no_queue).clearance;
  EXPECT_GT(queued, 0.5);
  EXPECT_LT(squeezing, 0.35);
  // In the open the person overtakes as before, without waiting behind the stack.
  const Overtaking open = overtakeInTheOpen(pp), before = overtakeInTheOpen(no_queue);
  ASSERT_GT(before.passed_at, 0.0);
  EXPECT_GT(open.passed_at, 0.0) << "never overtook in the open";
  EXPECT_LT(open.passed_at, before.passed_at + 1.0);
  EXPECT_GT(open.clearance, 0.1);
}

// The soak's deadlock (soak_3_000, populated hall): a walker came up to the front of the assembly,
// which had stopped for them, found no room to pass beside it and queued -- both waited until the
// run's time limit. A person queued behind a body that stands still turns round after
// queue_patience and leaves by their door; a moving body is still queued behind as before.
TEST(People, GiveUpQueueingBehindABodyThatStandsStill)
{
  // Corridor 14 x 1.8 m; a stopped robot across most of it at x = 8.
  trolley::Grid g = test::room(14, 1.8);
  World world(g, 2.0);
  world.buildDistanceField(2.0);
  const OrientedBox robot{ { 8.0, 0.9 }, 0.0, 0.4, 0.35 };
  auto run = [&](double patience, double seconds, double& min_x_after_queue, bool& left) {
    PeopleParams pp;
    pp.queue_patience = patience;
    Crowd crowd(pp);
    // Enters at (2, 0.9) at t = 0.5 s, one way to (13, 0.9).
    crowd.add({ 2.0, 0.9 }, { { 2.0, 0.9 }, { 13.0, 0.9 } }, 1.0, 1, /*loop=*/false, /*start_time=*/0.5);
    double closest = 1e9;
    min_x_after_queue = 1e9;
    left = false;
    bool entered = false;
    for (int i = 0; i < static_cast<int>(seconds / 0.01); ++i)
    {
      crowd.step(0.01, world, { robot });
      const Person& p = crowd.people()[0];
      entered = entered || !p.gone;
      left = left || (entered && p.gone);
      if (!p.gone)
      {
        closest = std::min(closest, distanceToBox(robot, p.position));
        if (i > 800)  // well after they reached the robot (6 m at 1 m/s)
          min_x_after_queue = std::min(min_x_after_queue, p.position.x);
      }
    }
    return closest;
  };
  double min_x = 0.0;
  bool left = false;
  // Patient forever: stands in front of the robot (the old behaviour, the deadlock).
  const double c_forever = run(1e9, 30.0, min_x, left);
  EXPECT_FALSE(left);
  EXPECT_GT(min_x, 6.0) << "waited in front of the robot";
  EXPECT_GT(c_forever, 0.2);
  // Default patience: queues, then turns round and leaves by the door it came in by (x = 2).
  const double c_default = run(PeopleParams{}.queue_patience, 30.0, min_x, left);
  EXPECT_TRUE(left) << "never gave up waiting";
  EXPECT_LT(min_x, 3.0);
  EXPECT_GT(c_default, 0.2);  // and never touched the robot
}

// The soak's "person into stopped assembly" contacts (seed 1: 18 in 14 runs): a column of people
// walking at a body that stands still pressed the front ones into it (the repulsion is soft and the
// people behind push). People stop at a body standing still or slide along it, never into it.
TEST(People, ACrowdDoesNotPressIntoABodyStandingStill)
{
  // A 12 x 12 m hall; a stopped stack in the middle; people walk routes that cross it from all
  // sides, so those behind and beside push the ones at the stack.
  trolley::Grid g = test::room(12, 12);
  World world(g, 2.0);
  world.buildDistanceField(2.0);
  const OrientedBox stack{ { 6.0, 6.0 }, 0.3, 1.5, 0.4 };
  PeopleParams pp;
  pp.queue_patience = 1e9;  // they keep pushing
  Crowd crowd(pp);
  for (int k = 0; k < 16; ++k)
  {
    const double a = 2.0 * M_PI * k / 16.0, r0 = 4.5 + 0.3 * (k % 2);
    const Vec2 from{ 6.0 + r0 * std::cos(a), 6.0 + r0 * std::sin(a) },
        to{ 6.0 - 4.5 * std::cos(a), 6.0 - 4.5 * std::sin(a) };
    crowd.add(from, { to, from }, 1.3 + 0.1 * (k % 3));
  }
  double closest = 1e9;
  for (int i = 0; i < 3000; ++i)
  {
    crowd.step(0.01, world, { stack }, { Vec2{} });
    for (const Person& p : crowd.people())
      closest = std::min(closest, distanceToBox(stack, p.position));
  }
  EXPECT_GE(closest, pp.radius) << "a person's disc entered the stack";
}
