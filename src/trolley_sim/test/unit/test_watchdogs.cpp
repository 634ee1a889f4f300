// The drives' own quick stop when their wheel commands stop (driver mode), and the runaway
// detection ("no robot moving without a controller") of the fault campaign (issue 17).
#include <gtest/gtest.h>

#include <cmath>

#include "test_helpers.h"

using namespace trolley_sim;

namespace
{
constexpr double kDt = 0.01;                  ///< idealParams' step [s]
constexpr double kTimeTolerance = 1.5 * kDt;  ///< an event may fall on either neighbouring step [s]

SimParams watchdogParams()
{
  SimParams p = test::idealParams();
  p.robot.command_timeout = 0.5;  // the drives' watchdog (idealParams disables it)
  p.stack.enabled = false;        // two independent robots: one robot's motion does not drag the other
  return p;
}

Simulator makeSim(const SimParams& p, ActuationMode mode)
{
  Simulator sim(p, trolley::AssemblyParams(), test::scenarioAt(10, 10, 0), World(test::room(20, 20), 2.0));
  sim.setActuation(mode);
  return sim;
}

std::vector<Event> ofType(const std::vector<Event>& all, Event::Type t)
{
  std::vector<Event> out;
  for (const Event& e : all)
    if (e.type == t)
      out.push_back(e);
  return out;
}

/// One step; its events appended to `all`.
void step(Simulator& sim, std::vector<Event>& all)
{
  sim.step();
  for (const Event& e : sim.takeEvents())
    all.push_back(e);
}
}  // namespace

TEST(DriveQuickStop, WheelsStopAtTheQuickStopDecelerationWhenTheirCommandsStop)
{
  const SimParams p = watchdogParams();
  Simulator sim = makeSim(p, ActuationMode::Driver);
  std::vector<Event> all;
  for (int i = 0; i < 100; ++i)
  {
    sim.commandWheels(RobotId::Leader, 10.0, 10.0);
    step(sim, all);
  }
  const double last_command = sim.time() - kDt;  // stamped before the last step
  ASSERT_NEAR(sim.robot(RobotId::Leader).wheel_vel[0], 10.0, 1e-9);
  // The drive emulator is gone: no more wheel commands.
  double previous = sim.robot(RobotId::Leader).wheel_vel[0], stopped_at = -1.0;
  while (sim.time() < last_command + 2.0)
  {
    step(sim, all);
    const double w = sim.robot(RobotId::Leader).wheel_vel[0];
    if (sim.time() < last_command + p.robot.command_timeout - 1e-9)
    {
      EXPECT_DOUBLE_EQ(w, 10.0) << "t = " << sim.time() << ": a drive holds its command within its watchdog";
    }
    // Never faster than the quick stop's deceleration (the old model dropped to zero in one step).
    EXPECT_LE(previous - w, p.robot.quick_stop_deceleration * kDt + 1e-9) << "t = " << sim.time();
    EXPECT_GE(w, 0.0);
    if (stopped_at < 0.0 && w == 0.0)
      stopped_at = sim.time();
    previous = w;
  }
  const std::vector<Event> stops = ofType(all, Event::Type::DriveStopped);
  ASSERT_EQ(stops.size(), 1u);  // the follower never had a command: no stop to report
  EXPECT_EQ(stops[0].body_a, "leader");
  EXPECT_NEAR(stops[0].time, last_command + p.robot.command_timeout, kTimeTolerance);
  EXPECT_NEAR(stops[0].value, 10.0, 1e-9);
  EXPECT_NE(stops[0].description.find("quick stop"), std::string::npos);
  // Stopped within the ramp's time 10 / 60 s after the watchdog.
  ASSERT_GT(stopped_at, 0.0);
  EXPECT_NEAR(stopped_at, last_command + p.robot.command_timeout + 10.0 / p.robot.quick_stop_deceleration,
              2.0 * kTimeTolerance);
  EXPECT_TRUE(sim.robot(RobotId::Leader).quick_stop);
  EXPECT_FALSE(sim.robot(RobotId::Follower).quick_stop);
  EXPECT_NEAR(sim.robot(RobotId::Leader).v, 0.0, 1e-12);
  // Commands back (the emulator restarted): the drive follows them again, INFO event.
  all.clear();
  sim.commandWheels(RobotId::Leader, 4.0, 4.0);
  step(sim, all);
  EXPECT_FALSE(sim.robot(RobotId::Leader).quick_stop);
  EXPECT_NEAR(sim.robot(RobotId::Leader).wheel_vel[1], 4.0, 1e-9);
  const std::vector<Event> info = ofType(all, Event::Type::Info);
  ASSERT_EQ(info.size(), 1u);
  EXPECT_NE(info[0].description.find("ended"), std::string::npos);
}

