// Unit tests: every heading plans (the one angle normalisation, normalizeYaw, is OMPL's SO2 range
// [-pi, pi)), and a value outside the state space or NaN is INVALID_INPUT naming the value and
// the bound, never a collision.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/SO2StateSpace.h>

#include "test_maps.h"
#include "test_planning.h"
#include "trolley_hybrid_astar/angles.h"
#include "trolley_hybrid_astar/planner_core.h"

using namespace trolley_hybrid_astar;
using test_planning::assembly;
using test_planning::contains;
using test_planning::headings;

namespace
{
constexpr double kInf = std::numeric_limits<double>::infinity();

/// 30 x 20 m hall: room for the assembly to turn around whatever the headings.
PlannerCore openHall()
{
  PlannerCore core(assembly(5), PlannerParams());
  core.setMap(test_maps::walled(30.0, 20.0));
  return core;
}
}  // namespace

// ---- the one angle normalisation ------------------------------------------------------------
TEST(NormalizeYaw, AgreesWithOmplSo2)
{
  ompl::base::SO2StateSpace so2;
  ompl::base::State* s = so2.allocState();
  std::vector<double> values = headings();
  for (double v : { 1e4, -1e4, 7.0, -7.0, 100.0 * M_PI, -101.0 * M_PI, 4.0 * M_PI + 1e-15 })
    values.push_back(v);
  for (double v : values)
  {
    SCOPED_TRACE(v);
    const double n = normalizeYaw(v);
    EXPECT_GE(n, -M_PI);
    EXPECT_LT(n, M_PI);
    s->as<ompl::base::SO2StateSpace::StateType>()->value = n;
    EXPECT_TRUE(so2.satisfiesBounds(s));
    // Same angle (up to the rounding of the reduction).
    EXPECT_NEAR(std::sin(n), std::sin(v), 1e-9);
    EXPECT_NEAR(std::cos(n), std::cos(v), 1e-9);
    // Bit for bit OMPL's own reduction.
    s->as<ompl::base::SO2StateSpace::StateType>()->value = v;
    so2.enforceBounds(s);
    EXPECT_EQ(s->as<ompl::base::SO2StateSpace::StateType>()->value, n);
  }
  EXPECT_EQ(normalizeYaw(M_PI), -M_PI);
  EXPECT_EQ(normalizeYaw(-M_PI), -M_PI);
  EXPECT_EQ(normalizeYaw(0.5), 0.5);  // values in range are returned unchanged
  EXPECT_TRUE(std::isnan(normalizeYaw(NAN)));
  EXPECT_FALSE(std::isfinite(normalizeYaw(kInf)));
  so2.freeState(s);
}

// ---- every heading plans ----------------------------------------------------------------------
TEST(Headings, EveryStartAndGoalHeadingPlans)
{
  // Regression: yaw = +-pi was START/GOAL_IN_COLLISION with "footprint free" (wrapped to
  // (-pi, pi], outside SO2's [-pi, pi)).
  PlannerCore core = openHall();
  const PlannerParams p;
  for (double h : headings())
  {
    SCOPED_TRACE("heading " + std::to_string(h));
    const PlanResult to = core.plan({ 8.0, 10.0, 0.0 }, { 22.0, 10.0, h });
    ASSERT_EQ(to.code, PlanCode::SUCCEEDED) << "goal heading: " << to.message;
    EXPECT_LT(std::fabs(normalizeYaw(to.path.back().theta - h)), 1e-9);
    const PlanResult from = core.plan({ 8.0, 10.0, h }, { 22.0, 10.0, 0.0 });
    ASSERT_EQ(from.code, PlanCode::SUCCEEDED) << "start heading: " << from.message;
    EXPECT_LT(std::fabs(normalizeYaw(from.path.front().theta - h)), 1e-9);
    for (const Pose2& q : from.path)
      ASSERT_TRUE(q.theta >= -M_PI && q.theta < M_PI) << q.theta;
  }
}

TEST(Headings, WestToWestAndBack)
{
  PlannerCore core = openHall();
  for (double a : { M_PI, -M_PI })
    for (double b : { M_PI, -M_PI })
    {
      const PlanResult r = core.plan({ 22.0, 10.0, a }, { 8.0, 10.0, b });
      ASSERT_EQ(r.code, PlanCode::SUCCEEDED) << a << " -> " << b << ": " << r.message;
      EXPECT_NEAR(r.length_m, 14.0, 0.1);  // straight west
    }
}

// ---- values outside the state space are INVALID_INPUT --------------------------------------
TEST(Bounds, NonFiniteValuesAreInvalidInputNamingTheValue)
{
  PlannerCore core = openHall();
  const struct
  {
    Pose2 start, goal;
    const char* part;
  } cases[] = {
    { { 8.0, 10.0, NAN }, { 22.0, 10.0, 0.0 }, "start yaw is NaN" },
    { { NAN, 10.0, 0.0 }, { 22.0, 10.0, 0.0 }, "start x is NaN" },
    { { 8.0, 10.0, 0.0 }, { 22.0, 10.0, NAN }, "goal yaw is NaN" },
    { { 8.0, 10.0, 0.0 }, { 22.0, kInf, 0.0 }, "goal y is infinite" },
    { { 8.0, 10.0, 0.0 }, { 22.0, 10.0, -kInf }, "goal yaw is infinite" },
  };
  for (const auto& c : cases)
  {
    const PlanResult r = core.plan(c.start, c.goal);
    EXPECT_EQ(r.code, PlanCode::INVALID_INPUT) << r.message;
    EXPECT_TRUE(contains(r.message, c.part)) << r.message;
    EXPECT_FALSE(contains(r.message, "footprint")) << r.message;
  }
}

