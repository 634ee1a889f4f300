// The NMPC reacts to an invalid state at once (issue 21, "link down 1 s: both robots stopped within
// 0.6 s"): the leader's EKF marks /trolley/state invalid when the follower's odometry goes stale, and
// the coordinated stop starts on that message instead of at the next 30 Hz timer cycle (up to 33 ms
// later, while the follower's own watchdog is already braking it), and the ramp stays the same ramp
// in time: the timer cycle after the event steps it only by the time since the event.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "supervised_loop.h"
#include "trolley_nmpc/nmpc_param_table.h"

using namespace trolley_nmpc;

namespace
{
constexpr double kTol = 1e-9;

struct EventStop : public ::testing::Test, test::SupervisedLoop
{
  // config/base_driver.yaml: max_deceleration 5.0 m/s^2, max_angular_deceleration 10.0 rad/s^2.
  EventStop() : SupervisedLoop(test::driveLimits(5.0, 10.0)) {}

  StateInput state(bool valid, double t) const
  {
    StateInput in;
    in.x = x;
    in.valid = valid;
    in.status = valid ? "" : "follower odom stale 0.12 s";
    in.arrival.stamp = t;
    in.arrival.at = { t, t };
    return in;
  }
  /// One timer cycle at `now` with a fresh valid state; the plant integrates one period.
  SupervisedCycle driveCycle()
  {
    EXPECT_FALSE(supervisor.onState(state(true, now), { now, now }).has_value());
    const SupervisedCycle c = supervisor.cycle({ now, now });
    x = integrateUnicycles(x, c.out.command, period());
    now += period();
    return c;
  }
  /// Drives for `seconds` and returns the last command (the one a stop starts from).
  Input drive(double seconds)
  {
    Input last{};
    for (double t = 0.0; t < seconds; t += period())
    {
      const SupervisedCycle c = driveCycle();
      EXPECT_TRUE(c.out.solved) << c.out.message;
      last = c.out.command;
    }
    return last;
  }
  /// The blind stop's duration from `base`: the input that needs the longest ramp at the drivers' decelerations.
  double blindStopTime(const Input& base) const
  {
    const NmpcParams& p = controller.params();
    const double lim[4] = { p.leader_driver.max_deceleration, p.leader_driver.max_angular_deceleration,
                            p.follower_driver.max_deceleration, p.follower_driver.max_angular_deceleration };
    double d = 0.0;
    for (int j = 0; j < 4; ++j)
      d = std::max(d, std::abs(base[j]) / lim[j]);
    return d;
  }

  double now{ 100.0 };  ///< the next timer cycle's time (ROS time = wall time: a robot) [s]
};
}  // namespace

TEST_F(EventStop, InvalidStateStopsAtOnceAndTheRampKeepsItsSlopeInTime)
{
  const Input base = drive(3.0);
  ASSERT_GT(std::abs(base[0]), 0.2) << "not moving: no stop to test";
  const double D = blindStopTime(base);
  ASSERT_GT(D, 2.0 * period()) << "a stop of a few cycles is needed to see the ramp's slope";

  // The invalid state arrives 40 % into the period after the last timer cycle.
  const double t_event = now - period() + 0.4 * period();
  const std::optional<SupervisedCycle> e = supervisor.onState(state(false, t_event), { t_event, t_event });
  ASSERT_TRUE(e.has_value()) << "an invalid state must stop the assembly at once, not at the next cycle";
  EXPECT_TRUE(e->out.stopping);
  EXPECT_EQ(e->out.stop_cause, StopCause::kStateUnavailable);
  EXPECT_EQ(e->state_problem, StateProblem::kInvalid);
  EXPECT_NE(e->out.message.find("follower odom stale"), std::string::npos) << e->out.message;

  // Each stop command is the ramp one period ahead of when it is published: factor(t) = 1 - (t + T - t_event) / D,
  // one common factor on all four inputs, never steeper than the drivers' decelerations.
  auto expectOnRamp = [&](const CycleOutput& out, double t_pub) {
    const double f = std::max(0.0, 1.0 - (t_pub + period() - t_event) / D);
    EXPECT_NEAR(out.stop_factor, f, 1e-9) << "published at t_event + " << t_pub - t_event;
    for (int j = 0; j < 4; ++j)
      EXPECT_NEAR(out.command[j], f * base[j], 1e-9) << "input " << j;
  };
  expectOnRamp(e->out, t_event);

  // Later invalid states are no new events (the timer paces the rest of the stop).
  EXPECT_FALSE(supervisor.onState(state(false, t_event + 0.01), { t_event + 0.01, t_event + 0.01 }).has_value());
  double t_zero = -1.0;
  for (int k = 0; k < 100 && t_zero < 0.0; ++k, now += period())
  {
    const SupervisedCycle c = supervisor.cycle({ now, now });
    EXPECT_EQ(c.out.stop_cause, StopCause::kStateUnavailable);
    expectOnRamp(c.out, now);
    if (std::all_of(c.out.command.begin(), c.out.command.end(), [](double v) { return v == 0.0; }))
      t_zero = now;
  }
  ASSERT_GT(t_zero, 0.0) << "never came to rest";
  // The zero command goes out at the first publication at least D - T after the event: D - T + 0.6 T after
  // it at the latest (the timer's phase), i.e. 0.6 T earlier than a stop started at the next timer cycle.
  EXPECT_GE(t_zero, t_event + D - period() - kTol);
  EXPECT_LT(t_zero, t_event + D - period() + period());
}

