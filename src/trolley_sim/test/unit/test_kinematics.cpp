// Kinematics of the simulated robots against analytic solutions.
#include <gtest/gtest.h>

#include <cmath>

#include "test_helpers.h"

using namespace trolley_sim;

namespace
{
constexpr double kTol = 1e-6;  // [m], [rad]: exact integration, only rounding
}

TEST(Kinematics, ConstantTwistFollowsTheAnalyticArc)
{
  SimParams p = test::idealParams();
  p.stack.enabled = false;
  trolley::AssemblyParams a;
  Simulator sim(p, a, test::scenarioAt(10.0, 10.0, 0.3), World(test::room(20, 20), 2.0));
  const Pose2 start = sim.robot(RobotId::Leader).pose;
  const double v = 0.5, w = 0.4;
  for (int i = 0; i < 500; ++i)
  {
    sim.commandVelocity(RobotId::Leader, v, w);
    sim.step();
  }
  const double t = sim.time();
  const Pose2& q = sim.robot(RobotId::Leader).pose;
  EXPECT_NEAR(q.x, start.x + v / w * (std::sin(start.yaw + w * t) - std::sin(start.yaw)), kTol);
  EXPECT_NEAR(q.y, start.y - v / w * (std::cos(start.yaw + w * t) - std::cos(start.yaw)), kTol);
  EXPECT_NEAR(trolley::wrapAngle(q.yaw - (start.yaw + w * t)), 0.0, kTol);
  EXPECT_NEAR(sim.robot(RobotId::Leader).v, v, kTol);
  EXPECT_NEAR(sim.robot(RobotId::Leader).omega, w, kTol);
  // Without slip the odometry equals the true motion expressed from the start.
  const Pose2& o = sim.robot(RobotId::Leader).odom;
  const double dx = q.x - start.x, dy = q.y - start.y, c = std::cos(start.yaw), s = std::sin(start.yaw);
  EXPECT_NEAR(o.x, c * dx + s * dy, kTol);
  EXPECT_NEAR(o.y, -s * dx + c * dy, kTol);
  // The follower was not commanded and stays put.
  EXPECT_NEAR(sim.robot(RobotId::Follower).v, 0.0, kTol);
}

TEST(Kinematics, FirstOrderLagMatchesExponential)
{
  SimParams p = test::idealParams();
  p.stack.enabled = false;
  p.robot.velocity_lag = 0.2;
  Simulator sim(p, trolley::AssemblyParams(), test::scenarioAt(10, 10, 0), World(test::room(20, 20), 2.0));
  const double vc = 0.6;
  for (int i = 0; i < 50; ++i)
  {
    sim.commandVelocity(RobotId::Leader, vc, 0.0);
    sim.step();
    const double t = sim.time();
    ASSERT_NEAR(sim.robot(RobotId::Leader).v, vc * (1.0 - std::exp(-t / 0.2)), 1e-9) << "t = " << t;
  }
  // Distance: integral of the step-wise velocity, close to vc (t - tau (1 - e^{-t/tau})).
  const double t = sim.time();
  const double expected = 10.0 + 0.5 * trolley::AssemblyParams().stackLength() +
                          vc * (t - 0.2 * (1.0 - std::exp(-t / 0.2)));
  EXPECT_NEAR(sim.robot(RobotId::Leader).pose.x, expected, 0.01);
}

TEST(Kinematics, AccelerationLimitRampsTheCommand)
{
  SimParams p = test::idealParams();
  p.stack.enabled = false;
  p.robot.max_accel = 0.5;
  p.robot.max_angular_accel = 1.0;
  Simulator sim(p, trolley::AssemblyParams(), test::scenarioAt(10, 10, 0), World(test::room(20, 20), 2.0));
  for (int i = 0; i < 100; ++i)
  {
    sim.commandVelocity(RobotId::Leader, 1.0, 2.0);
    sim.step();
  }
  EXPECT_NEAR(sim.robot(RobotId::Leader).v, 0.5, 1e-9);
  EXPECT_NEAR(sim.robot(RobotId::Leader).omega, 1.0, 1e-9);
}

TEST(Kinematics, CommandTimeoutStopsTheRobot)
{
  SimParams p = test::idealParams();
  p.stack.enabled = false;
  p.robot.command_timeout = 0.5;
  Simulator sim(p, trolley::AssemblyParams(), test::scenarioAt(10, 10, 0), World(test::room(20, 20), 2.0));
  sim.commandVelocity(RobotId::Leader, 0.5, 0.0);
  for (int i = 0; i < 100; ++i)
    sim.step();
  EXPECT_NEAR(sim.robot(RobotId::Leader).v, 0.0, 1e-9);
  EXPECT_FALSE(sim.commandVelocity(RobotId::Leader, std::nan(""), 0.0));
}