TEST(Bounds, StartOutsideTheSpaceIsInvalidInputNamingTheBound)
{
  PlannerCore core = openHall();
  PlanResult r = core.plan({ -5.0, 10.0, 0.0 }, { 22.0, 10.0, 0.0 });
  EXPECT_EQ(r.code, PlanCode::INVALID_INPUT) << r.message;
  EXPECT_EQ(r.input, PlanInput::START);
  EXPECT_TRUE(contains(r.message, "start x = -5")) << r.message;
  EXPECT_TRUE(contains(r.message, "[0.000, 30.000]")) << r.message;
  r = core.plan({ 8.0, 25.0, 0.0 }, { 22.0, 10.0, 0.0 });
  EXPECT_EQ(r.code, PlanCode::INVALID_INPUT) << r.message;
  EXPECT_TRUE(contains(r.message, "start y = 25")) << r.message;
  // A goal outside the map keeps its own code, and says which bound.
  r = core.plan({ 8.0, 10.0, 0.0 }, { 40.0, 10.0, 0.0 });
  EXPECT_EQ(r.code, PlanCode::GOAL_OUTSIDE_MAP) << r.message;
  EXPECT_EQ(r.input, PlanInput::GOAL);
  EXPECT_TRUE(contains(r.message, "x = 40")) << r.message;
}

TEST(Bounds, StateSpaceNamesTheViolatedBound)
{
  PlannerCore core = openHall();
  const auto* space = core.spaceInformation()->getStateSpace()->as<AssemblyStateSpace>();
  ompl::base::ScopedState<ompl::base::SE2StateSpace> s(core.spaceInformation());
  s->setXY(8.0, 10.0);
  s->setYaw(-M_PI);
  EXPECT_EQ(space->boundsViolation(s.get()), "");
  s->setYaw(M_PI);  // what the old (-pi, pi] wrap produced
  EXPECT_TRUE(contains(space->boundsViolation(s.get()), "yaw = 3.14159")) << space->boundsViolation(s.get());
  EXPECT_TRUE(contains(space->boundsViolation(s.get()), "SO2 bounds [-pi, pi)"));
  s->setYaw(NAN);
  EXPECT_TRUE(contains(space->boundsViolation(s.get()), "yaw = nan"));
  s->setYaw(0.0);
  s->setXY(NAN, 10.0);  // OMPL's own RealVector check lets NaN pass
  EXPECT_TRUE(contains(space->boundsViolation(s.get()), "x = nan"));
  s->setXY(8.0, -1.0);
  EXPECT_TRUE(contains(space->boundsViolation(s.get()), "y = -1 m is outside the bounds [0.000, 20.000] m"));
  // fromPose builds every state inside the bounds, whatever the heading.
  for (double h : headings())
  {
    AssemblyStateSpace::fromPose({ 8.0, 10.0, h }, s.get());
    EXPECT_EQ(space->boundsViolation(s.get()), "") << h;
  }
}

TEST(Bounds, PlannerReportsAnOutOfBoundsStateAsSuchNotAsCollision)
{
  // Through OMPL directly (bypassing fromPose): a start and a goal with yaw = pi.
  PlannerCore core = openHall();
  auto si = core.spaceInformation();
  auto pdef = std::make_shared<ompl::base::ProblemDefinition>(si);
  ompl::base::ScopedState<ompl::base::SE2StateSpace> start(si), goal(si);
  start->setXY(8.0, 10.0);
  start->setYaw(M_PI);
  goal->setXY(22.0, 10.0);
  goal->setYaw(0.0);
  pdef->setStartAndGoalStates(start, goal, 0.05);
  core.planner()->setProblemDefinition(pdef);
  EXPECT_EQ(core.planner()->solve(1.0), ompl::base::PlannerStatus::INVALID_START);
  const std::string m = core.planner()->lastStats().message;
  EXPECT_TRUE(contains(m, "yaw") && contains(m, "[-pi, pi)")) << m;
  EXPECT_FALSE(contains(m, "collision")) << m;

  start->setYaw(-M_PI);
  goal->setYaw(M_PI);
  pdef = std::make_shared<ompl::base::ProblemDefinition>(si);
  pdef->setStartAndGoalStates(start, goal, 0.05);
  core.planner()->setProblemDefinition(pdef);
  EXPECT_EQ(core.planner()->solve(1.0), ompl::base::PlannerStatus::INVALID_GOAL);
  const std::string g = core.planner()->lastStats().message;
  EXPECT_TRUE(contains(g, "goal state: yaw")) << g;
}