TEST(DriveQuickStop, EachWheelRampsFromItsOwnSpeedWithTheVelocityLag)
{
  SimParams p = watchdogParams();
  p.robot.velocity_lag = 0.1;
  Simulator sim = makeSim(p, ActuationMode::Driver);
  std::vector<Event> all;
  for (int i = 0; i < 200; ++i)
  {
    sim.commandWheels(RobotId::Follower, 12.0, -6.0);  // turning
    step(sim, all);
  }
  std::array<double, 2> prev = sim.robot(RobotId::Follower).wheel_vel;
  for (int i = 0; i < 150; ++i)
  {
    step(sim, all);
    const std::array<double, 2> w = sim.robot(RobotId::Follower).wheel_vel;
    for (int k = 0; k < 2; ++k)
      EXPECT_LE(std::fabs(w[k] - prev[k]), p.robot.quick_stop_deceleration * kDt + 1e-9);
    prev = w;
  }
  EXPECT_LT(std::fabs(prev[0]), 0.05);
  EXPECT_LT(std::fabs(prev[1]), 0.05);
  EXPECT_EQ(ofType(all, Event::Type::DriveStopped).size(), 1u);
}

TEST(Runaway, WheelsDrivenWithoutAControllerRaiseOneRunawayEvent)
{
  // Driver mode: the drives keep the wheels turning (their commands keep coming, e.g. a drive that
  // never stops on its own), but the motion planner and the base driver are gone at t = 1 s.
  const SimParams p = watchdogParams();
  Simulator sim = makeSim(p, ActuationMode::Driver);
  std::vector<Event> all;
  while (sim.time() < 6.0 - 1e-9)
  {
    sim.commandWheels(RobotId::Leader, 5.0, 5.0);
    sim.heardController(RobotId::Follower, ControllerLink::CmdVel);  // the follower stands, controlled
    sim.heardController(RobotId::Follower, ControllerLink::DriverOdom);
    if (sim.time() < 1.0 - 1e-9)
    {
      sim.heardController(RobotId::Leader, ControllerLink::CmdVel);
      sim.heardController(RobotId::Leader, ControllerLink::DriverOdom);
    }
    step(sim, all);
    if (sim.time() < 2.4)
    {
      EXPECT_FALSE(sim.robot(RobotId::Leader).runaway) << "t = " << sim.time();
    }
  }
  const std::vector<Event> run = ofType(all, Event::Type::Runaway);
  ASSERT_EQ(run.size(), 1u) << "one event per episode";
  EXPECT_EQ(run[0].body_a, "leader");
  // Last sign of life just before t = 1.0, no controller after 0.5 s more, runaway 1.0 s later.
  EXPECT_NEAR(run[0].time, 1.0 + p.runaway.controller_timeout + p.runaway.time, kTimeTolerance);
  EXPECT_NEAR(run[0].value, 5.0 * trolley::AssemblyParams().wheel_radius, 1e-9);
  EXPECT_NE(run[0].description.find("without a controller"), std::string::npos) << run[0].description;
  EXPECT_NE(run[0].description.find("last cmd_vel"), std::string::npos) << run[0].description;
  EXPECT_TRUE(sim.robot(RobotId::Leader).runaway);
  EXPECT_FALSE(sim.robot(RobotId::Follower).runaway);
  // It stops: the episode ends with an INFO event, and nothing more.
  all.clear();
  for (int i = 0; i < 100; ++i)
  {
    sim.commandWheels(RobotId::Leader, 0.0, 0.0);
    step(sim, all);
  }
  EXPECT_FALSE(sim.robot(RobotId::Leader).runaway);
  EXPECT_TRUE(ofType(all, Event::Type::Runaway).empty());
  const std::vector<Event> info = ofType(all, Event::Type::Info);
  ASSERT_EQ(info.size(), 1u);
  EXPECT_NE(info[0].description.find("runaway of the leader ended"), std::string::npos) << info[0].description;
}