TEST_F(EventStop, OneEventPerOutageAndNoneWhileValid)
{
  drive(2.0);
  // Valid states never run a cycle out of the timer (driveCycle() checks every one).
  const double t1 = now - 0.5 * period();
  ASSERT_TRUE(supervisor.onState(state(false, t1), { t1, t1 }).has_value());
  // Invalid again before the timer: the stop is under way, no second event.
  EXPECT_FALSE(supervisor.onState(state(false, t1 + 0.005), { t1 + 0.005, t1 + 0.005 }).has_value());
  for (int k = 0; k < 3; ++k, now += period())
  {
    EXPECT_FALSE(supervisor.onState(state(false, now), { now, now }).has_value());
    EXPECT_EQ(supervisor.cycle({ now, now }).out.stop_cause, StopCause::kStateUnavailable);
  }
  // The state returns: the next drop is an event again.
  driveCycle();
  const double t2 = now - 0.5 * period();
  EXPECT_TRUE(supervisor.onState(state(false, t2), { t2, t2 }).has_value());
}

TEST_F(EventStop, NoEventWithoutAPath)
{
  controller.setPath({});
  EXPECT_FALSE(supervisor.onState(state(false, now), { now, now }).has_value());
  EXPECT_EQ(supervisor.cycle({ now, now }).out.stop_cause, StopCause::kNoPath);
}

TEST_F(EventStop, EventAtTheTimerInstantDoesNotSteepenTheRamp)
{
  const Input base = drive(3.0);
  const double D = blindStopTime(base);
  // The event and the timer cycle at the same ROS time (a lock-stepped simulation): the timer's cycle steps by 0.
  const std::optional<SupervisedCycle> e = supervisor.onState(state(false, now), { now, now });
  ASSERT_TRUE(e.has_value());
  const SupervisedCycle c = supervisor.cycle({ now, now });
  EXPECT_NEAR(c.out.stop_factor, e->out.stop_factor, 1e-12);
  EXPECT_NEAR(e->out.stop_factor, std::max(0.0, 1.0 - period() / D), 1e-9);
}

TEST_F(EventStop, ControllerStopStepsByTheElapsedTimeAfterItsFirstCycle)
{
  const Input base = drive(3.0);
  const double D = blindStopTime(base);
  const double T = period();
  // First cycle: one period whatever `elapsed` says (its command is the ramp one period ahead).
  EXPECT_NEAR(controller.stop(StopCause::kStateUnavailable, "test", 0.001).stop_factor, 1.0 - T / D, 1e-9);
  // Then by the elapsed time, at most one period; negative or NaN: one period.
  ASSERT_GT(D, 2.25 * T) << "a stop of a few cycles is needed";
  EXPECT_NEAR(controller.stop(StopCause::kStateUnavailable, "test", 0.25 * T).stop_factor, 1.0 - 1.25 * T / D, 1e-9);
  EXPECT_NEAR(controller.stop(StopCause::kStateUnavailable, "test", 10.0 * T).stop_factor, 1.0 - 2.25 * T / D, 1e-9);
  EXPECT_NEAR(controller.stop(StopCause::kStateUnavailable, "test", std::nan("")).stop_factor,
              std::max(0.0, 1.0 - 3.25 * T / D), 1e-9);
}

// ---- the last cycle's command re-published between cycles (NodeSettings::cmd_repeat_rate) ------------------

TEST_F(EventStop, RepeatsTheLastCycleCommandOnlyWhileTheCyclesRun)
{
  const double max_age = CycleSupervisor::kRepeatPeriods * period();
  EXPECT_FALSE(supervisor.repeatCommand(now).has_value()) << "nothing to repeat before the first cycle";
  const Input u = drive(1.0);
  const double t_last = now - period();  // the last cycle's time
  for (double dt : { 0.0, period() / 3.0, 2.0 * period() / 3.0, period(), max_age })
  {
    const std::optional<Input> r = supervisor.repeatCommand(t_last + dt);
    ASSERT_TRUE(r.has_value()) << "dt " << dt;
    for (int j = 0; j < 4; ++j)
      EXPECT_EQ((*r)[j], u[j]) << "input " << j;
  }
  // The cycles stopped (a hung solve, a dead timer): silence, so the drivers' watchdogs fire.
  EXPECT_FALSE(supervisor.repeatCommand(t_last + max_age + 1e-3).has_value());
  EXPECT_FALSE(supervisor.repeatCommand(t_last - 0.5).has_value()) << "ROS time went back";
  EXPECT_FALSE(supervisor.repeatCommand(std::nan("")).has_value());
  // An event's stop cycle is the last cycle too: its (reduced) command is what is repeated.
  const double t_event = t_last + 0.5 * period();
  const std::optional<SupervisedCycle> e = supervisor.onState(state(false, t_event), { t_event, t_event });
  ASSERT_TRUE(e.has_value());
  const std::optional<Input> r = supervisor.repeatCommand(t_event + 0.01);
  ASSERT_TRUE(r.has_value());
  for (int j = 0; j < 4; ++j)
    EXPECT_EQ((*r)[j], e->out.command[j]) << "input " << j;
  EXPECT_LT(std::abs((*r)[0]), std::abs(u[0]));
}

TEST(CmdRepeatRate, IsOffOrAboveTheControlRate)
{
  NodeSettings s;  // rate 30 Hz
  s.cmd_repeat_rate = 0.0;
  EXPECT_NO_THROW(s.validate());
  s.cmd_repeat_rate = 90.0;
  EXPECT_NO_THROW(s.validate());
  for (double bad : { 30.0, 20.0 })  // would repeat nothing between cycles: said, not ignored
  {
    s.cmd_repeat_rate = bad;
    try
    {
      s.validate();
      ADD_FAILURE() << "cmd_repeat_rate " << bad << " accepted";
    }
    catch (const trolley::ParamError& e)
    {
      EXPECT_NE(std::string(e.what()).find("cmd_repeat_rate"), std::string::npos) << e.what();
    }
  }
}
