// The cycle supervisor (issue 17, "detachment when the follower is starved"): every reason to stop
// ends in a coordinated stop of both robots, also when the state is unavailable (invalid, stale,
// never received), and staleness is judged on both clocks (staleness.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include "supervised_loop.h"
#include "trolley_common/staleness.h"

using namespace trolley_nmpc;

namespace
{
constexpr double kTol = 1e-9;
constexpr int kMaxStopCycles = 300;

/// Drivers with decelerations 1.5 m/s^2 and 4.0 rad/s^2 (config/base_driver.yaml before issue 21; the ramps
/// below are checked against these limits, whatever the deployed ones are).
DriveLimits baseDriverYaml()
{
  return test::driveLimits(1.5, 4.0);
}

bool isZero(const Input& u)
{
  return std::all_of(u.begin(), u.end(), [](double v) { return v == 0.0; });
}

/// Closed loop through the supervisor on simulated clocks: ROS time advances by one control period
/// per cycle; the wall clock by `wall_per_cycle` (= the period on a robot, 1/5 of it at 5x).
struct Loop : public ::testing::Test, test::SupervisedLoop
{
  Loop() : SupervisedLoop(baseDriverYaml()) {}

  /// The estimator publishes the true state now (valid or not).
  void publishState(bool valid = true, const std::string& status = "")
  {
    StateInput in;
    in.x = x;
    in.valid = valid;
    in.status = status;
    in.arrival.stamp = now.ros;
    in.arrival.at = now;
    supervisor.setState(in);
  }
  /// One cycle: the plant integrates the command over one period, both clocks advance.
  SupervisedCycle cycle()
  {
    const SupervisedCycle c = supervisor.cycle(now);
    x = integrateUnicycles(x, c.out.command, period());
    now.ros += period();
    now.wall += wall_per_cycle;
    return c;
  }
  /// Drives normally (fresh valid state every cycle) for `seconds`; returns the last command.
  Input drive(double seconds)
  {
    Input last{};
    for (double t = 0.0; t < seconds; t += period())
    {
      publishState();
      const SupervisedCycle c = cycle();
      EXPECT_TRUE(c.out.solved) << c.out.message;
      EXPECT_EQ(c.state_problem, StateProblem::kNone);
      last = c.out.command;
    }
    return last;
  }

  /// Runs cycles (with `publish` before each) until the command is zero and checks the coordinated
  /// stop from `base`: one common factor on every input, non-increasing, every step within the NMPC's
  /// and the drivers' limits, the follower never faster than its scaled command nor moving after the
  /// leader stopped, zero within the ramp time of the tightest limit.
  /// `factor0`, `last0`: the stop's state when its first cycle already ran (else 1 and base).
  void expectCoordinatedStop(const Input& base, StopCause cause, const std::function<void()>& publish,
                             double factor0 = 1.0, const Input* last0 = nullptr)
  {
    const NmpcParams& p = controller.params();
    // A stop with a state ramps within a_max / alpha_max; a blind one (no state) at the drivers'
    // max_deceleration, the fastest neither driver clips.
    const bool blind = cause == StopCause::kStateUnavailable;
    const double lim[4] = {
      blind ? p.leader_driver.max_deceleration : std::min(p.a_max_leader, p.leader_driver.max_deceleration),
      blind ? p.leader_driver.max_angular_deceleration
            : std::min(p.alpha_max_leader, p.leader_driver.max_angular_deceleration),
      blind ? p.follower_driver.max_deceleration : std::min(p.a_max_follower, p.follower_driver.max_deceleration),
      blind ? p.follower_driver.max_angular_deceleration
            : std::min(p.alpha_max_follower, p.follower_driver.max_angular_deceleration)
    };
    double stop_time = 0.0;
    for (int j = 0; j < 4; ++j)
      stop_time = std::max(stop_time, std::abs(base[j]) / lim[j]);
    Input last = last0 != nullptr ? *last0 : base;
    double factor = factor0;
    int cycles = last0 != nullptr ? 1 : 0;
    bool leader_stopped = false;
    for (; cycles < kMaxStopCycles; ++cycles)
    {
      publish();
      const SupervisedCycle c = cycle();
      const Input& u = c.out.command;
      EXPECT_TRUE(c.out.stopping);
      EXPECT_FALSE(c.out.solved);
      EXPECT_EQ(c.out.stop_cause, cause) << stopCauseName(c.out.stop_cause) << ": " << c.out.message;
      // One common factor on all four inputs, never increasing.
      EXPECT_LE(c.out.stop_factor, factor + kTol);
      factor = c.out.stop_factor;
      for (int j = 0; j < 4; ++j)
      {
        EXPECT_NEAR(u[j], factor * base[j], 1e-9) << "input " << j << " cycle " << cycles;
        EXPECT_LE(std::abs(u[j] - last[j]), lim[j] * period() + kTol) << "input " << j << " cycle " << cycles;
      }
      // The follower is never faster than its scaled command and never moves once the leader stopped.
      EXPECT_LE(std::abs(u[2]), factor * std::abs(base[2]) + kTol);
      if (leader_stopped)
      {
        EXPECT_EQ(u[2], 0.0) << "follower pushing into a stopped leader, cycle " << cycles;
      }
      leader_stopped = leader_stopped || u[0] == 0.0;
      last = u;
      if (isZero(u))
        break;
    }
    ASSERT_LT(cycles, kMaxStopCycles) << "never came to rest";
    EXPECT_LE(cycles * period(), stop_time + period() + kTol);
    // The ramp uses its limits: it is not slower than one period beyond the stop time.
    EXPECT_GE(cycles * period(), stop_time - period() - kTol);
  }