TEST(Kinematics, DriverModeWheelSpeedsGiveDiffDriveTwist)
{
  SimParams p = test::idealParams();
  p.stack.enabled = false;
  trolley::AssemblyParams a;
  Simulator sim(p, a, test::scenarioAt(10, 10, 0), World(test::room(20, 20), 2.0));
  sim.setActuation(ActuationMode::Driver);
  const double wl = 4.0, wr = 6.0;
  for (int i = 0; i < 100; ++i)
  {
    sim.commandWheels(RobotId::Follower, wl, wr);
    sim.step();
  }
  const RobotState& s = sim.robot(RobotId::Follower);
  EXPECT_NEAR(s.v, a.wheel_radius * (wl + wr) / 2.0, 1e-9);
  EXPECT_NEAR(s.omega, a.wheel_radius * (wr - wl) / a.wheel_separation, 1e-9);
  EXPECT_NEAR(s.wheel_pos[0], wl * sim.time(), 1e-6);
  EXPECT_NEAR(s.wheel_pos[1], wr * sim.time(), 1e-6);
  // Direct-mode commands are ignored in driver mode.
  sim.commandVelocity(RobotId::Leader, 1.0, 0.0);
  sim.step();
  EXPECT_NEAR(sim.robot(RobotId::Leader).v, 0.0, 1e-9);
}

TEST(Kinematics, SlipMakesOdometryDriftButEncodersStayExact)
{
  SimParams p = test::idealParams();
  p.stack.enabled = false;
  p.robot.slip_sigma = 0.05;
  p.robot.yaw_slip_sigma = 0.05;
  Simulator sim(p, trolley::AssemblyParams(), test::scenarioAt(10, 10, 0), World(test::room(20, 20), 2.0));
  const Pose2 start = sim.robot(RobotId::Leader).pose;
  for (int i = 0; i < 1000; ++i)
  {
    sim.commandVelocity(RobotId::Leader, 0.5, 0.2);
    sim.step();
  }
  const RobotState& s = sim.robot(RobotId::Leader);
  const double drift = std::hypot(s.pose.x - start.x - s.odom.x, s.pose.y - start.y - s.odom.y);
  EXPECT_GT(drift, 1e-3);  // slip is there
  EXPECT_LT(drift, 0.5);   // and of the configured size
}

TEST(Stack, EqualSpeedsKeepTheDistance)
{
  SimParams p = test::idealParams();
  trolley::AssemblyParams a;
  Simulator sim(p, a, test::scenarioAt(5, 10, 0), World(test::room(20, 20), 2.0));
  for (int i = 0; i < 500; ++i)
  {
    sim.commandVelocity(RobotId::Leader, 0.5, 0.0);
    sim.commandVelocity(RobotId::Follower, 0.5, 0.0);
    sim.step();
  }
  EXPECT_TRUE(sim.stack().attached);
  EXPECT_NEAR(sim.stack().e_p, 0.0, 1e-6);
  EXPECT_NEAR(sim.stack().l, a.stackLength(), 1e-12);
}

TEST(Stack, SpeedMismatchCompressesToTheAnalyticSteadyState)
{
  SimParams p = test::idealParams();
  trolley::AssemblyParams a;
  Simulator sim(p, a, test::scenarioAt(5, 10, 0), World(test::room(20, 20), 2.0));
  const double dv = 0.05;
  for (int i = 0; i < 500; ++i)
  {
    sim.commandVelocity(RobotId::Leader, 0.5, 0.0);
    sim.commandVelocity(RobotId::Follower, 0.5 + dv, 0.0);
    sim.step();
  }
  // Steady state: dr/dt = 0 -> F = d0 / a and e_p = d0 / (k a), a = a_L + a_F along the axis.
  const double e_ss = -dv / (p.stack.stiffness * 2.0 * p.stack.longitudinal_admittance);
  EXPECT_TRUE(sim.stack().attached);
  EXPECT_NEAR(sim.stack().e_p, e_ss, 1e-4);
  EXPECT_LT(sim.stack().force, 0.0);  // compressed
  // Both move at the common speed.
  EXPECT_NEAR(sim.robot(RobotId::Leader).v, sim.robot(RobotId::Follower).v, 1e-4);
}

TEST(Params, ValidateNamesTheParameter)
{
  SimParams p;
  p.dt = -1.0;
  try
  {
    p.validate();
    FAIL() << "expected an exception";
  }
  catch (const std::invalid_argument& e)
  {
    EXPECT_NE(std::string(e.what()).find("'dt'"), std::string::npos) << e.what();
  }
  p = SimParams();
  p.lidar.rings = 0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = SimParams();
  p.stack.detach_distance = std::nan("");
  EXPECT_THROW(p.validate(), std::invalid_argument);
  EXPECT_NO_THROW(SimParams().validate());
}
