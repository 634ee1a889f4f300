// Integration check of trolley_sim/SimNodelet on sim time (direct or driver mode, ~mode).
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <geometry_msgs/Twist.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/point_cloud2_iterator.h>
#include <tf2/utils.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <trolley_msgs/AssemblyState.h>
#include <trolley_msgs/ObstacleArray.h>
#include <trolley_msgs/SimEvent.h>

#include <cmath>
#include <functional>
#include <mutex>

namespace
{
constexpr double kDriveTime = 4.0;     // [s] sim time
constexpr double kSpeed = 0.3;         // [m/s]
constexpr double kDistanceTol = 0.15;  // [m]: ramp, lag and slip
constexpr double kPoseTol = 0.15;      // [m]: localization noise and latency

struct Inbox
{
  std::mutex m;
  trolley_msgs::AssemblyState truth;
  int truth_count{ 0 };
  nav_msgs::Odometry odom;
  int odom_count{ 0 };
  geometry_msgs::PoseWithCovarianceStamped loc;
  int loc_count{ 0 };
  sensor_msgs::PointCloud2 cloud;
  int cloud_count{ 0 };
  trolley_msgs::ObstacleArray people;
  int people_count{ 0 };
  sensor_msgs::JointState wheels;
  int wheels_count{ 0 };
  int detached{ 0 };
  geometry_msgs::PoseStamped goal;
  int goal_count{ 0 };
};

bool waitFor(const std::function<bool()>& cond, double sim_seconds)
{
  const ros::Time end = ros::Time::now() + ros::Duration(sim_seconds);
  while (ros::ok() && ros::Time::now() < end)
  {
    if (cond())
      return true;
    ros::Duration(0.02).sleep();
  }
  return cond();
}
}  // namespace

