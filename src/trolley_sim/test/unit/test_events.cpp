// Detachment and collision events fire when provoked; the same seed replays identically.
#include <gtest/gtest.h>

#include <cmath>

#include "test_helpers.h"

using namespace trolley_sim;

namespace
{
int count(const std::vector<Event>& ev, Event::Type t)
{
  int n = 0;
  for (const Event& e : ev)
    n += e.type == t;
  return n;
}
}  // namespace

TEST(Events, PullingApartDetachesTheStackOnce)
{
  SimParams p = test::idealParams();
  Simulator sim(p, trolley::AssemblyParams(), test::scenarioAt(5, 10, 0), World(test::room(20, 20), 2.0));
  std::vector<Event> all;
  for (int i = 0; i < 800; ++i)
  {
    sim.commandVelocity(RobotId::Leader, 0.6, 0.0);  // the follower stays: e_p grows
    sim.step();
    for (const Event& e : sim.takeEvents())
      all.push_back(e);
  }
  ASSERT_EQ(count(all, Event::Type::Detached), 1);
  EXPECT_FALSE(sim.stack().attached);
  for (const Event& e : all)
  {
    if (e.type == Event::Type::Detached)
    {
      EXPECT_GT(e.value, p.stack.detach_distance);
    }
  }
  EXPECT_GT(sim.stack().e_p, p.stack.detach_distance);  // no coupling any more
}

TEST(Events, TurningBeyondTheBearingLimitDetaches)
{
  SimParams p = test::idealParams();
  Simulator sim(p, trolley::AssemblyParams(), test::scenarioAt(5, 10, 0), World(test::room(20, 20), 2.0));
  std::vector<Event> all;
  for (int i = 0; i < 150; ++i)
  {
    sim.commandVelocity(RobotId::Follower, 0.0, 1.0);
    sim.step();
    for (const Event& e : sim.takeEvents())
      all.push_back(e);
  }
  ASSERT_EQ(count(all, Event::Type::Detached), 1);
  for (const Event& e : all)
    if (e.type == Event::Type::Detached)
    {
      EXPECT_EQ(e.body_b, "follower");
      EXPECT_NEAR(e.value, p.stack.detach_bearing, 0.02);
      EXPECT_NEAR(e.time, p.stack.detach_bearing, 0.02);  // 1 rad/s
    }
}

TEST(Events, DrivingIntoAWallCollides)
{
  SimParams p = test::idealParams();
  trolley::Grid g = test::room(20, 20);
  test::block(g, 9.0, 0.0, 9.5, 20.0);
  Simulator sim(p, trolley::AssemblyParams(), test::scenarioAt(5, 10, 0), World(g, 2.0));
  std::vector<Event> all;
  for (int i = 0; i < 1000; ++i)
  {
    sim.commandVelocity(RobotId::Leader, 0.5, 0.0);
    sim.commandVelocity(RobotId::Follower, 0.5, 0.0);
    sim.step();
    for (const Event& e : sim.takeEvents())
      all.push_back(e);
  }
  bool leader_wall = false, stack_wall = false;
  for (const Event& e : all)
    if (e.type == Event::Type::Collision)
    {
      leader_wall |= e.body_a == "leader" && e.body_b == "wall";
      stack_wall |= e.body_a == "stack" && e.body_b == "wall";
    }
  EXPECT_TRUE(leader_wall);
  EXPECT_TRUE(stack_wall);
  // Each contact is reported when it begins, not every step.
  EXPECT_LE(count(all, Event::Type::Collision), 4);
}

TEST(Events, APersonRunningIntoTheRobotCollides)
{
  // A careless person (no repulsion from the bodies) walking head-on into the moving assembly. (Nobody
  // walks into a body standing still: see People.ACrowdDoesNotPressIntoABodyStandingStill.)
  SimParams p = test::idealParams();
  p.people.robot_strength = 0.0;
  Simulator sim(p, trolley::AssemblyParams(), test::scenarioAt(5, 10, 0), World(test::room(20, 20), 2.0));
  const Pose2 L = sim.robot(RobotId::Leader).pose;
  sim.addPerson({ L.x + 4.0, L.y }, { { L.x - 4.0, L.y } }, 1.0);
  bool hit = false;
  for (int i = 0; i < 500 && !hit; ++i)
  {
    sim.commandVelocity(RobotId::Leader, 0.3, 0.0);
    sim.commandVelocity(RobotId::Follower, 0.3, 0.0);
    sim.step();
    for (const Event& e : sim.takeEvents())
      hit |= e.type == Event::Type::Collision && e.body_b == "person_0";
  }
  EXPECT_TRUE(hit);
}

