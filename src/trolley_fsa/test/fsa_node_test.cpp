// rostest of the FSA nodelet on sim time: this node publishes /clock, /trolley/state,
// /trolley/obstacles and /trolley/transport/status and checks /trolley/behavior and the markers.
#include <actionlib_msgs/GoalStatusArray.h>
#include <dynamic_reconfigure/Reconfigure.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <trolley_msgs/AssemblyState.h>
#include <trolley_msgs/Behavior.h>
#include <trolley_msgs/ObstacleArray.h>
#include <visualization_msgs/MarkerArray.h>

#include <functional>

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
    behavior_sub_ = nh_.subscribe("/trolley/behavior", 50, &FsaNodeTest::behaviorCb, this);
    marker_sub_ = nh_.subscribe("/trolley/fsa/roi_markers", 5, &FsaNodeTest::markerCb, this);
    // Wait (wall time, bounded) for the nodelet to connect to every topic.
    const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(20.0);
    while (ros::ok() && ros::WallTime::now() < deadline &&
           (behavior_sub_.getNumPublishers() == 0 || state_pub_.getNumSubscribers() == 0 ||
            obstacles_pub_.getNumSubscribers() == 0 || status_pub_.getNumSubscribers() == 0 ||
            clock_pub_.getNumSubscribers() == 0))
    {
      ros::WallDuration(0.01).sleep();
      ros::spinOnce();
    }
    ASSERT_GT(behavior_sub_.getNumPublishers(), 0u) << "nodelet did not come up";
  }

  void behaviorCb(const trolley_msgs::Behavior::ConstPtr& msg) { last_ = *msg; ++count_; }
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
            o.radius = 0.25;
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
  ros::Publisher clock_pub_, state_pub_, obstacles_pub_, status_pub_;
  ros::Subscriber behavior_sub_, marker_sub_;
  trolley_msgs::Behavior last_;
  visualization_msgs::MarkerArray markers_;
  int count_{ 0 };
  int tick_{ 0 };
  double t_{ 10.0 };
  double speed_{ 0.4 };
  bool person_{ false };
  double px_{ 0.0 }, py_{ 0.0 };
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
}
}  // namespace

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "fsa_node_test");
  return RUN_ALL_TESTS();
}
