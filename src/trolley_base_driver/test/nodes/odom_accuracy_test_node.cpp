// rostest: the driver nodelet against the drive emulator nodelet over the UDP gateway transport
// on loopback, in simulated time. This node owns /clock: it advances time in fixed steps,
// plays the simulator's wheels (integrates /<robot>/wheels/command, publishes
// /<robot>/wheels/state), sends cmd_vel at 20 Hz until the wheels have covered the target
// distance, then stops sending. It checks that the odometry agrees with the distance the wheels
// really rolled within 1 %, and that the watchdog brings the wheels to zero once cmd_vel stops.
// Last, the driver nodelet is unloaded mid-motion: the drives must stop by themselves within 0.5 s.
// Lock-step: after each clock step it waits (bounded) for the emulator's wheels/command of that
// step, so the result does not depend on machine load.
#include <geometry_msgs/Twist.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <nodelet/NodeletUnload.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <diagnostic_msgs/DiagnosticArray.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/String.h>
#include <std_srvs/SetBool.h>

#include <cmath>

namespace
{
struct Harness
{
  ros::NodeHandle nh;
  ros::Publisher clock_pub, cmd_pub, state_pub;
  ros::Subscriber wheels_sub, odom_sub, diag_sub;
  int diag_level{ -1 };
  std::string diag_message;
  std::string robot{ "leader" };
  double wheel_radius{ 0.085 };
  double wheel_separation{ 0.42 };
  double x{ 0.0 }, y{ 0.0 }, yaw{ 0.0 };  // true pose of base_link from the rolled wheels
  double step{ 0.01 };
  double t{ 1.0 };
  double wheel_pos[2]{ 0.0, 0.0 };
  double wheel_cmd[2]{ 0.0, 0.0 };
  ros::Time last_cmd_stamp;
  nav_msgs::Odometry odom;
  int odom_count{ 0 };
  int stalls{ 0 };

  Harness()
  {
    ros::NodeHandle pnh("~");
    pnh.param<std::string>("robot", robot, robot);
    nh.param("/trolley/assembly/robot/wheel_radius", wheel_radius, wheel_radius);
    nh.param("/trolley/assembly/robot/wheel_separation", wheel_separation, wheel_separation);
    clock_pub = nh.advertise<rosgraph_msgs::Clock>("/clock", 10);
    cmd_pub = nh.advertise<geometry_msgs::Twist>("/" + robot + "/cmd_vel", 10);
    state_pub = nh.advertise<sensor_msgs::JointState>("/" + robot + "/wheels/state", 10);
    wheels_sub = nh.subscribe("/" + robot + "/wheels/command", 50, &Harness::onWheels, this,
                              ros::TransportHints().tcpNoDelay());
    odom_sub = nh.subscribe("/" + robot + "/odom", 50, &Harness::onOdom, this, ros::TransportHints().tcpNoDelay());
    diag_sub = nh.subscribe("/diagnostics", 20, &Harness::onDiagnostics, this);
  }

  void onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& m)
  {
    for (const auto& st : m->status)
      if (st.name.find(robot + " base driver") != std::string::npos)
      {
        diag_level = st.level;
        diag_message = st.message;
      }
  }

  void onWheels(const sensor_msgs::JointState::ConstPtr& m)
  {
    for (std::size_t i = 0; i < m->name.size() && i < m->velocity.size(); ++i)
    {
      if (m->name[i] == robot + "/left_wheel_joint")
        wheel_cmd[0] = m->velocity[i];
      if (m->name[i] == robot + "/right_wheel_joint")
        wheel_cmd[1] = m->velocity[i];
    }
    last_cmd_stamp = m->header.stamp;
  }

  void onOdom(const nav_msgs::Odometry::ConstPtr& m)
  {
    odom = *m;
    ++odom_count;
  }

