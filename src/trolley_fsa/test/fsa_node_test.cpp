// rostest of the FSA nodelet on sim time: this node publishes /clock, /trolley/state,
// /trolley/obstacles and /trolley/transport/status and checks /trolley/behavior and the markers.
#include <actionlib_msgs/GoalStatusArray.h>
#include <dynamic_reconfigure/Reconfigure.h>
#include <gtest/gtest.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <trolley_msgs/AssemblyState.h>
#include <trolley_msgs/Behavior.h>
#include <trolley_msgs/ObstacleArray.h>
#include <visualization_msgs/MarkerArray.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>

namespace
{
constexpr double kStep = 0.02;  // sim-time step of the test clock [s]

class FsaNodeTest : public ::testing::Test
{
protected:
  void SetUp() override
  {
    clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10);
    state_pub_ = nh_.advertise<trolley_msgs::AssemblyState>("/trolley/state", 10);
    obstacles_pub_ = nh_.advertise<trolley_msgs::ObstacleArray>("/trolley/obstacles", 10);
    status_pub_ = nh_.advertise<actionlib_msgs::GoalStatusArray>("/trolley/transport/status", 10);
    leader_plan_pub_ = nh_.advertise<nav_msgs::Path>("/trolley/nmpc/leader_plan", 10);
    follower_plan_pub_ = nh_.advertise<nav_msgs::Path>("/trolley/nmpc/follower_plan", 10);
    behavior_sub_ = nh_.subscribe("/trolley/behavior", 50, &FsaNodeTest::behaviorCb, this);
    marker_sub_ = nh_.subscribe("/trolley/fsa/roi_markers", 5, &FsaNodeTest::markerCb, this);
    // Wait (wall time, bounded) for the nodelet to connect to every topic.
    const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(20.0);
    while (ros::ok() && ros::WallTime::now() < deadline &&
           (behavior_sub_.getNumPublishers() == 0 || state_pub_.getNumSubscribers() == 0 ||
            obstacles_pub_.getNumSubscribers() == 0 || status_pub_.getNumSubscribers() == 0 ||
            leader_plan_pub_.getNumSubscribers() == 0 || follower_plan_pub_.getNumSubscribers() == 0 ||
            clock_pub_.getNumSubscribers() == 0))
    {
      ros::WallDuration(0.01).sleep();
      ros::spinOnce();
    }
    ASSERT_GT(behavior_sub_.getNumPublishers(), 0u) << "nodelet did not come up";
  }

  void behaviorCb(const trolley_msgs::Behavior::ConstPtr& msg)
  {
    last_ = *msg;
    ++count_;
  }
  void markerCb(const visualization_msgs::MarkerArray::ConstPtr& msg) { markers_ = *msg; }

  /// Advances sim time by `seconds`, publishing the inputs at 10 Hz (obstacles only if `obstacles`).
  void run(double seconds, bool obstacles = true)
  {
    const int n = static_cast<int>(seconds / kStep + 0.5);
    for (int i = 0; i < n; ++i)
    {
      t_ += kStep;
      rosgraph_msgs::Clock c;
      c.clock = ros::Time(t_);
      clock_pub_.publish(c);
      if (++tick_ % 5 == 0)
      {
        trolley_msgs::AssemblyState s;
        s.header.stamp = ros::Time(t_);
        s.header.frame_id = "map";
        s.leader.x = 0.0;
        s.follower.x = -1.6;
        s.v_leader = s.v_follower = speed_;
        s.valid = true;
        state_pub_.publish(s);
        if (plan_)
          publishPlans(s.header.stamp);
        if (obstacles)
        {
          trolley_msgs::ObstacleArray a;
          a.header.stamp = ros::Time(t_);
          a.header.frame_id = "map";
          if (person_)
          {
            trolley_msgs::Obstacle o;
            o.id = 12;
            o.classification = trolley_msgs::Obstacle::CLASS_PERSON;
            o.position.x = px_;
            o.position.y = py_;
            o.radius = radius_;
            o.velocity.x = pvx_;
            a.obstacles.push_back(o);
          }
          obstacles_pub_.publish(a);
        }
      }
      // Let messages flow. Every 0.1 s of sim time, wait (bounded) until the nodelet has published
      // a decision from the last period, so a loaded machine only slows the test down.
      ros::WallDuration(0.002).sleep();
      ros::spinOnce();
      if (tick_ % 5 == 0 && count_ > 0)
      {
        const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(2.0);
        while (ros::ok() && last_.header.stamp.toSec() < t_ - 0.1 + 1e-6 && ros::WallTime::now() < deadline)
        {
          ros::WallDuration(0.001).sleep();
          ros::spinOnce();
        }
      }
    }
  }