TEST(Runaway, ADeadBaseDriverIsNoControllerEvenWithFreshCmdVel)
{
  // Driver mode: the planner still sends cmd_vel, but the base driver (its odometry) is gone while
  // the wheels keep turning.
  const SimParams p = watchdogParams();
  Simulator sim = makeSim(p, ActuationMode::Driver);
  std::vector<Event> all;
  while (sim.time() < 4.0 - 1e-9)
  {
    sim.commandWheels(RobotId::Leader, 0.0, 3.0);  // turning
    sim.heardController(RobotId::Leader, ControllerLink::CmdVel);
    if (sim.time() < 0.5 - 1e-9)
      sim.heardController(RobotId::Leader, ControllerLink::DriverOdom);
    step(sim, all);
  }
  const std::vector<Event> run = ofType(all, Event::Type::Runaway);
  ASSERT_EQ(run.size(), 1u);
  EXPECT_NEAR(run[0].time, 0.5 + p.runaway.controller_timeout + p.runaway.time, kTimeTolerance);
  EXPECT_NE(run[0].description.find("base driver odom"), std::string::npos) << run[0].description;
}

TEST(Runaway, TheDrivesQuickStopPreventsARunawayWhenEverythingDies)
{
  // The follower's nodelet manager is killed at t = 1 s while the robot drives at 0.85 m/s: no more
  // wheel commands, no cmd_vel, no odometry. The drives stop within 0.5 s + 10/60 s; the robot
  // moves without a controller for less than runaway/time: no RUNAWAY.
  const SimParams p = watchdogParams();
  Simulator sim = makeSim(p, ActuationMode::Driver);
  std::vector<Event> all;
  while (sim.time() < 5.0 - 1e-9)
  {
    if (sim.time() < 1.0 - 1e-9)
    {
      sim.commandWheels(RobotId::Follower, 10.0, 10.0);
      sim.heardController(RobotId::Follower, ControllerLink::CmdVel);
      sim.heardController(RobotId::Follower, ControllerLink::DriverOdom);
    }
    step(sim, all);
  }
  EXPECT_EQ(ofType(all, Event::Type::DriveStopped).size(), 1u);
  EXPECT_TRUE(ofType(all, Event::Type::Runaway).empty());
  EXPECT_NEAR(sim.robot(RobotId::Follower).v, 0.0, 1e-12);
}

TEST(Runaway, DirectModeCountsCmdVelAsTheController)
{
  // Direct mode, the planner stops publishing at t = 1 s. With the drives' watchdog the robot ramps
  // to zero at max_accel and no runaway is raised; a drive without a watchdog keeps the last
  // command and runs away.
  for (const bool watchdog : { true, false })
  {
    SimParams p = watchdogParams();
    p.robot.max_accel = 1.0;
    if (!watchdog)
      p.robot.command_timeout = 1e6;
    Simulator sim = makeSim(p, ActuationMode::Direct);
    std::vector<Event> all;
    while (sim.time() < 5.0 - 1e-9)
    {
      if (sim.time() < 1.0 - 1e-9)
        sim.commandVelocity(RobotId::Leader, 0.5, 0.0);
      step(sim, all);
    }
    const std::vector<Event> run = ofType(all, Event::Type::Runaway);
    if (watchdog)
    {
      EXPECT_TRUE(run.empty());
    }
    else
    {
      ASSERT_EQ(run.size(), 1u);
      EXPECT_NEAR(run[0].time, 1.0 + p.runaway.controller_timeout + p.runaway.time, kTimeTolerance);
    }
  }
}

TEST(Runaway, StandingRobotsWithoutAControllerAreNoRunaway)
{
  Simulator sim = makeSim(watchdogParams(), ActuationMode::Driver);
  std::vector<Event> all;
  for (int i = 0; i < 500; ++i)
    step(sim, all);
  EXPECT_TRUE(all.empty());
}