TEST(Events, PeopleOutsideTheSceneCollideWithNothing)
{
  // A one-way traveller is parked outside the map until their start time and after their last
  // waypoint (they enter and leave through doors): no contact events then, only the walk between.
  Scenario s = test::scenarioAt(5, 10, 0);
  PersonGroup g;
  g.route = { { 14, 4 }, { 14, 16 } };
  g.loop = false;
  g.start_time = 1.0;
  g.speed_sigma = 0.0;
  s.people.push_back(g);
  Simulator sim(test::idealParams(), trolley::AssemblyParams(), s, World(test::room(20, 20), 2.0));
  bool entered = false, left = false;
  for (int i = 0; i < 2000 && !left; ++i)
  {
    sim.step();
    const Person& p = sim.people()[0];
    entered = entered || !p.gone;
    left = entered && p.gone;
    for (const Event& e : sim.takeEvents())
      ADD_FAILURE() << "t = " << sim.time() << " s: " << e.description;
  }
  EXPECT_TRUE(left) << "the traveller did not walk the route";
  for (int i = 0; i < 100; ++i)
    sim.step();
  EXPECT_TRUE(sim.takeEvents().empty());
}

namespace
{
Scenario busyScenario(unsigned int seed)
{
  Scenario s = test::scenarioAt(5, 10, 0);
  s.seed = seed;
  PersonGroup g;
  g.count = 3;
  g.route = { { 8, 4 }, { 8, 16 } };
  s.people.push_back(g);
  Fault f;
  f.type = Fault::Type::LocalizationJump;
  f.time = 0.5;
  f.dx = 0.3;
  s.faults.push_back(f);
  return s;
}

std::vector<double> run(unsigned int seed)
{
  SimParams p;  // default noise on
  Simulator sim(p, trolley::AssemblyParams(), busyScenario(seed), World(test::room(20, 20), 2.0));
  std::vector<double> trace;
  std::vector<LidarPoint> pts;
  for (int i = 0; i < 300; ++i)
  {
    sim.commandVelocity(RobotId::Leader, 0.4, 0.1);
    sim.commandVelocity(RobotId::Follower, 0.4, 0.1);
    sim.step();
    if (i % 10 == 0)
    {
      Pose2 q;
      if (sim.localize(RobotId::Leader, q))
        trace.insert(trace.end(), { q.x, q.y, q.yaw });
      sim.scan(RobotId::Follower, pts);
      trace.push_back(pts.empty() ? 0.0 : pts[pts.size() / 2].x);
    }
  }
  const RobotState& f = sim.robot(RobotId::Follower);
  trace.insert(trace.end(), { f.pose.x, f.pose.y, f.pose.yaw, sim.people()[2].position.x });
  return trace;
}
}  // namespace

TEST(Determinism, SameSeedSameRun)
{
  const std::vector<double> a = run(7), b = run(7), c = run(8);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i)
    ASSERT_EQ(a[i], b[i]) << "index " << i;
  EXPECT_NE(a, c);
}

TEST(Events, FaultsAreAnnouncedAndApplied)
{
  SimParams p = test::idealParams();
  Scenario s = busyScenario(1);
  Fault drop;
  drop.type = Fault::Type::LidarDropout;
  drop.robot = "follower";
  drop.time = 1.0;
  drop.duration = 0.5;
  s.faults.push_back(drop);
  Simulator sim(p, trolley::AssemblyParams(), s, World(test::room(20, 20), 2.0));
  int faults = 0;
  Pose2 before, during;
  std::vector<LidarPoint> pts;
  for (int i = 0; i < 120; ++i)
  {
    if (i == 40)
    {
      ASSERT_TRUE(sim.localize(RobotId::Leader, before));
    }
    sim.step();
    faults += count(sim.takeEvents(), Event::Type::FaultInjected);
    if (i == 60)
    {
      ASSERT_TRUE(sim.localize(RobotId::Leader, during));
      EXPECT_NEAR(during.x - sim.robot(RobotId::Leader).pose.x, 0.3, 1e-9);
    }
    if (i == 110)
    {
      EXPECT_FALSE(sim.scan(RobotId::Follower, pts));
    }
  }
  EXPECT_NEAR(before.x, sim.robot(RobotId::Leader).pose.x, 1e-9);
  EXPECT_EQ(faults, 2);
}