  ClockReading now{ 100.0, 5000.0 };
  double wall_per_cycle{ 1.0 / 30.0 };
};
}  // namespace

// ---- the two-clock staleness rule ----------------------------------------------------------

TEST(Staleness, OnARobotTheRuleIsThePlainAgeCheck)
{
  // Both clocks are the same clock: age_wall == age_ros, stale exactly when age > timeout.
  const double timeout = 0.2;
  for (double latency : { 0.0, 0.03 })
    for (double age = 0.0; age < 0.5; age += 0.01)
    {
      Arrival a;
      a.stamp = 10.0;
      a.at = { 10.0 + latency, 10.0 + latency };
      const ClockReading now{ 10.0 + age, 10.0 + age };
      if (age < latency)
        continue;  // cannot check before it arrived
      const Age r = checkAge(a, now, timeout);
      EXPECT_NEAR(r.wall, r.ros, 1e-12);
      // The old rule: now - stamp > timeout, in ROS time; the two-clock rule gives the same.
      EXPECT_EQ(r.freshness == Freshness::Stale, now.ros - a.stamp > timeout)
          << "age " << age << " latency " << latency;
      EXPECT_EQ(checkAge(a, now, timeout, true).freshness, r.freshness) << "age " << age << " latency " << latency;
    }
}

TEST(Staleness, SimFasterThanWall)
{
  const double timeout = 0.2;
  Arrival a;
  a.stamp = 10.0;
  a.at = { 10.0, 500.0 };
  // 5x: a 100 ms wall hiccup is 0.5 s of sim time. Both ages are reported either way.
  const Age h = checkAge(a, { 10.5, 500.1 }, timeout);
  EXPECT_NEAR(h.ros, 0.5, 1e-12);
  EXPECT_NEAR(h.wall, 0.1, 1e-12);
  // Default rule: ROS time (the clock of the physics and of every watchdog downstream): stale.
  EXPECT_EQ(h.freshness, Freshness::Stale);
  // Both clocks: old in sim time only -> fresh; gone for 0.25 s of wall time (1.25 s sim) -> stale.
  EXPECT_EQ(checkAge(a, { 10.5, 500.1 }, timeout, true).freshness, Freshness::Fresh);
  EXPECT_EQ(checkAge(a, { 11.25, 500.25 }, timeout, true).freshness, Freshness::Stale);
  // Sim slower than wall (paused /clock, lock-step waiting): sim time decides under both rules.
  EXPECT_EQ(checkAge(a, { 10.1, 503.0 }, timeout).freshness, Freshness::Fresh);
  EXPECT_EQ(checkAge(a, { 10.1, 503.0 }, timeout, true).freshness, Freshness::Fresh);
  // The transport latency at arrival counts on the wall clock too.
  a.at = { 10.15, 500.0 };
  EXPECT_EQ(checkAge(a, { 10.5, 500.06 }, timeout, true).freshness, Freshness::Stale);
  // No wall clock: ROS time only.
  EXPECT_EQ(checkAge(a, { 10.5, std::numeric_limits<double>::quiet_NaN() }, timeout, true).freshness, Freshness::Stale);
  // From the future.
  EXPECT_EQ(checkAge(a, { 9.7, 500.0 }, timeout).freshness, Freshness::FromFuture);
}

// ---- coordinated stops ---------------------------------------------------------------------