  /// The NMPC's plans as nav_msgs/Path (21 poses 0.1 s apart, all stamped with the state's time, as
  /// trolley_nmpc publishes them): the leader goes on along +x at speed_, the follower too while
  /// swinging 0.5 m to the left within the first second.
  void publishPlans(const ros::Time& stamp)
  {
    nav_msgs::Path lp, fp;
    lp.header.stamp = fp.header.stamp = stamp;
    lp.header.frame_id = fp.header.frame_id = "map";
    for (int k = 0; k <= 20; ++k)
    {
      geometry_msgs::PoseStamped ps;
      ps.header = lp.header;
      ps.pose.orientation.w = 1.0;
      ps.pose.position.x = speed_ * 0.1 * k;
      lp.poses.push_back(ps);
      ps.pose.position.x = -1.6 + speed_ * 0.1 * k;
      ps.pose.position.y = std::min(0.05 * k, 0.5);
      fp.poses.push_back(ps);
    }
    leader_plan_pub_.publish(lp);
    follower_plan_pub_.publish(fp);
  }

  void goal(uint8_t status, double stamp)
  {
    actionlib_msgs::GoalStatusArray a;
    a.header.stamp = ros::Time(t_);
    actionlib_msgs::GoalStatus s;
    s.goal_id.id = "goal-" + std::to_string(stamp);
    s.goal_id.stamp = ros::Time(stamp);
    s.status = status;
    a.status_list.push_back(s);
    status_pub_.publish(a);
  }

  ros::NodeHandle nh_;
  ros::Publisher clock_pub_, state_pub_, obstacles_pub_, status_pub_, leader_plan_pub_, follower_plan_pub_;
  ros::Subscriber behavior_sub_, marker_sub_;
  trolley_msgs::Behavior last_;
  visualization_msgs::MarkerArray markers_;
  int count_{ 0 };
  int tick_{ 0 };
  static inline double t_{ 10.0 };  // sim time goes on across the tests (the nodelet keeps running)
  double speed_{ 0.4 };
  bool person_{ false };
  bool plan_{ false };
  double px_{ 0.0 }, py_{ 0.0 }, pvx_{ 0.0 };
  double radius_{ 0.25 };
};

