// rostest: the NMPC nodelet in closed loop with a unicycle plant on sim time.
#include <geometry_msgs/Twist.h>
#include <gtest/gtest.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <trolley_msgs/AssemblyState.h>
#include <trolley_msgs/NmpcStatus.h>
#include <trolley_msgs/ObstacleArray.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "trolley_nmpc/closed_loop.h"

using trolley_nmpc::Input;
using trolley_nmpc::State;

namespace
{
constexpr double kTick = 0.01;         // sim-time step of the plant [s]
constexpr double kVMaxLeader = 0.6;    // config/nmpc.yaml [m/s]
constexpr double kVMaxFollower = 0.7;  // [m/s]
constexpr double kAMax = 0.8;          // [m/s^2]
constexpr double kRate = 30.0;         // [Hz]
constexpr double kBoundTolerance = 1e-6;
constexpr double kMaxTrackingError = 0.05;  // [m]
constexpr double kWallWait = 2.0;           // wall-clock timeout waiting for one cycle's output [s]
constexpr double kPersonSide = 2.5;         // the test person's offset to the left of the midpoint [m]
constexpr double kPeopleTimeout = 0.5;      // config/nmpc.yaml people_timeout [s]

class Harness
{
public:
  Harness()
  {
    clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10);
    state_pub_ = nh_.advertise<trolley_msgs::AssemblyState>("/trolley/state", 10);
    obstacles_pub_ = nh_.advertise<trolley_msgs::ObstacleArray>("/trolley/obstacles", 10);
    leader_sub_ = nh_.subscribe("/leader/cmd_vel", 10, &Harness::leader, this);
    follower_sub_ = nh_.subscribe("/follower/cmd_vel", 10, &Harness::follower, this);
    status_sub_ = nh_.subscribe("/trolley/nmpc/status", 10, &Harness::status, this);
    path_sub_ = nh_.subscribe("/trolley/global_path", 1, &Harness::path, this);
  }

  /// Waits (wall clock, bounded) until the nodelet is connected and the path has arrived.
  bool waitReady()
  {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(20.0);
    while (ros::WallTime::now() < end)
    {
      publishClock();
      ros::spinOnce();
      if (path_received_ && state_pub_.getNumSubscribers() > 0 && leader_sub_.getNumPublishers() > 0 &&
          status_sub_.getNumPublishers() > 0)
        return true;
      ros::WallDuration(0.01).sleep();
    }
    return false;
  }

  /// Advances sim time by one tick; publishes the state (when `publish_state`) and, whenever a
  /// controller period elapses, waits for that cycle's status so the loop runs in lock step.
  void tick(bool publish_state)
  {
    x_ = trolley_nmpc::integrateUnicycles(x_, cmd_, kTick);
    t_ += kTick;
    publishClock();
    if (publish_state)
      publishState();
    const long period = static_cast<long>(std::floor(t_ * kRate + 1e-9));
    if (period != last_period_)
    {
      last_period_ = period;
      const int before = statuses_;
      const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(kWallWait);
      while (statuses_ == before && ros::WallTime::now() < end)
      {
        ros::spinOnce();
        ros::WallDuration(0.0005).sleep();
      }
      // Let the twists of that cycle arrive as well.
      for (int i = 0; i < 5; ++i)
      {
        ros::spinOnce();
        ros::WallDuration(0.0005).sleep();
      }
      cycle_commands_.push_back(cmd_);
      cycle_stopping_.push_back(last_status_.stopping);
    }
    else
      ros::spinOnce();
  }

  void publishClock()
  {
    rosgraph_msgs::Clock c;
    c.clock = ros::Time(1.0 + t_);
    clock_pub_.publish(c);
  }

  void publishState()
  {
    trolley_msgs::AssemblyState s;
    s.header.stamp = ros::Time(1.0 + t_);
    s.header.frame_id = "map";
    s.leader.x = x_[0];
    s.leader.y = x_[1];
    s.leader.theta = x_[2];
    s.follower.x = x_[3];
    s.follower.y = x_[4];
    s.follower.theta = x_[5];
    s.reference.x = 0.5 * (x_[0] + x_[3]);
    s.reference.y = 0.5 * (x_[1] + x_[4]);
    s.reference.theta = std::atan2(x_[1] - x_[4], x_[0] - x_[3]);
    s.v_leader = cmd_[0];
    s.omega_leader = cmd_[1];
    s.v_follower = cmd_[2];
    s.omega_follower = cmd_[3];
    s.l = 1.5929;
    s.r = std::hypot(x_[0] - x_[3], x_[1] - x_[4]);
    s.e_p = s.r - s.l;
    s.valid = valid_;
    s.status = valid_ ? "" : "follower odom stale 0.62 s";
    state_pub_.publish(s);
  }

