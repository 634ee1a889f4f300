// Lock-step of trolley_sim/SimNodelet (~lockstep): sim time stops at the controller's next cycle until
// that cycle's trolley_msgs/NmpcStatus arrives, runs free before the first one and after a silence of
// ~lockstep_timeout, and ignores messages without cycle_time/period. The test plays the controller.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <trolley_msgs/NmpcStatus.h>

#include <atomic>
#include <cmath>
#include <functional>
#include <limits>

namespace
{
constexpr double kPeriod = 0.1;  // [s] sim time between the fake controller's cycles
constexpr double kDt = 0.01;     // physics step of config/sim.yaml [s]

std::atomic<double> g_clock{ -1.0 };

void onClock(const rosgraph_msgs::ClockConstPtr& m)
{
  g_clock = m->clock.toSec();
}

double clockNow()
{
  return g_clock.load();
}

/// Spins (wall time) until cond() or `wall_seconds` pass.
bool waitWall(const std::function<bool()>& cond, double wall_seconds)
{
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(wall_seconds);
  while (ros::ok() && ros::WallTime::now() < end)
  {
    if (cond())
      return true;
    ros::WallDuration(0.005).sleep();
  }
  return cond();
}

trolley_msgs::NmpcStatus cycle(double t, double period)
{
  trolley_msgs::NmpcStatus s;
  s.cycle_time = ros::Time(t);
  s.period = period;
  return s;
}
}  // namespace

TEST(SimLockstep, StopsAtTheNextCycleAndRunsFreeWithoutController)
{
  ros::NodeHandle nh;
  ros::Subscriber clock_sub = nh.subscribe("/clock", 100, onClock);
  ros::Publisher status_pub = nh.advertise<trolley_msgs::NmpcStatus>("/trolley/nmpc/status", 10);
  ros::AsyncSpinner spinner(1);
  spinner.start();

  // Before any cycle: free running (real_time_factor 0 = as fast as possible).
  ASSERT_TRUE(waitWall([] { return clockNow() > 1.0; }, 20.0)) << "no /clock";
  ASSERT_TRUE(waitWall([&] { return status_pub.getNumSubscribers() > 0; }, 5.0)) << "the simulator does not subscribe";

  // A cycle at t0: the simulation stops at the first step at or after t0 + period + lockstep_latency
  // (config/sim.yaml: the sim may run this far past a cycle's due time while the controller solves).
  const double latency = ros::param::param("/sim/lockstep_latency", 0.0);
  const double t0 = clockNow();
  status_pub.publish(cycle(t0, kPeriod));
  ros::WallDuration(0.3).sleep();  // a free-running simulator would pass several sim seconds
  const double held = clockNow();
  EXPECT_GE(held, t0 + kPeriod + latency - 1e-6);
  EXPECT_LE(held, t0 + kPeriod + latency + 2.0 * kDt + 1e-6);
  ros::WallDuration(0.2).sleep();
  EXPECT_DOUBLE_EQ(clockNow(), held) << "sim time passed a cycle the controller has not run";

  // A malformed cycle (no period) does not release it.
  status_pub.publish(cycle(held, std::numeric_limits<double>::quiet_NaN()));
  ros::WallDuration(0.2).sleep();
  EXPECT_DOUBLE_EQ(clockNow(), held);

  // Ten cycles in lock-step: each one releases exactly one period.
  double t = held;
  for (int i = 0; i < 10; ++i)
  {
    status_pub.publish(cycle(t - latency, kPeriod));  // the cycle due at t - latency, held since t
    ASSERT_TRUE(waitWall([&] { return clockNow() >= t + kPeriod - 1e-6; }, 2.0)) << "cycle " << i;
    ros::WallDuration(0.05).sleep();
    EXPECT_LE(clockNow(), t + kPeriod + 2.0 * kDt + 1e-6) << "cycle " << i;
    t = clockNow();
  }

  // The controller goes silent: after ~lockstep_timeout (2 s wall) the simulation runs free again.
  EXPECT_TRUE(waitWall([&] { return clockNow() > t + 2.0; }, 8.0)) << "stuck at " << clockNow();
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "sim_lockstep_check");
  return RUN_ALL_TESTS();
}