TEST_F(FsaNodeTest, YieldsToPedestrianAndEndsAtGoal)
{
  // Before the first obstacle message the FSA is in fail-safe Deceleration; once data flow and
  // the region is clear it returns to Navigation after min_dwell (1 s).
  run(2.0);
  ASSERT_GT(count_, 3) << "no /trolley/behavior on sim time";
  EXPECT_EQ(last_.mode, trolley_msgs::Behavior::NAVIGATION) << last_.reason;
  EXPECT_DOUBLE_EQ(last_.speed_scale, 1.0);

  // Publishing rate: 10 Hz of sim time.
  const int before = count_;
  run(2.0);
  EXPECT_NEAR(count_ - before, 20, 3);

  // A person beside the stack: Limited Navigation.
  person_ = true;
  px_ = 0.0;
  py_ = 2.0;
  run(0.5);
  EXPECT_EQ(last_.mode, trolley_msgs::Behavior::LIMITED_NAVIGATION) << last_.reason;
  EXPECT_EQ(last_.obstacle_id, 12);
  EXPECT_LT(last_.speed_scale, 1.0);

  // Steps in front: Deceleration with hold; the robots stop: Waiting.
  px_ = 2.0;
  py_ = 0.0;
  run(0.5);
  EXPECT_EQ(last_.mode, trolley_msgs::Behavior::DECELERATION) << last_.reason;
  EXPECT_TRUE(last_.hold);
  speed_ = 0.0;
  run(0.5);
  EXPECT_EQ(last_.mode, trolley_msgs::Behavior::WAITING) << last_.reason;

  // Leaves: still Waiting before clear_time (2 s), Navigation after.
  person_ = false;
  run(1.0);
  EXPECT_EQ(last_.mode, trolley_msgs::Behavior::WAITING) << last_.reason;
  run(1.6);
  EXPECT_EQ(last_.mode, trolley_msgs::Behavior::NAVIGATION) << last_.reason;
  EXPECT_FALSE(last_.hold);

  // The ROI markers: three sectors and the mode text.
  ASSERT_EQ(markers_.markers.size(), 4u);
  EXPECT_EQ(markers_.markers[3].text, "Navigation");
  EXPECT_EQ(markers_.markers[0].header.frame_id, "map");

  // The detector goes silent while driving: fail-safe Deceleration, then Waiting once stopped.
  speed_ = 0.4;
  run(1.0, false);
  EXPECT_EQ(last_.mode, trolley_msgs::Behavior::DECELERATION) << last_.reason;
  EXPECT_NE(last_.reason.find("stale"), std::string::npos) << last_.reason;
  speed_ = 0.0;
  run(0.5, false);
  EXPECT_EQ(last_.mode, trolley_msgs::Behavior::WAITING) << last_.reason;

  // Recovery, then a goal: ACTIVE keeps navigating, SUCCEEDED ends in Waiting, a new ACTIVE leaves it.
  run(3.0);
  EXPECT_EQ(last_.mode, trolley_msgs::Behavior::NAVIGATION) << last_.reason;
  goal(actionlib_msgs::GoalStatus::ACTIVE, 1.0);
  run(0.5);
  EXPECT_EQ(last_.mode, trolley_msgs::Behavior::NAVIGATION) << last_.reason;
  goal(actionlib_msgs::GoalStatus::SUCCEEDED, 1.0);
  run(0.5);
  EXPECT_EQ(last_.mode, trolley_msgs::Behavior::WAITING) << last_.reason;
  EXPECT_NE(last_.reason.find("at goal"), std::string::npos) << last_.reason;
  actionlib_msgs::GoalStatusArray empty;  // finished goals expire from the status list
  status_pub_.publish(empty);
  run(3.0);
  EXPECT_EQ(last_.mode, trolley_msgs::Behavior::WAITING) << last_.reason;
  goal(actionlib_msgs::GoalStatus::ACTIVE, 2.0);
  run(0.5);
  EXPECT_EQ(last_.mode, trolley_msgs::Behavior::NAVIGATION) << last_.reason;
}
/// dynamic_reconfigure shares validate() with start-up: an invalid set is rejected and reverted.
TEST_F(FsaNodeTest, ReconfigureRejectsInvalidParameters)
{
  auto call = [](const std::string& name, double value, dynamic_reconfigure::Reconfigure& srv) {
    srv.request.config.doubles.clear();
    dynamic_reconfigure::DoubleParameter p;
    p.name = name;
    p.value = value;
    srv.request.config.doubles.push_back(p);
    return ros::service::call("/fsa/set_parameters", srv);
  };
  auto get = [](const dynamic_reconfigure::Reconfigure& srv, const std::string& name) {
    for (const auto& d : srv.response.config.doubles)
      if (d.name == name)
        return d.value;
    return std::nan("");
  };
  ASSERT_TRUE(ros::service::waitForService("/fsa/set_parameters", ros::Duration(10.0)));
  dynamic_reconfigure::Reconfigure srv;
  ASSERT_TRUE(call("rho_max", 0.3, srv));  // below rho_min = 0.5: invalid
  EXPECT_DOUBLE_EQ(get(srv, "rho_max"), 4.0);
  ASSERT_TRUE(call("rho_max", 5.0, srv));  // valid: accepted
  EXPECT_DOUBLE_EQ(get(srv, "rho_max"), 5.0);
  ASSERT_TRUE(call("rho_max", 4.0, srv));
  EXPECT_DOUBLE_EQ(get(srv, "rho_max"), 4.0);
  // The fields: the same validate() rejects a protective field beyond the warning field.
  ASSERT_TRUE(call("protective_distance", 1.5, srv));
  EXPECT_DOUBLE_EQ(get(srv, "protective_distance"), 0.4);
  ASSERT_TRUE(call("warning_distance", 1.2, srv));  // valid: accepted
  EXPECT_DOUBLE_EQ(get(srv, "warning_distance"), 1.2);
  ASSERT_TRUE(call("warning_distance", 1.0, srv));
  EXPECT_DOUBLE_EQ(get(srv, "warning_distance"), 1.0);
}

