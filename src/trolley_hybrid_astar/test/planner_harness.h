#ifndef TROLLEY_HYBRID_ASTAR_TEST_PLANNER_HARNESS_H
#define TROLLEY_HYBRID_ASTAR_TEST_PLANNER_HARNESS_H

// Test node of the planner rostests (planner_ros_test.cpp, planner_replan_test.cpp): drives /clock
// (sim time) and /trolley/state, publishes /map on demand, talks to /trolley/transport.
#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <actionlib/client/simple_action_client.h>
#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>

#include "trolley_msgs/AssemblyState.h"
#include "trolley_msgs/TransportAction.h"
#include "trolley_msgs/TransportActionResult.h"

namespace planner_test
{
using Client = actionlib::SimpleActionClient<trolley_msgs::TransportAction>;
using Result = trolley_msgs::TransportResult;

constexpr double kStep = 0.02;  // sim time per pump step [s]

class Harness
{
public:
  Harness(double x, double y)
  {
    clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 1);
    state_pub_ = nh_.advertise<trolley_msgs::AssemblyState>("trolley/state", 10);
    goal_pub_ = nh_.advertise<geometry_msgs::PoseStamped>("trolley/goal", 1);
    path_sub_ = nh_.subscribe<nav_msgs::Path>("trolley/global_path", 10, [this](const nav_msgs::Path::ConstPtr& m) {
      path_ = *m;
      ++paths_;
    });
    map_sub_ = nh_.subscribe<nav_msgs::OccupancyGrid>("map", 1, [this](const nav_msgs::OccupancyGrid::ConstPtr& m) {
      if (!have_map_)
        map_ = *m;
      have_map_ = true;
    });
    map_pub_ = nh_.advertise<nav_msgs::OccupancyGrid>("map", 1, true);
    result_sub_ = nh_.subscribe<trolley_msgs::TransportActionResult>(
        "trolley/transport/result", 20,
        [this](const trolley_msgs::TransportActionResult::ConstPtr& m) { results_.push_back(*m); });
    setState(x, y, 0.0, true);
    // The action client waits for valid ROS time: publish /clock until our own node has it.
    for (int i = 0; i < 5000 && ros::ok() && !ros::Time::isValid(); ++i)
      pump();
    client = std::make_unique<Client>(nh_, "trolley/transport", false);
  }

  void setState(double x, double y, double th, bool valid, double v = 0.0)
  {
    state_.reference.x = x;
    state_.reference.y = y;
    state_.reference.theta = th;
    state_.valid = valid;
    state_.status = valid ? "" : "test: invalid";
    state_.v_leader = state_.v_follower = v;
    state_.l = 1.9795;
    state_.r = state_.l;
  }

  /// Advances sim time by one step, publishes clock and state, handles callbacks.
  void pump()
  {
    now_ += ros::Duration(kStep);
    rosgraph_msgs::Clock c;
    c.clock = now_;
    clock_pub_.publish(c);
    state_.header.stamp = now_;
    state_.header.frame_id = "map";
    state_pub_.publish(state_);
    ros::WallDuration(0.002).sleep();  // pacing only: lets the other processes run
    ros::spinOnce();
  }

  /// Pumps until pred() holds or `sim_seconds` of sim time passed.
  bool waitFor(const std::function<bool()>& pred, double sim_seconds)
  {
    const int steps = static_cast<int>(sim_seconds / kStep);
    for (int i = 0; i < steps && ros::ok(); ++i)
    {
      if (pred())
        return true;
      pump();
    }
    return pred();
  }

  trolley_msgs::TransportGoal goal(double x, double y, double th, const std::string& frame = "map")
  {
    trolley_msgs::TransportGoal g;
    g.goal.header.frame_id = frame;
    g.goal.pose.position.x = x;
    g.goal.pose.position.y = y;
    g.goal.pose.orientation.z = std::sin(0.5 * th);
    g.goal.pose.orientation.w = std::cos(0.5 * th);
    return g;
  }

  /// Sends a goal and waits for it to finish; returns the terminal state.
  actionlib::SimpleClientGoalState run(const trolley_msgs::TransportGoal& g, double sim_seconds = 20.0)
  {
    client->sendGoal(g, Client::SimpleDoneCallback(), Client::SimpleActiveCallback(),
                     [this](const trolley_msgs::TransportFeedbackConstPtr& f) {
                       feedback_ = *f;
                       ++feedbacks_;
                     });
    waitFor([this] { return client->getState().isDone(); }, sim_seconds);
    return client->getState();
  }

  ros::NodeHandle nh_;
  std::unique_ptr<Client> client;
  ros::Publisher clock_pub_, state_pub_, goal_pub_, map_pub_;
  nav_msgs::OccupancyGrid map_;
  ros::Subscriber path_sub_, map_sub_, result_sub_;
  std::vector<trolley_msgs::TransportActionResult> results_;  ///< every result of the action server
  ros::Time now_{ 100.0 };
  trolley_msgs::AssemblyState state_;
  nav_msgs::Path path_;
  int paths_{ 0 };
  bool have_map_{ false };
  trolley_msgs::TransportFeedback feedback_;
  int feedbacks_{ 0 };
};

/// width_m x height_m free map (0.05 m cells) with a one-cell wall around the border.
inline nav_msgs::OccupancyGrid freeMap(double width_m, double height_m)
{
  nav_msgs::OccupancyGrid m;
  m.header.frame_id = "map";
  m.info.resolution = 0.05;
  m.info.width = static_cast<unsigned>(std::lround(width_m / 0.05));
  m.info.height = static_cast<unsigned>(std::lround(height_m / 0.05));
  m.info.origin.orientation.w = 1.0;
  m.data.assign(static_cast<std::size_t>(m.info.width) * m.info.height, 0);
  for (unsigned x = 0; x < m.info.width; ++x)
    m.data[x] = m.data[(m.info.height - 1) * m.info.width + x] = 100;
  for (unsigned y = 0; y < m.info.height; ++y)
    m.data[y * m.info.width] = m.data[y * m.info.width + m.info.width - 1] = 100;
  return m;
}

}  // namespace planner_test

#endif  // TROLLEY_HYBRID_ASTAR_TEST_PLANNER_HARNESS_H
