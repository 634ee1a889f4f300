// Unit tests: footprint geometry, the staged collision checker against its exact stage and
// against the independent validator.
#include <gtest/gtest.h>

#include <random>

#include "test_maps.h"
#include "test_planning.h"
#include "trolley_hybrid_astar/collision_checker.h"
#include "trolley_hybrid_astar/footprint.h"
#include "trolley_hybrid_astar/path_validator.h"

using namespace trolley_hybrid_astar;

using test_planning::assembly;

TEST(Footprint, PartsFromAssembly)
{
  const auto a = assembly(5);
  const AssemblyFootprint f(a, 0.1);
  ASSERT_EQ(f.parts().size(), 3u);
  EXPECT_DOUBLE_EQ(f.stackLength(), a.stackLength());
  const auto& leader = f.parts()[1].box;
  EXPECT_EQ(f.parts()[1].name, "leader");
  EXPECT_NEAR(leader.x_max, 0.5 * a.stackLength() + 0.5 * a.robot_length + 0.1, 1e-12);
  EXPECT_NEAR(f.parts()[2].box.x_min, -leader.x_max, 1e-12);
  EXPECT_NEAR(f.inscribedRadius(), 0.5 * a.trolley_width + 0.1, 1e-12);
  EXPECT_NEAR(f.circumscribedRadius(), std::hypot(leader.x_max, 0.5 * a.robot_width + 0.1), 1e-12);
  EXPECT_THROW(AssemblyFootprint(a, -0.1), std::invalid_argument);
}

TEST(CollisionChecker, NamesThePartThatCollides)
{
  trolley::Grid g = test_maps::walled(10.0, 10.0);
  test_maps::fill(g, 6.45, 4.95, 6.55, 5.05);  // a post
  const auto a = assembly(5);
  GridCollisionChecker c(g, AssemblyFootprint(a, 0.1), 65, true, 24);
  EXPECT_TRUE(c.isFree(3.0, 3.0, 0.0));
  // Post 1.3 m ahead: beyond the stack's front (1.19 m), under the leader (up to 1.39 m).
  EXPECT_FALSE(c.isFree(5.2, 5.0, 0.0));
  CollisionInfo info = c.firstCollision(5.2, 5.0, 0.0);
  EXPECT_TRUE(info.collides);
  EXPECT_EQ(info.part, "leader");
  // Post under the stack middle.
  info = c.firstCollision(6.5, 5.0, 0.0);
  EXPECT_EQ(info.part, "stack");
  // Near the border: the footprint leaves the map.
  info = c.firstCollision(0.6, 5.0, 0.0);
  EXPECT_TRUE(info.collides);
  EXPECT_FALSE(c.isFree(0.6, 5.0, 0.0));
  EXPECT_FALSE(c.isFree(-1.0, 5.0, 0.0));
  EXPECT_FALSE(c.isFree(NAN, 5.0, 0.0));
  EXPECT_FALSE(c.insideMap(10.5, 5.0));
}

TEST(CollisionChecker, StagesAgreeWithExactCheck)
{
  trolley::Grid g = test_maps::walled(12.0, 12.0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 12.0), ang(-M_PI, M_PI);
  for (int i = 0; i < 25; ++i)
  {
    const double x = u(rng), y = u(rng);
    test_maps::fill(g, x, y, x + 0.3, y + 0.2);
  }
  const auto a = assembly(8);
  GridCollisionChecker c(g, AssemblyFootprint(a, 0.1), 65, true, 24);
  int free_count = 0;
  for (int i = 0; i < 4000; ++i)
  {
    const double x = u(rng), y = u(rng), th = ang(rng);
    const bool fast = c.isFree(x, y, th);
    ASSERT_EQ(fast, c.isFreeExact(x, y, th)) << x << " " << y << " " << th;
    free_count += fast ? 1 : 0;
  }
  EXPECT_GT(free_count, 200);
  EXPECT_LT(free_count, 3800);
}

TEST(CollisionChecker, ConservativeAgainstIndependentValidator)
{
  // Every pose the validator finds touching an obstacle (clearance 0) must be a collision for the
  // checker without margin.
  trolley::Grid g = test_maps::walled(12.0, 12.0);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(1.0, 11.0), ang(-M_PI, M_PI);
  for (int i = 0; i < 20; ++i)
  {
    const double x = u(rng), y = u(rng);
    test_maps::fill(g, x, y, x + 0.2, y + 0.4);
  }
  const auto a = assembly(5);
  GridCollisionChecker c(g, AssemblyFootprint(a, 0.0), 65, true, 24);
  ValidationOptions o;
  o.min_clearance = 1e-9;
  int collisions = 0;
  for (int i = 0; i < 1500; ++i)
  {
    const Pose2 p{ u(rng), u(rng), ang(rng) };
    const ValidationReport r = validatePath(g, a, { p }, o);
    if (!r.valid)
    {
      ++collisions;
      EXPECT_FALSE(c.isFree(p.x, p.y, p.theta)) << p.x << " " << p.y << " " << p.theta;
    }
  }
  EXPECT_GT(collisions, 50);
}

TEST(CollisionChecker, RejectsMalformedGrid)
{
  trolley::Grid g = test_maps::walled(2.0, 2.0);
  g.data.pop_back();
  EXPECT_THROW(GridCollisionChecker(g, AssemblyFootprint(assembly(3), 0.1), 65, true, 24), std::invalid_argument);
  trolley::Grid e;
  EXPECT_THROW(GridCollisionChecker(e, AssemblyFootprint(assembly(3), 0.1), 65, true, 24), std::invalid_argument);
}

TEST(CollisionChecker, UnknownCellsFollowTheFlag)
{
  trolley::Grid g = test_maps::walled(10.0, 10.0);
  test_maps::fill(g, 4.9, 4.9, 5.1, 5.1, -1);
  const AssemblyFootprint f(assembly(3), 0.1);
  EXPECT_FALSE(GridCollisionChecker(g, f, 65, true, 24).isFree(5.0, 5.0, 0.0));
  EXPECT_TRUE(GridCollisionChecker(g, f, 65, false, 24).isFree(5.0, 5.0, 0.0));
}

TEST(Validator, RecoversSteersOfPrimitives)
{
  const AssemblyKinematics k(2.5594, 0.6981);
  const double steers[][2] = { { 0.6, -0.6 }, { 0.5, 0.5 }, { -0.3, 0.2 }, { 0.0, 0.6 } };
  for (const auto& s : steers)
  {
    const Pose2 a{ 1.0, 1.0, 0.4 };
    const Pose2 b = k.propagate(a, s[0], s[1], 0.25);
    double pl, pf;
    ASSERT_TRUE(recoverSteers(a, b, 2.5594, false, pl, pf));
    EXPECT_NEAR(pl, s[0], 1e-6);
    EXPECT_NEAR(pf, s[1], 1e-6);
  }
  double pl, pf;
  EXPECT_FALSE(recoverSteers({ 0, 0, 0 }, { -0.25, 0, 0 }, 2.0, false, pl, pf));
  EXPECT_TRUE(recoverSteers({ 0, 0, 0 }, { -0.25, 0, 0 }, 2.0, true, pl, pf));
  EXPECT_FALSE(recoverSteers({ 0, 0, 0 }, { 0, 0, 0.5 }, 2.0, false, pl, pf));
}