  /// Spins until `done` or a wall-clock bound (a safety net only; normal steps take ~1 ms).
  template <class F>
  bool spinUntil(F done, double wall_limit)
  {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(wall_limit);
    while (ros::ok() && !done())
    {
      if (ros::WallTime::now() > end)
        return false;
      ros::getGlobalCallbackQueue()->callAvailable(ros::WallDuration(0.001));
    }
    return true;
  }

  double distance() const { return wheel_radius * 0.5 * (wheel_pos[0] + wheel_pos[1]); }

  /// One clock step; sends cmd_vel (linear `v`) on 50 ms boundaries when `send_cmd`.
  void advance(double v, bool send_cmd)
  {
    for (int w = 0; w < 2; ++w)
      wheel_pos[w] += wheel_cmd[w] * step;
    const double ds = 0.5 * wheel_radius * (wheel_cmd[0] + wheel_cmd[1]) * step;
    const double dth = wheel_radius * (wheel_cmd[1] - wheel_cmd[0]) / wheel_separation * step;
    x += ds * std::cos(yaw + 0.5 * dth);
    y += ds * std::sin(yaw + 0.5 * dth);
    yaw += dth;
    t += step;
    rosgraph_msgs::Clock c;
    c.clock = ros::Time(t);
    clock_pub.publish(c);
    sensor_msgs::JointState js;
    js.header.stamp = ros::Time(t);
    js.name = { robot + "/left_wheel_joint", robot + "/right_wheel_joint" };
    js.position = { wheel_pos[0], wheel_pos[1] };
    js.velocity = { wheel_cmd[0], wheel_cmd[1] };
    state_pub.publish(js);
    const long k = std::lround(t / step);
    if (send_cmd && k % 5 == 0)
    {
      geometry_msgs::Twist tw;
      tw.linear.x = v;
      cmd_pub.publish(tw);
    }
    const ros::Time want(t - 0.5 * step);
    if (!spinUntil([&] { return last_cmd_stamp >= want; }, 0.2))
      ++stalls;
  }
};
}  // namespace