TEST_F(Loop, InvalidStateMidMotionGivesCoordinatedStopThenRampsUpFromRest)
{
  const Input base = drive(3.0);
  ASSERT_GT(std::abs(base[0]), 0.3);
  ASSERT_GT(std::abs(base[2]), 0.3);
  // The estimator marks the state invalid (e.g. "follower odom stale"): no state for the controller.
  expectCoordinatedStop(base, StopCause::kStateUnavailable,
                        [this] { publishState(false, "follower odom stale 0.62 s"); });
  // Stays at rest while the state is invalid.
  for (int i = 0; i < 10; ++i)
  {
    publishState(false, "follower odom stale");
    const SupervisedCycle c = cycle();
    EXPECT_EQ(c.state_problem, StateProblem::kInvalid);
    EXPECT_NE(c.out.message.find("follower odom stale"), std::string::npos) << c.out.message;
    EXPECT_TRUE(isZero(c.out.command));
  }
  // The state returns: the controller solves again and ramps up from rest within the bounds.
  const NmpcParams& p = controller.params();
  const double amax[4] = { p.a_max_leader, p.alpha_max_leader, p.a_max_follower, p.alpha_max_follower };
  Input last{};
  for (int i = 0; i < 30; ++i)
  {
    publishState();
    const SupervisedCycle c = cycle();
    EXPECT_TRUE(c.out.solved) << c.out.message;
    EXPECT_EQ(c.out.stop_cause, StopCause::kNone);
    for (int j = 0; j < 4; ++j)
      EXPECT_LE(std::abs(c.out.command[j] - last[j]), amax[j] * period() + kTol) << "input " << j << " cycle " << i;
    last = c.out.command;
  }
  EXPECT_GT(last[0], 0.1) << "did not resume";
}

TEST_F(Loop, StateReturningMidStopResumesFromTheReducedCommand)
{
  const Input base = drive(3.0);
  Input last = base;
  for (int i = 0; i < 5; ++i)
  {
    publishState(false, "follower pose stale");
    last = cycle().out.command;
  }
  ASSERT_LT(last[0], base[0]);
  ASSERT_GT(last[0], 0.0);
  publishState();
  const SupervisedCycle c = cycle();
  EXPECT_TRUE(c.out.solved) << c.out.message;
  const NmpcParams& p = controller.params();
  EXPECT_LE(std::abs(c.out.command[0] - last[0]), p.a_max_leader * period() + kTol);
  EXPECT_LE(std::abs(c.out.command[2] - last[2]), p.a_max_follower * period() + kTol);
}

TEST_F(Loop, StaleStateByDefaultInRosTimeAlsoAt5x)
{
  wall_per_cycle = period() / 5.0;  // sim time at 5x the wall clock
  drive(3.0);
  publishState();
  const double stamp = now.ros;
  SupervisedCycle c;
  double age = 0.0;
  for (int i = 0; i < 100; ++i)
  {
    age = now.ros - stamp;
    c = cycle();
    if (c.state_problem != StateProblem::kNone)
      break;
  }
  EXPECT_EQ(c.state_problem, StateProblem::kStale);
  EXPECT_GT(age, supervisor.settings().state_timeout);
  EXPECT_LE(age, supervisor.settings().state_timeout + period() + kTol);
  // The message tells a starved producer from a dead one: both ages.
  EXPECT_NE(c.out.message.find("in wall time"), std::string::npos) << c.out.message;
}

TEST_F(Loop, StaleStateOnBothClocksOption)
{
  SupervisorSettings s;
  s.stale_on_both_clocks = true;
  CycleSupervisor both(s, controller);
  wall_per_cycle = period() / 5.0;  // sim time at 5x the wall clock
  drive(3.0);
  StateInput in;
  in.x = x;
  in.valid = true;
  in.arrival.stamp = now.ros;
  in.arrival.at = now;
  both.setState(in);
  int cycles = 0;
  SupervisedCycle c;
  for (;; ++cycles)
  {
    c = both.cycle(now);
    x = integrateUnicycles(x, c.out.command, period());
    now.ros += period();
    now.wall += wall_per_cycle;
    if (c.state_problem != StateProblem::kNone || cycles > 200)
      break;
    EXPECT_TRUE(c.out.solved) << c.out.message;
  }
  EXPECT_EQ(c.state_problem, StateProblem::kStale);
  EXPECT_EQ(c.out.stop_cause, StopCause::kStateUnavailable);
  // Stale once state_timeout has passed on the wall clock too: 0.2 s wall = 30 cycles at 5x (1 s of
  // sim time), where the ROS-time rule stops after 7.
  const double wall = cycles * wall_per_cycle;
  EXPECT_GE(wall, s.state_timeout - wall_per_cycle - kTol);
  EXPECT_LE(wall, s.state_timeout + wall_per_cycle + kTol);
}

TEST_F(Loop, StaleStateOnARobotStopsAfterTheTimeout)
{
  drive(3.0);  // the wall clock advances like ROS time
  publishState();
  const double stamp = now.ros;
  SupervisedCycle c;
  double age = 0.0;
  for (int i = 0; i < 100; ++i)
  {
    age = now.ros - stamp;
    c = cycle();
    if (c.state_problem != StateProblem::kNone)
      break;
  }
  EXPECT_EQ(c.state_problem, StateProblem::kStale);
  // The first cycle with the state older than state_timeout, as with the sim-time-only rule.
  EXPECT_GT(age, supervisor.settings().state_timeout);
  EXPECT_LE(age, supervisor.settings().state_timeout + period() + kTol);
  EXPECT_TRUE(c.out.stopping);
}