/// Issue 17: the sides of the assembly are watched. A person beside the follower (outside the paper's
/// ROI, which looks ahead of the leader) stops the assembly; the NMPC's plan grows the fields along
/// the motion of the next second.
TEST_F(FsaNodeTest, PersonBesideTheFollowerIsNotNavigation)
{
  speed_ = 0.4;
  run(2.5);
  ASSERT_EQ(last_.mode, trolley_msgs::Behavior::NAVIGATION) << last_.reason;

  // 0.19 m from the follower's right side, behind the stack's end (so the follower is the nearest body).
  person_ = true;
  radius_ = 0.25;
  px_ = -1.89;
  py_ = -(0.25 + 0.19 + 0.25);
  run(0.5);
  EXPECT_NE(last_.mode, trolley_msgs::Behavior::NAVIGATION) << last_.reason;
  EXPECT_EQ(last_.mode, trolley_msgs::Behavior::DECELERATION) << last_.reason;
  EXPECT_TRUE(last_.hold);
  EXPECT_EQ(last_.obstacle_id, 12);
  EXPECT_NE(last_.reason.find("person 12 at 0.19 m from the follower's side: protective field"), std::string::npos)
      << last_.reason;
  speed_ = 0.0;
  run(0.5);
  EXPECT_EQ(last_.mode, trolley_msgs::Behavior::WAITING) << last_.reason;

  // Gone: Navigation after clear_time.
  person_ = false;
  speed_ = 0.4;
  run(2.6);
  ASSERT_EQ(last_.mode, trolley_msgs::Behavior::NAVIGATION) << last_.reason;

  // 0.77 m left of the stack now: the warning field, speed reduced.
  person_ = true;
  radius_ = 0.0;
  px_ = -1.35;
  py_ = 0.25 + 0.8;
  run(0.5);
  EXPECT_EQ(last_.mode, trolley_msgs::Behavior::LIMITED_NAVIGATION) << last_.reason;
  EXPECT_LT(last_.speed_scale, 1.0);
  EXPECT_NE(last_.reason.find("from the stack's side: warning field"), std::string::npos) << last_.reason;
  // The NMPC's plan swings the follower toward that person within the next second: protective.
  plan_ = true;
  run(0.5);
  EXPECT_EQ(last_.mode, trolley_msgs::Behavior::DECELERATION) << last_.reason;
  EXPECT_NE(last_.reason.find(" s): protective field"), std::string::npos) << last_.reason;  // "(in 0.9 s)"
  plan_ = false;
  person_ = false;
  run(3.0);
  EXPECT_EQ(last_.mode, trolley_msgs::Behavior::NAVIGATION) << last_.reason;
}