TEST(SimNodelet, RunsTheScenarioOnSimTime)
{
  ros::NodeHandle nh, pnh("~");
  std::string mode;
  int expect_people = 0;
  pnh.param<std::string>("mode", mode, "direct");
  pnh.param("expect_people", expect_people, 0);
  double expect_l = 0.0, expect_goal_x = -1.0;
  pnh.param("expect_l", expect_l, 0.0);
  pnh.param("expect_goal_x", expect_goal_x, -1.0);  // < 0: no goal expected
  const bool direct = mode == "direct";
  Inbox in;
  auto keep = [&in](auto& slot, int& count) {
    return [&in, &slot, &count](const auto& msg) {
      std::lock_guard<std::mutex> l(in.m);
      slot = *msg;
      ++count;
    };
  };
  ros::Subscriber s1 = nh.subscribe<trolley_msgs::AssemblyState>("/sim/ground_truth", 10,
                                                                 keep(in.truth, in.truth_count));
  ros::Subscriber s2 = nh.subscribe<nav_msgs::Odometry>("/leader/odom", 10, keep(in.odom, in.odom_count));
  ros::Subscriber s3 = nh.subscribe<geometry_msgs::PoseWithCovarianceStamped>("/leader/localization/pose", 10,
                                                                              keep(in.loc, in.loc_count));
  ros::Subscriber s4 = nh.subscribe<sensor_msgs::PointCloud2>("/follower/lidar/points", 2,
                                                              keep(in.cloud, in.cloud_count));
  ros::Subscriber s5 = nh.subscribe<trolley_msgs::ObstacleArray>("/sim/pedestrians", 10,
                                                                 keep(in.people, in.people_count));
  ros::Subscriber s6 = nh.subscribe<sensor_msgs::JointState>("/leader/wheels/state", 10,
                                                             keep(in.wheels, in.wheels_count));
  ros::Subscriber s7 = nh.subscribe<trolley_msgs::SimEvent>(
      "/sim/events", 100, [&in](const trolley_msgs::SimEventConstPtr& e) {
        std::lock_guard<std::mutex> l(in.m);
        in.detached += e->type == trolley_msgs::SimEvent::DETACHED;
      });
  ros::Subscriber s8 = nh.subscribe<geometry_msgs::PoseStamped>("/trolley/goal", 1, keep(in.goal, in.goal_count));
  ros::Publisher cmd[2], wheels[2];
  const char* names[2] = { "leader", "follower" };
  for (int i = 0; i < 2; ++i)
  {
    cmd[i] = nh.advertise<geometry_msgs::Twist>(std::string("/") + names[i] + "/cmd_vel", 5);
    wheels[i] = nh.advertise<sensor_msgs::JointState>(std::string("/") + names[i] + "/wheels/command", 5);
  }
  tf2_ros::Buffer tf_buffer;
  tf2_ros::TransformListener listener(tf_buffer);
  ros::AsyncSpinner spinner(2);
  spinner.start();

  ASSERT_TRUE(ros::Time::waitForValid(ros::WallDuration(30.0))) << "no /clock";
  ASSERT_TRUE(waitFor(
      [&] {
        std::lock_guard<std::mutex> l(in.m);
        return in.truth_count > 0;
      },
      5.0))
      << "no /sim/ground_truth";
  // Wait until every stream is connected (the machine may be loaded; this is sim time).
  ASSERT_TRUE(waitFor(
      [&] {
        std::lock_guard<std::mutex> l(in.m);
        return in.cloud_count > 0 && in.loc_count > 0 && in.people_count > 0 &&
               (direct ? in.odom_count > 0 : in.wheels_count > 0);
      },
      60.0))
      << "missing streams: clouds " << in.cloud_count << ", localization " << in.loc_count << ", people "
      << in.people_count << ", odom " << in.odom_count << ", wheels " << in.wheels_count;
  trolley_msgs::AssemblyState start;
  {
    std::lock_guard<std::mutex> l(in.m);
    start = in.truth;
  }
  EXPECT_TRUE(start.valid);
  const double wheel_speed = kSpeed / 0.085;  // config/assembly.yaml wheel radius
  const ros::Time t0 = ros::Time::now();
  while (ros::ok() && ros::Time::now() - t0 < ros::Duration(kDriveTime))
  {
    for (int i = 0; i < 2; ++i)
    {
      if (direct)
      {
        geometry_msgs::Twist t;
        t.linear.x = kSpeed;
        cmd[i].publish(t);
      }
      else
      {
        sensor_msgs::JointState j;
        j.name = { std::string(names[i]) + "/left_wheel_joint", std::string(names[i]) + "/right_wheel_joint" };
        j.velocity = { wheel_speed, wheel_speed };
        wheels[i].publish(j);
      }
    }
    ros::Duration(0.05).sleep();
  }
  const double elapsed = (ros::Time::now() - t0).toSec();
  trolley_msgs::AssemblyState end;
  {
    std::lock_guard<std::mutex> l(in.m);
    end = in.truth;  // at most one ground-truth period old
  }
  std::lock_guard<std::mutex> l(in.m);
  const double moved = std::hypot(end.reference.x - start.reference.x, end.reference.y - start.reference.y);
  EXPECT_NEAR(moved, kSpeed * elapsed, kDistanceTol + 0.05 * kSpeed * elapsed);
  EXPECT_NEAR(end.e_p, 0.0, 0.05);
  EXPECT_EQ(in.detached, 0);
  EXPECT_NEAR(end.l, expect_l, 1e-6);

  // Localization: map frame, near the truth.
  ASSERT_GT(in.loc_count, 10);
  EXPECT_EQ(in.loc.header.frame_id, "map");
  EXPECT_NEAR(in.loc.pose.pose.position.x, end.leader.x, kPoseTol);
  EXPECT_NEAR(in.loc.pose.pose.position.y, end.leader.y, kPoseTol);

  // LiDAR: the follower sees the leader's marker with high intensity.
  ASSERT_GT(in.cloud_count, 5);
  EXPECT_EQ(in.cloud.header.frame_id, "follower/lidar");
  int bright = 0, n = 0;
  for (sensor_msgs::PointCloud2ConstIterator<float> it(in.cloud, "intensity"); it != it.end(); ++it, ++n)
    bright += *it > 1000.0f;
  EXPECT_GT(n, 1000);
  EXPECT_GE(bright, 3);
  sensor_msgs::PointCloud2ConstIterator<uint16_t> ring(in.cloud, "ring");
  (void)ring;

  // The scenario goal, when the simulator was asked to send it.
  if (expect_goal_x >= 0.0)
  {
    ASSERT_EQ(in.goal_count, 1);
    EXPECT_EQ(in.goal.header.frame_id, "map");
    EXPECT_NEAR(in.goal.pose.position.x, expect_goal_x, 1e-9);
  }
  else
  {
    EXPECT_EQ(in.goal_count, 0);
  }

  // People: those in the scene (one-way walkers enter at their start time and leave at the end).
  ASSERT_GT(in.people_count, 0);
  EXPECT_LE(static_cast<int>(in.people.obstacles.size()), expect_people);
  for (const auto& o : in.people.obstacles)
  {
    EXPECT_EQ(o.classification, trolley_msgs::Obstacle::CLASS_PERSON);
    EXPECT_TRUE(std::isfinite(o.position.x) && std::isfinite(o.position.y));
    EXPECT_GT(o.position.x, -1.0) << "a person outside the map was published";
  }

  if (direct)
  {
    // Odometry and tf map -> odom -> base_link.
    ASSERT_GT(in.odom_count, 50);
    EXPECT_EQ(in.odom.header.frame_id, "leader/odom");
    EXPECT_EQ(in.odom.child_frame_id, "leader/base_link");
    EXPECT_NEAR(in.odom.pose.pose.position.x, moved, kDistanceTol);
    EXPECT_GT(in.wheels_count, 0);  // wheels/state for the URDF's wheel joints
    geometry_msgs::TransformStamped tf;
    ASSERT_NO_THROW(tf = tf_buffer.lookupTransform("map", "leader/base_link", ros::Time(0)));
    EXPECT_NEAR(tf.transform.translation.x, end.leader.x, kPoseTol);
    EXPECT_NEAR(tf.transform.translation.y, end.leader.y, kPoseTol);
  }
  else
  {
    ASSERT_GT(in.wheels_count, 50);
    ASSERT_EQ(in.wheels.position.size(), 2u);
    EXPECT_EQ(in.wheels.name[0], "leader/left_wheel_joint");
    EXPECT_NEAR(in.wheels.velocity[0], wheel_speed, 0.05 * wheel_speed);
    // From rest through the 0.1 s lag: about wheel_speed * (elapsed - 0.1).
    EXPECT_GT(in.wheels.position[1], wheel_speed * (elapsed - 0.3));
    EXPECT_LT(in.wheels.position[1], wheel_speed * (elapsed + 0.2));
  }
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "sim_direct_check");
  return RUN_ALL_TESTS();
}