TEST_F(Loop, StaleStateMidMotionGivesCoordinatedStop)
{
  drive(3.0);
  publishState();  // the last state; then the estimator falls silent
  Input base{};
  SupervisedCycle c;
  for (int i = 0; i < 100; ++i)
  {
    c = cycle();
    if (c.state_problem != StateProblem::kNone)
      break;
    base = c.out.command;
  }
  ASSERT_EQ(c.out.stop_cause, StopCause::kStateUnavailable);
  ASSERT_GT(base[0], 0.3);
  // That cycle was the first step of the stop from the command before.
  for (int j = 0; j < 4; ++j)
    EXPECT_NEAR(c.out.command[j], c.out.stop_factor * base[j], 1e-9);
  expectCoordinatedStop(
      base, StopCause::kStateUnavailable, [] {}, c.out.stop_factor, &c.out.command);
}

TEST_F(Loop, NeverReceivedStateGivesZero)
{
  for (int i = 0; i < 5; ++i)
  {
    const SupervisedCycle c = cycle();
    EXPECT_EQ(c.state_problem, StateProblem::kNeverReceived);
    EXPECT_TRUE(isZero(c.out.command));
    EXPECT_NE(c.out.message.find("state"), std::string::npos);
  }
}

TEST_F(Loop, StaleBehaviorGivesCoordinatedStop)
{
  BehaviorInput b;
  b.arrival.stamp = now.ros;
  b.arrival.at = now;
  supervisor.setBehavior(b);
  // The behavior selector falls silent: after behavior_timeout (1 s on both clocks) a hold.
  Input base{};
  SupervisedCycle c;
  for (int i = 0; i < 100; ++i)
  {
    publishState();
    c = cycle();
    if (c.behavior_stale)
      break;
    base = c.out.command;
  }
  ASSERT_TRUE(c.behavior_stale);
  EXPECT_EQ(c.out.stop_cause, StopCause::kBehaviorStale);
  EXPECT_NE(c.out.message.find("behavior stale"), std::string::npos) << c.out.message;
  ASSERT_GT(base[0], 0.1);
  for (int j = 0; j < 4; ++j)
    EXPECT_NEAR(c.out.command[j], c.out.stop_factor * base[j], 1e-9);
  expectCoordinatedStop(
      base, StopCause::kBehaviorStale, [this] { publishState(); }, c.out.stop_factor, &c.out.command);
}

TEST_F(Loop, PathWithdrawnMidMotionGivesCoordinatedStop)
{
  const Input base = drive(3.0);
  controller.setPath({});
  expectCoordinatedStop(base, StopCause::kNoPath, [this] { publishState(); });
}

TEST_F(Loop, SolverFailuresGiveTheSameCoordinatedStop)
{
  drive(3.0);
  NmpcParams p = controller.params();
  p.max_iter = 1;
  p.real_time_iterations = 0;
  p.max_consecutive_failures = 1;
  controller.setParams(p);
  controller.solver().setOption("tol", 1e-12);
  controller.solver().setOption("acceptable_iter", 0);
  const Input base = controller.lastCommand();
  expectCoordinatedStop(base, StopCause::kSolverFailures, [this] { publishState(); });
}

// ---- the drivers' limits -------------------------------------------------------------------

TEST(DriverLimits, AnNmpcBoundAboveADriverLimitIsRejectedNamingIt)
{
  NmpcParams p;
  p.follower_driver = baseDriverYaml();
  EXPECT_NO_THROW(p.validate());
  p.follower_driver.max_deceleration = 0.5;  // below a_max_follower 0.8: the driver would clip the ramps
  try
  {
    p.validate();
    FAIL() << "no exception";
  }
  catch (const std::invalid_argument& e)
  {
    EXPECT_NE(std::string(e.what()).find("a_max_follower"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("linear/max_deceleration"), std::string::npos) << e.what();
  }
  p.follower_driver = baseDriverYaml();
  p.leader_driver.max_angular_acceleration = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

TEST(Supervisor, SettingsValidationNamesTheKey)
{
  SupervisorSettings s;
  EXPECT_NO_THROW(s.validate());
  s.state_timeout = std::numeric_limits<double>::quiet_NaN();
  try
  {
    s.validate();
    FAIL() << "no exception";
  }
  catch (const std::invalid_argument& e)
  {
    EXPECT_NE(std::string(e.what()).find("state_timeout"), std::string::npos);
  }
}