/// Issue 19: with the map (latched /map) a person standing ahead in an open hall is passed (PASSING,
/// speed limited, no hold, the reason names the side); one walking head-on close ahead is yielded to;
/// pass_people (on by dynamic_reconfigure; off by default) false again yields to the standing one as before.
TEST_F(FsaNodeTest, PassesAPersonInAnOpenHall)
{
  auto passPeople = [](bool on) {
    dynamic_reconfigure::Reconfigure srv;
    dynamic_reconfigure::BoolParameter b;
    b.name = "pass_people";
    b.value = on;
    srv.request.config.bools.push_back(b);
    return ros::service::call("/fsa/set_parameters", srv);
  };
  ASSERT_TRUE(passPeople(true));  // off by default (config/fsa.yaml)
  ros::Publisher map_pub = nh_.advertise<nav_msgs::OccupancyGrid>("/map", 1, true);
  nav_msgs::OccupancyGrid m;
  m.header.frame_id = "map";
  m.info.resolution = 0.05;
  m.info.width = 400;  // 20 x 10 m, free inside a one-cell wall
  m.info.height = 200;
  m.info.origin.position.x = -6.0;
  m.info.origin.position.y = -5.0;
  m.info.origin.orientation.w = 1.0;
  m.data.assign(m.info.width * m.info.height, 0);
  for (unsigned y = 0; y < m.info.height; ++y)
    for (unsigned x = 0; x < m.info.width; ++x)
      if (x == 0 || y == 0 || x + 1 == m.info.width || y + 1 == m.info.height)
        m.data[y * m.info.width + x] = 100;
  map_pub.publish(m);
  // The latched map reaches the nodelet once it has connected (a busy machine takes a while): wait for
  // the connection, then run long enough for the delivery.
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(10.0);
  while (ros::ok() && map_pub.getNumSubscribers() == 0 && ros::WallTime::now() < deadline)
    ros::WallDuration(0.01).sleep();
  ASSERT_GT(map_pub.getNumSubscribers(), 0u) << "the FSA nodelet never subscribed /map";
  speed_ = 0.4;
  person_ = false;
  plan_ = false;
  run(2.5);
  ASSERT_EQ(last_.mode, trolley_msgs::Behavior::NAVIGATION) << last_.reason;

  person_ = true;
  radius_ = 0.25;
  px_ = 3.2;
  py_ = 0.3;
  pvx_ = 0.0;
  run(0.5);
  EXPECT_EQ(last_.mode, trolley_msgs::Behavior::PASSING) << last_.reason;
  EXPECT_FALSE(last_.hold);
  EXPECT_DOUBLE_EQ(last_.speed_scale, 0.5);
  EXPECT_EQ(last_.obstacle_id, 12);
  EXPECT_NE(last_.reason.find("Passing: passing person 12 on the right at 3.0 m"), std::string::npos) << last_.reason;
  ASSERT_EQ(markers_.markers.size(), 4u);
  EXPECT_EQ(markers_.markers[3].text, "Passing (right of 12)");

  // Turns and walks head-on at the assembly, close: Deceleration.
  px_ = 1.8;
  pvx_ = -1.0;
  run(0.3);
  EXPECT_EQ(last_.mode, trolley_msgs::Behavior::DECELERATION) << last_.reason;
  EXPECT_NE(last_.reason.find("not passed: met in"), std::string::npos) << last_.reason;
  person_ = false;
  pvx_ = 0.0;
  run(2.5);
  ASSERT_EQ(last_.mode, trolley_msgs::Behavior::NAVIGATION) << last_.reason;

  // pass_people false: the standing person is yielded to as before.
  ASSERT_TRUE(ros::service::waitForService("/fsa/set_parameters", ros::Duration(10.0)));
  ASSERT_TRUE(passPeople(false));
  person_ = true;
  px_ = 3.2;
  run(0.5);
  EXPECT_EQ(last_.mode, trolley_msgs::Behavior::DECELERATION) << last_.reason;
  EXPECT_TRUE(last_.hold);
  person_ = false;
}
}  // namespace

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "fsa_node_test");
  return RUN_ALL_TESTS();
}
