// Unit tests: a new transport goal is validated before the action server accepts it
// (validateGoal): each invalid goal gets its code and a message naming the value, a valid one
// passes whatever its heading.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "test_maps.h"
#include "test_planning.h"
#include "trolley_hybrid_astar/angles.h"
#include "trolley_hybrid_astar/planner_core.h"
#include "trolley_hybrid_astar/transport_goal.h"

using namespace trolley_hybrid_astar;
using test_planning::assembly;
using test_planning::contains;
using test_planning::headings;

namespace
{
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

namespace
{
GoalRequest request(double x, double y, double yaw, const std::string& frame = "map")
{
  GoalRequest r;
  r.frame_id = frame;
  r.x = x;
  r.y = y;
  r.qz = std::sin(0.5 * yaw);
  r.qw = std::cos(0.5 * yaw);
  return r;
}

PlannerCore blockedHall()
{
  trolley::Grid g = test_maps::walled(30.0, 20.0);
  test_maps::fill(g, 14.0, 8.0, 16.0, 12.0);
  PlannerCore core(assembly(5), PlannerParams());
  core.setMap(g);
  return core;
}
}  // namespace

TEST(ValidateGoal, AcceptsAValidGoalAndEveryHeading)
{
  PlannerCore core = blockedHall();
  const ServerParams server;
  GoalVerdict v = validateGoal(core, request(22.0, 10.0, 0.0), server);
  ASSERT_TRUE(v.accepted()) << v.message;
  EXPECT_DOUBLE_EQ(v.tolerance, server.position_tolerance);
  for (double h : headings())
  {
    v = validateGoal(core, request(22.0, 10.0, h), server);
    ASSERT_TRUE(v.accepted()) << h << ": " << v.message;
    EXPECT_LT(std::fabs(normalizeYaw(v.goal.theta - h)), 1e-9) << h;
    EXPECT_TRUE(v.goal.theta >= -M_PI && v.goal.theta < M_PI) << v.goal.theta;
  }
  // Facing west exactly (quaternion z = 1, w = 0): yaw -pi.
  GoalRequest west = request(22.0, 10.0, 0.0);
  west.qz = 1.0;
  west.qw = 0.0;
  v = validateGoal(core, west, server);
  ASSERT_TRUE(v.accepted()) << v.message;
  EXPECT_EQ(v.goal.theta, -M_PI);
  // A non-normalised quaternion, the old-style "/map" frame, an empty frame, an own tolerance.
  GoalRequest r = request(22.0, 10.0, 0.5, "/map");
  r.qz *= 3.0;
  r.qw *= 3.0;
  r.position_tolerance = 0.5;
  v = validateGoal(core, r, server);
  ASSERT_TRUE(v.accepted()) << v.message;
  EXPECT_NEAR(v.goal.theta, 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(v.tolerance, 0.5);
  EXPECT_TRUE(validateGoal(core, request(22.0, 10.0, 0.0, ""), server).accepted());
}

TEST(ValidateGoal, RejectsEachInvalidGoalWithItsCode)
{
  PlannerCore core = blockedHall();
  const ServerParams server;
  struct Case
  {
    const char* name;
    GoalRequest request;
    PlanCode code;
    const char* part;
  };
  std::vector<Case> cases{
    { "in an obstacle", request(15.0, 10.0, 0.0), PlanCode::GOAL_IN_COLLISION, "hits occupied cell" },
    { "outside the map", request(40.0, 10.0, 0.0), PlanCode::GOAL_OUTSIDE_MAP, "outside the map" },
    { "below the map", request(10.0, -3.0, 0.0), PlanCode::GOAL_OUTSIDE_MAP, "y = -3" },
    { "x NaN", request(NAN, 10.0, 0.0), PlanCode::INVALID_INPUT, "position.x is NaN" },
    { "y infinite", request(22.0, kInf, 0.0), PlanCode::INVALID_INPUT, "position.y is infinite" },
    { "yaw NaN", request(22.0, 10.0, NAN), PlanCode::INVALID_INPUT, "orientation.z is NaN" },
    { "frame", request(22.0, 10.0, 0.0, "follower/odom"), PlanCode::INVALID_INPUT, "'follower/odom'" },
  };
  GoalRequest zero = request(22.0, 10.0, 0.0);
  zero.qw = 0.0;
  cases.push_back({ "zero quaternion", zero, PlanCode::INVALID_INPUT, "zero quaternion" });
  GoalRequest tol = request(22.0, 10.0, 0.0);
  tol.position_tolerance = -0.1;
  cases.push_back({ "negative tolerance", tol, PlanCode::INVALID_INPUT, "position_tolerance" });
  tol.position_tolerance = NAN;
  cases.push_back({ "NaN tolerance", tol, PlanCode::INVALID_INPUT, "position_tolerance" });
  // Near the wall: the reference point is inside, the footprint is not.
  cases.push_back({ "footprint off the map", request(1.0, 10.0, 0.0), PlanCode::GOAL_IN_COLLISION, "footprint part" });
  for (const Case& c : cases)
  {
    SCOPED_TRACE(c.name);
    const GoalVerdict v = validateGoal(core, c.request, server);
    EXPECT_FALSE(v.accepted());
    EXPECT_EQ(v.code, c.code) << toString(v.code) << ": " << v.message;
    EXPECT_TRUE(contains(v.message, c.part)) << v.message;
  }
}

TEST(ValidateGoal, NoMapAndEmptyMap)
{
  PlannerCore core(assembly(5), PlannerParams());
  GoalVerdict v = validateGoal(core, request(22.0, 10.0, 0.0), ServerParams());
  EXPECT_EQ(v.code, PlanCode::NO_MAP) << v.message;
  EXPECT_FALSE(v.message.empty());
  // A bad goal is still named as such before there is a map.
  EXPECT_EQ(validateGoal(core, request(NAN, 10.0, 0.0), ServerParams()).code, PlanCode::INVALID_INPUT);
  // An empty map is refused by setMap and leaves "no map" (or the previous map) in place.
  trolley::Grid empty;
  EXPECT_THROW(core.setMap(empty), std::invalid_argument);
  EXPECT_EQ(validateGoal(core, request(22.0, 10.0, 0.0), ServerParams()).code, PlanCode::NO_MAP);
  EXPECT_EQ(core.plan({ 8.0, 10.0, 0.0 }, { 22.0, 10.0, 0.0 }).code, PlanCode::NO_MAP);
  core.setMap(test_maps::walled(30.0, 20.0));
  EXPECT_THROW(core.setMap(empty), std::invalid_argument);
  EXPECT_TRUE(validateGoal(core, request(22.0, 10.0, 0.0), ServerParams()).accepted());
}

TEST(ValidateGoal, YawOfQuaternion)
{
  for (double h : headings())
    EXPECT_LT(std::fabs(normalizeYaw(yawOfQuaternion(0.0, 0.0, std::sin(0.5 * h), std::cos(0.5 * h)) - h)), 1e-12) << h;
  EXPECT_EQ(yawOfQuaternion(0.0, 0.0, 1.0, 0.0), -M_PI);
  EXPECT_NEAR(yawOfQuaternion(0.0, 0.0, 2.0 * std::sin(0.3), 2.0 * std::cos(0.3)), 0.6, 1e-12);
}