  /// One track of each kind beside the assembly: a person 2.5 m to the left of the midpoint (counted),
  /// a static object and a still unknown one (not people), a person with a NaN position (dropped).
  void publishObstacles()
  {
    trolley_msgs::ObstacleArray a;
    a.header.stamp = ros::Time(1.0 + t_);
    a.header.frame_id = "map";
    const double mx = 0.5 * (x_[0] + x_[3]), my = 0.5 * (x_[1] + x_[4]);
    const double th = std::atan2(x_[1] - x_[4], x_[0] - x_[3]);
    auto track = [&](uint32_t id, uint8_t cls, double side) {
      trolley_msgs::Obstacle o;
      o.id = id;
      o.classification = cls;
      o.position.x = mx - side * std::sin(th);
      o.position.y = my + side * std::cos(th);
      o.radius = 0.25;
      o.confidence = 1.0;
      return o;
    };
    a.obstacles.push_back(track(1, trolley_msgs::Obstacle::CLASS_PERSON, kPersonSide));
    a.obstacles.push_back(track(2, trolley_msgs::Obstacle::CLASS_STATIC, -2.0));
    a.obstacles.push_back(track(3, trolley_msgs::Obstacle::CLASS_UNKNOWN, -3.0));
    trolley_msgs::Obstacle bad = track(4, trolley_msgs::Obstacle::CLASS_PERSON, 3.0);
    bad.position.x = std::numeric_limits<double>::quiet_NaN();
    a.obstacles.push_back(bad);
    obstacles_pub_.publish(a);
  }

  void leader(const geometry_msgs::Twist::ConstPtr& m)
  {
    checkCommand(m->linear.x, cmd_[0], kVMaxLeader);
    cmd_[0] = m->linear.x;
    cmd_[1] = m->angular.z;
    ++commands_;
  }
  void follower(const geometry_msgs::Twist::ConstPtr& m)
  {
    checkCommand(m->linear.x, cmd_[2], kVMaxFollower);
    cmd_[2] = m->linear.x;
    cmd_[3] = m->angular.z;
  }
  void checkCommand(double v, double previous, double vmax)
  {
    if (!std::isfinite(v) || std::abs(v) > vmax + kBoundTolerance ||
        (expect_smooth_ && std::abs(v - previous) > kAMax / kRate + kBoundTolerance))
      ++violations_;
  }
  void status(const trolley_msgs::NmpcStatus::ConstPtr& m)
  {
    ++statuses_;
    last_status_ = *m;
    if (m->fallback)
      ++fallbacks_;
  }
  void path(const nav_msgs::Path::ConstPtr& m)
  {
    path_received_ = !m->poses.empty();
    std::vector<trolley_nmpc::Pose2> wp;
    for (const auto& p : m->poses)
      wp.push_back(
          { p.pose.position.x, p.pose.position.y, 2.0 * std::atan2(p.pose.orientation.z, p.pose.orientation.w) });
    reference_ = trolley_nmpc::ReferencePath(wp);
  }

  ros::NodeHandle nh_;
  ros::Publisher clock_pub_, state_pub_, obstacles_pub_;
  ros::Subscriber leader_sub_, follower_sub_, status_sub_, path_sub_;
  State x_{};
  Input cmd_{};
  double t_{ 0.0 };
  long last_period_{ -1 };
  int statuses_{ 0 }, commands_{ 0 }, violations_{ 0 }, fallbacks_{ 0 };
  bool expect_smooth_{ true };
  bool valid_{ true };
  std::vector<Input> cycle_commands_;  ///< the command after each controller cycle
  std::vector<bool> cycle_stopping_;   ///< that cycle's status said "stopping"
  bool path_received_{ false };
  trolley_msgs::NmpcStatus last_status_;
  trolley_nmpc::ReferencePath reference_;
};
}  // namespace