TEST(DriverEmulatorUdp, OdometryWithinOnePercentOver10mAndWatchdogStops)
{
  Harness h;
  ros::NodeHandle pnh("~");
  double speed = 0.5, target = 10.0, tolerance = 0.01;
  pnh.param("speed", speed, speed);
  pnh.param("distance", target, target);
  pnh.param("tolerance", tolerance, tolerance);
  // the driver's watchdog and its ramp (config/base_driver.yaml, loaded into the driver's namespace)
  double cmd_timeout = 0.0, max_decel = 0.0;
  ros::NodeHandle nh;
  ASSERT_TRUE(nh.getParam("/" + h.robot + "_base_driver/cmd_timeout", cmd_timeout)) << "no driver cmd_timeout";
  ASSERT_TRUE(nh.getParam("/" + h.robot + "_base_driver/linear/max_deceleration", max_decel)) << "no max_deceleration";
  ASSERT_GT(cmd_timeout, 0.06) << "the test commands every 0.05 s";
  ASSERT_GT(max_decel, 0.0);

  // wait for the graph (wall-bounded)
  ASSERT_TRUE(h.spinUntil(
      [&] {
        return h.clock_pub.getNumSubscribers() >= 1 && h.cmd_pub.getNumSubscribers() >= 1 &&
               h.state_pub.getNumSubscribers() >= 1 && h.wheels_sub.getNumPublishers() >= 1 &&
               h.odom_sub.getNumPublishers() >= 1;
      },
      30.0))
      << "driver/emulator nodelets did not come up";

  // 1. start-up: configuration over UDP with no command
  for (int i = 0; i < 150; ++i)
    h.advance(0.0, false);
  EXPECT_EQ(h.wheel_cmd[0], 0.0);

  // 2. drive straight until the wheels rolled the target distance
  const double t_start = h.t;
  while (h.distance() < target && h.t - t_start < 4.0 * target / speed)
    h.advance(speed, true);
  ASSERT_GE(h.distance(), target) << "robot did not move: check the driver's diagnostics";
  EXPECT_NEAR(h.wheel_cmd[0] * h.wheel_radius, speed, 0.01 * speed);
  EXPECT_NEAR(h.wheel_cmd[1] * h.wheel_radius, speed, 0.01 * speed);
  const double t_last_cmd = std::floor(h.t / 0.05 + 1e-6) * 0.05;

  // 3. cmd_vel stops: unchanged within the timeout, zero after timeout + ramp (+ one cycle and latency)
  double t_zero = -1.0;
  while (h.t - t_last_cmd < 2.0)
  {
    h.advance(0.0, false);
    const double since = h.t - t_last_cmd;
    if (since < cmd_timeout - 0.05)
    {
      EXPECT_NEAR(h.wheel_cmd[0] * h.wheel_radius, speed, 0.01 * speed) << "slowed before the watchdog timeout";
    }
    if (t_zero < 0.0 && h.wheel_cmd[0] == 0.0 && h.wheel_cmd[1] == 0.0)
      t_zero = h.t;
    if (t_zero > 0.0)
    {
      EXPECT_EQ(h.wheel_cmd[0], 0.0) << "wheels must stay stopped";
    }
  }
  ASSERT_GT(t_zero, 0.0) << "watchdog did not stop the wheels";
  EXPECT_GE(t_zero - t_last_cmd, cmd_timeout);
  EXPECT_LE(t_zero - t_last_cmd, cmd_timeout + 0.02 + speed / max_decel + 0.15);

  // 4. odometry against the distance the wheels rolled
  ASSERT_GT(h.odom_count, 100);
  EXPECT_EQ(h.odom.header.frame_id, h.robot + "/odom");
  EXPECT_EQ(h.odom.child_frame_id, h.robot + "/base_link");
  const double err = std::fabs(h.odom.pose.pose.position.x - h.distance());
  EXPECT_LT(err, tolerance * h.distance()) << "odom x " << h.odom.pose.pose.position.x << " vs wheels " << h.distance();
  const double pose_err = std::hypot(h.odom.pose.pose.position.x - h.x, h.odom.pose.pose.position.y - h.y);
  EXPECT_LT(pose_err, tolerance * h.distance())
      << "odom (" << h.odom.pose.pose.position.x << ", " << h.odom.pose.pose.position.y << ") vs true (" << h.x << ", "
      << h.y << ")";
  EXPECT_NEAR(h.odom.pose.pose.position.y, 0.0, 0.01) << "straight command: small lateral drift only";
  EXPECT_LT(h.stalls, 100) << "lock-step waits timed out " << h.stalls << " times";
  EXPECT_EQ(h.diag_level, diagnostic_msgs::DiagnosticStatus::OK) << h.diag_message;

  // 5. malformed commands are ignored (wheels stay stopped)
  for (int i = 0; i < 50; ++i)
    h.advance(std::nan(""), true);
  EXPECT_EQ(h.wheel_cmd[0], 0.0) << "NaN cmd_vel must be rejected";

  // 6. e-stop service: commands ignored while engaged; moves again after release + fresh command
  std_srvs::SetBool srv;
  srv.request.data = true;
  ASSERT_TRUE(ros::service::call("/" + h.robot + "/e_stop", srv));
  EXPECT_TRUE(srv.response.success);
  for (int i = 0; i < 150; ++i)
    h.advance(speed, true);
  EXPECT_EQ(h.wheel_cmd[0], 0.0) << "moved while the e-stop was engaged";
  EXPECT_EQ(h.diag_level, diagnostic_msgs::DiagnosticStatus::WARN) << h.diag_message;
  srv.request.data = false;
  ASSERT_TRUE(ros::service::call("/" + h.robot + "/e_stop", srv));
  for (int i = 0; i < 100; ++i)
    h.advance(speed, true);
  EXPECT_NEAR(h.wheel_cmd[0] * h.wheel_radius, speed, 0.01 * speed) << "no clean re-enable after the e-stop";

  // 6b. fault injection through the emulator's ~inject_fault topic (sim time): a malformed request
  // changes nothing; an over-current EMCY stops both wheels with an ERROR naming it, then the
  // driver resets the fault and drives on
  std::string emulator = "/" + h.robot + "_drive_emulator";
  pnh.param("emulator_nodelet", emulator, emulator);
  ros::Publisher inject = h.nh.advertise<std_msgs::String>(emulator + "/inject_fault", 5);
  ASSERT_TRUE(h.spinUntil([&] { return inject.getNumSubscribers() >= 1; }, 10.0))
      << "no " << emulator << "/inject_fault";
  std_msgs::String req;
  req.data = "emcy code=zz";
  inject.publish(req);
  for (int i = 0; i < 50; ++i)
    h.advance(speed, true);
  EXPECT_NEAR(h.wheel_cmd[0] * h.wheel_radius, speed, 0.01 * speed) << "a malformed request must be rejected";
  req.data = "emcy code=0x2310";
  inject.publish(req);
  double t_fault = -1.0;
  std::string fault_diag;
  for (int i = 0; i < 150; ++i)  // 1.5 s: diagnostics come at 1 Hz
  {
    h.advance(speed, true);
    if (t_fault < 0.0 && h.wheel_cmd[0] == 0.0 && h.wheel_cmd[1] == 0.0)
      t_fault = h.t;
    if (h.diag_level == diagnostic_msgs::DiagnosticStatus::ERROR && h.diag_message.find("0x2310") != std::string::npos)
      fault_diag = h.diag_message;
  }
  EXPECT_GT(t_fault, 0.0) << "the EMCY fault did not stop the wheels";
  EXPECT_FALSE(fault_diag.empty()) << "no ERROR naming 0x2310 in /diagnostics (last: " << h.diag_message << ")";
  for (int i = 0; i < 200; ++i)
    h.advance(speed, true);
  EXPECT_NEAR(h.wheel_cmd[0] * h.wheel_radius, speed, 0.01 * speed) << "no recovery after the fault reset";

  // 7. the driver dies mid-motion (unloaded from its manager: no goodbye frame, its socket closes):
  // the drives miss its heartbeat and RPDOs and quick-stop by themselves within 0.5 s (issue 17)
  std::string manager = "/base_test_manager", driver = "/" + h.robot + "_base_driver";
  pnh.param("manager", manager, manager);
  pnh.param("driver_nodelet", driver, driver);
  ASSERT_GT(h.wheel_cmd[0] * h.wheel_radius, 0.4 * speed) << "moving before the kill";
  nodelet::NodeletUnload unload;
  unload.request.name = driver;
  ASSERT_TRUE(ros::service::call(manager + "/unload_nodelet", unload)) << "cannot unload " << driver;
  const double t_kill = h.t;
  double t_stop = -1.0;
  while (h.t - t_kill < 2.0)
  {
    h.advance(speed, true);  // commands keep coming: nobody listens any more
    if (t_stop < 0.0 && h.wheel_cmd[0] == 0.0 && h.wheel_cmd[1] == 0.0)
      t_stop = h.t;
    if (t_stop > 0.0)
    {
      EXPECT_EQ(h.wheel_cmd[0], 0.0) << "wheels must stay stopped without a driver";
    }
  }
  ASSERT_GT(t_stop, 0.0) << "the wheels kept driving after the driver died";
  EXPECT_LE(t_stop - t_kill, 0.5) << "stopped " << t_stop - t_kill << " s after the driver died";
  RecordProperty("stop_after_driver_unloaded_s", std::to_string(t_stop - t_kill));

  RecordProperty("odom_distance_error_m", std::to_string(err));
  RecordProperty("odom_pose_error_m", std::to_string(pose_err));
  RecordProperty("lateral_drift_m", std::to_string(h.y));
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "odom_accuracy_test");
  return RUN_ALL_TESTS();
}