TEST(NmpcNodelet, TracksThePathAndStopsOnStaleState)
{
  Harness h;
  ASSERT_TRUE(h.waitReady()) << "nodelet or path publisher not up";
  const trolley_nmpc::Pose2 start = h.reference_.waypoints().front();
  h.x_ = trolley_nmpc::assemblyAt(start, 1.5929);

  // 1) No state yet: zero commands and a status saying why.
  for (int i = 0; i < 30; ++i)
    h.tick(false);
  EXPECT_GT(h.statuses_, 5);
  EXPECT_EQ(h.cmd_, Input{});
  EXPECT_NE(h.last_status_.message.find("state"), std::string::npos) << h.last_status_.message;

  // 2) Valid state on sim time: 6 s of tracking, commands within bounds, progress along the path.
  double max_error = 0.0;
  for (int i = 0; i < 600; ++i)
  {
    h.tick(true);
    max_error = std::max(max_error, h.reference_.distance(0.5 * (h.x_[0] + h.x_[3]), 0.5 * (h.x_[1] + h.x_[4])));
  }
  EXPECT_EQ(h.violations_, 0);
  EXPECT_EQ(h.fallbacks_, 0);
  const double progress = h.reference_.project(0.5 * (h.x_[0] + h.x_[3]), 0.5 * (h.x_[1] + h.x_[4]));
  EXPECT_GT(progress, 2.5) << "reference point only reached s = " << progress;
  EXPECT_LT(max_error, kMaxTrackingError);
  EXPECT_LT(std::abs(h.last_status_.e_p), 0.01);
  EXPECT_GT(std::abs(h.cmd_[0]), 0.2);

  // 3) The estimator marks the state invalid mid-motion: a coordinated stop, every cycle's command
  //    the one before the stop times one common factor (the follower never pushes into a stopped
  //    leader), within the acceleration bounds, at rest within v / a_max.
  Input base = h.cmd_;
  h.valid_ = false;
  h.cycle_commands_.clear();
  h.cycle_stopping_.clear();
  for (int i = 0; i < 150 && !(h.cycle_commands_.size() > 1 && h.cmd_ == Input{}); ++i)
    h.tick(true);
  EXPECT_EQ(h.cmd_, Input{});
  EXPECT_EQ(h.violations_, 0);
  EXPECT_NE(h.last_status_.message.find("state invalid"), std::string::npos) << h.last_status_.message;
  // The stop starts with the first cycle that saw the invalid state (one may still have had the last valid one).
  std::size_t first = 0;
  while (first < h.cycle_stopping_.size() && !h.cycle_stopping_[first])
    base = h.cycle_commands_[first++];
  ASSERT_LE(first, 2u);
  ASSERT_GT(std::abs(base[0]), 0.2);
  EXPECT_LE((h.cycle_commands_.size() - first) / kRate, std::abs(base[0]) / kAMax + 2.0 / kRate);
  for (std::size_t k = first; k < h.cycle_commands_.size(); ++k)
  {
    const Input& u = h.cycle_commands_[k];
    const double f = u[0] / base[0];
    EXPECT_NEAR(u[1], f * base[1], 1e-6) << "cycle " << k;
    EXPECT_NEAR(u[2], f * base[2], 1e-6) << "cycle " << k;
    EXPECT_NEAR(u[3], f * base[3], 1e-6) << "cycle " << k;
  }

  // 4) Valid again: the controller ramps up from rest (within the bounds) and tracks on.
  h.valid_ = true;
  for (int i = 0; i < 200; ++i)
    h.tick(true);
  EXPECT_EQ(h.violations_, 0);
  EXPECT_GT(std::abs(h.cmd_[0]), 0.2);

  // 4b) People from /trolley/obstacles: only the valid person track counts (not the static, the still
  //     unknown or the NaN one), and the status reports its clearance: 2.5 m minus the leader/follower
  //     disc (0.39 m) or a stack disc, minus its radius. Once the tracks stop, they are stale after
  //     people_timeout and no longer used.
  unsigned max_people_seen = 0;
  double clearance = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 100; ++i)
  {
    h.publishObstacles();
    h.tick(true);
    if (i > 20)
    {
      max_people_seen = std::max(max_people_seen, h.last_status_.people);
      clearance = std::min(clearance, h.last_status_.min_person_clearance);
    }
  }
  EXPECT_EQ(h.last_status_.people, 1u) << h.last_status_.message;
  EXPECT_EQ(max_people_seen, 1u);
  EXPECT_GT(clearance, kPersonSide - 0.39 - 0.25 - 0.1);
  EXPECT_LT(clearance, kPersonSide - 0.25);
  EXPECT_EQ(h.violations_, 0);
  for (int i = 0; i < static_cast<int>((kPeopleTimeout + 0.2) / kTick); ++i)
    h.tick(true);
  EXPECT_EQ(h.last_status_.people, 0u);
  EXPECT_GT(std::abs(h.cmd_[0]), 0.2) << "stale people must not stop the NMPC (the behavior selector does)";

  // 5) The state stops: stale once it is older than state_timeout (0.2 s), then the same coordinated
  //    stop down to zero.
  bool stale_seen = false;
  for (int i = 0; i < 20000 && !(stale_seen && h.cmd_ == Input{}); ++i)
  {
    h.tick(false);
    stale_seen = stale_seen || h.last_status_.message.find("stale") != std::string::npos;
  }
  EXPECT_TRUE(stale_seen) << h.last_status_.message;
  EXPECT_EQ(h.cmd_, Input{});
  EXPECT_EQ(h.violations_, 0);
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "nmpc_nodelet_test");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
