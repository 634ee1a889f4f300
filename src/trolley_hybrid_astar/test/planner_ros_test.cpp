// rostest of PlannerNodelet (test/planner.test): goals through the action and through
// /trolley/goal, the published path, success at the goal, the error results, invalid goals
// rejected without touching the active transport, and invalid parameters failing the nodelet's
// load. The test drives /clock (sim time) and /trolley/state itself.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <actionlib/client/simple_action_client.h>
#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Path.h>
#include <nodelet/NodeletLoad.h>
#include <nodelet/NodeletUnload.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <tf2/utils.h>

#include "trolley_msgs/AssemblyState.h"
#include "trolley_msgs/TransportAction.h"
#include "trolley_msgs/TransportActionResult.h"

#include "planner_harness.h"

namespace
{
using namespace planner_test;
constexpr double kGoalX = 25.5, kGoalY = 2.2;
constexpr double kStartX = 2.5, kStartY = 2.2;

std::unique_ptr<Harness> h;
}  // namespace

TEST(PlannerRos, ServerComesUp)
{
  ASSERT_TRUE(h->waitFor([] { return h->client->isServerConnected() && h->have_map_; }, 30.0));
  // Give the planner a moment (sim time) to receive the latched map as well.
  h->waitFor([] { return false; }, 0.5);
}

TEST(PlannerRos, PlansThroughTheActionAndSucceedsAtTheGoal)
{
  h->setState(kStartX, kStartY, 0.0, true);
  h->client->sendGoal(h->goal(kGoalX, kGoalY, 0.0), Client::SimpleDoneCallback(), Client::SimpleActiveCallback(),
                      [](const trolley_msgs::TransportFeedbackConstPtr& f) {
                        h->feedback_ = *f;
                        ++h->feedbacks_;
                      });
  ASSERT_TRUE(h->waitFor(
      [] {
        return !h->path_.poses.empty() && std::hypot(h->path_.poses.back().pose.position.x - kGoalX,
                                                     h->path_.poses.back().pose.position.y - kGoalY) < 0.01;
      },
      10.0))
      << "no path to the goal; action state " << h->client->getState().toString();
  const nav_msgs::Path path = h->path_;
  EXPECT_EQ(path.header.frame_id, "map");
  EXPECT_NEAR(path.poses.front().pose.position.x, kStartX, 1e-3);
  EXPECT_NEAR(path.poses.front().pose.position.y, kStartY, 1e-3);
  EXPECT_GT(path.poses.size(), 90u);
  for (std::size_t k = 1; k < path.poses.size(); ++k)
  {
    const auto& a = path.poses[k - 1].pose.position;
    const auto& b = path.poses[k].pose.position;
    EXPECT_LE(std::hypot(b.x - a.x, b.y - a.y), 0.26) << k;
    // Forward motion: displacement within 90 deg of the heading.
    const double th = tf2::getYaw(path.poses[k - 1].pose.orientation);
    EXPECT_GT((b.x - a.x) * std::cos(th) + (b.y - a.y) * std::sin(th), -1e-6) << k;
  }
  ASSERT_TRUE(h->waitFor([] { return h->feedbacks_ > 0; }, 5.0));
  EXPECT_GT(h->feedback_.distance_remaining, 20.0);
  EXPECT_EQ(h->client->getState(), actionlib::SimpleClientGoalState::ACTIVE);

  // Moving but at the goal: not yet succeeded.
  h->setState(kGoalX - 0.1, kGoalY, 0.0, true, 0.2);
  h->waitFor([] { return false; }, 1.0);
  EXPECT_EQ(h->client->getState(), actionlib::SimpleClientGoalState::ACTIVE);
  // Stopped within the tolerance: succeeded.
  h->setState(kGoalX - 0.1, kGoalY, 0.0, true, 0.0);
  ASSERT_TRUE(h->waitFor([] { return h->client->getState().isDone(); }, 5.0));
  EXPECT_EQ(h->client->getState(), actionlib::SimpleClientGoalState::SUCCEEDED);
  EXPECT_EQ(h->client->getResult()->result_code, Result::SUCCEEDED);
  EXPECT_GT(h->client->getResult()->path_length, 22.0);
}

// Invalid goals are validated before they are accepted: REJECTED with the code (they were
// accepted, preempting the active goal, and then aborted).
TEST(PlannerRos, GoalInObstacle)
{
  h->setState(kStartX, kStartY, 0.0, true);
  const int paths_before = h->paths_;
  EXPECT_EQ(h->run(h->goal(6.0, 1.5, 0.0)), actionlib::SimpleClientGoalState::REJECTED);
  EXPECT_EQ(h->client->getResult()->result_code, Result::GOAL_IN_COLLISION) << h->client->getResult()->message;
  EXPECT_NE(h->client->getResult()->message.find("cell"), std::string::npos) << h->client->getResult()->message;
  h->waitFor([] { return false; }, 0.2);
  EXPECT_EQ(h->paths_, paths_before) << "a rejected goal publishes no path";
}

TEST(PlannerRos, GoalOutsideMap)
{
  EXPECT_EQ(h->run(h->goal(40.0, 2.2, 0.0)), actionlib::SimpleClientGoalState::REJECTED);
  EXPECT_EQ(h->client->getResult()->result_code, Result::GOAL_OUTSIDE_MAP) << h->client->getResult()->message;
}

TEST(PlannerRos, GoalFacingWestPlans)
{
  // Regression: a start or goal facing -x (yaw +-pi, quaternion z = 1) was
  // START/GOAL_IN_COLLISION "footprint free". The narrow space the other way round.
  h->setState(kGoalX, kGoalY, M_PI, true);
  h->waitFor([] { return false; }, 0.2);
  trolley_msgs::TransportGoal g = h->goal(kStartX, kStartY, 0.0);
  g.goal.pose.orientation.z = 1.0;
  g.goal.pose.orientation.w = 0.0;
  const int paths_before = h->paths_;
  h->client->sendGoal(g);
  ASSERT_TRUE(h->waitFor([paths_before] { return h->paths_ > paths_before || h->client->getState().isDone(); }, 10.0));
  ASSERT_EQ(h->client->getState(), actionlib::SimpleClientGoalState::ACTIVE)
      << (h->client->getResult() ? h->client->getResult()->message : "");
  ASSERT_FALSE(h->path_.poses.empty());
  EXPECT_NEAR(std::fabs(tf2::getYaw(h->path_.poses.back().pose.orientation)), M_PI, 1e-6);
  h->client->cancelGoal();
  ASSERT_TRUE(h->waitFor([] { return h->client->getState().isDone(); }, 5.0));
  EXPECT_EQ(h->client->getState(), actionlib::SimpleClientGoalState::PREEMPTED);
  EXPECT_TRUE(h->waitFor([] { return h->path_.poses.empty(); }, 2.0));
}

TEST(PlannerRos, StartInCollision)
{
  h->setState(6.0, 1.5, 0.0, true);
  h->waitFor([] { return false; }, 0.2);
  EXPECT_EQ(h->run(h->goal(kGoalX, kGoalY, 0.0)), actionlib::SimpleClientGoalState::ABORTED);
  const auto r = h->client->getResult();
  EXPECT_EQ(r->result_code, Result::START_IN_COLLISION) << r->message;
  EXPECT_NE(r->message.find("cell"), std::string::npos) << r->message;
}

TEST(PlannerRos, InvalidGoalFrameAndNoState)
{
  h->setState(kStartX, kStartY, 0.0, true);
  h->waitFor([] { return false; }, 0.2);
  EXPECT_EQ(h->run(h->goal(kGoalX, kGoalY, 0.0, "follower/odom")), actionlib::SimpleClientGoalState::REJECTED);
  EXPECT_EQ(h->client->getResult()->result_code, Result::INVALID_GOAL);
  h->setState(kStartX, kStartY, 0.0, false);
  h->waitFor([] { return false; }, 0.2);
  EXPECT_EQ(h->run(h->goal(kGoalX, kGoalY, 0.0)), actionlib::SimpleClientGoalState::ABORTED);
  EXPECT_EQ(h->client->getResult()->result_code, Result::NO_STATE);
}

TEST(PlannerRos, GoalTopicIsForwardedToTheAction)
{
  h->setState(kStartX, kStartY, 0.0, true);
  h->waitFor([] { return h->path_.poses.empty(); }, 1.0);
  ASSERT_TRUE(h->path_.poses.empty());
  geometry_msgs::PoseStamped g = h->goal(kGoalX, kGoalY, 0.0).goal;
  h->goal_pub_.publish(g);
  EXPECT_TRUE(h->waitFor(
      [] { return !h->path_.poses.empty() && std::fabs(h->path_.poses.back().pose.position.x - kGoalX) < 0.01; },
      10.0));
}

// An invalid new goal (in an obstacle, outside the map, NaN; through the action or /trolley/goal)
// is rejected with its code while the active transport goes on, unpreempted, on its path; a
// valid new goal preempts it as before.
TEST(PlannerRos, InvalidGoalDoesNotPreemptTheActiveTransport)
{
  h->setState(kStartX, kStartY, 0.0, true);
  const int paths_before = h->paths_;
  h->client->sendGoal(h->goal(kGoalX, kGoalY, 0.0));
  ASSERT_TRUE(h->waitFor(
      [paths_before] {
        return h->paths_ > paths_before && !h->path_.poses.empty() &&
               h->client->getState() == actionlib::SimpleClientGoalState::ACTIVE;
      },
      10.0));
  const nav_msgs::Path path = h->path_;
  const int paths_active = h->paths_;

  Client other(h->nh_, "trolley/transport", false);
  ASSERT_TRUE(h->waitFor([&other] { return other.isServerConnected(); }, 10.0));
  struct Bad
  {
    const char* name;
    trolley_msgs::TransportGoal goal;
    uint8_t code;
  };
  const Bad bad[] = {
    { "in an obstacle", h->goal(6.0, 1.5, 0.0), Result::GOAL_IN_COLLISION },
    { "outside the map", h->goal(40.0, 2.2, 0.0), Result::GOAL_OUTSIDE_MAP },
    { "NaN", h->goal(NAN, kGoalY, 0.0), Result::INVALID_GOAL },
    { "NaN heading", h->goal(kGoalX, kGoalY, NAN), Result::INVALID_GOAL },
    { "wrong frame", h->goal(kGoalX, kGoalY, 0.0, "follower/odom"), Result::INVALID_GOAL },
  };
  for (const Bad& b : bad)
  {
    SCOPED_TRACE(b.name);
    other.sendGoal(b.goal);
    ASSERT_TRUE(h->waitFor([&other] { return other.getState().isDone(); }, 5.0));
    EXPECT_EQ(other.getState(), actionlib::SimpleClientGoalState::REJECTED);
    ASSERT_TRUE(other.getResult());
    EXPECT_EQ(other.getResult()->result_code, b.code) << other.getResult()->message;
    EXPECT_NE(other.getResult()->message.find("rejected"), std::string::npos) << other.getResult()->message;
    h->waitFor([] { return false; }, 0.3);  // a monitor period or so: the transport goes on
    EXPECT_EQ(h->client->getState(), actionlib::SimpleClientGoalState::ACTIVE);
    EXPECT_EQ(h->paths_, paths_active) << "the active path was republished or cleared";
  }
  // The same through /trolley/goal (forwarded by the nodelet's own action client).
  const std::size_t results_before = h->results_.size();
  geometry_msgs::PoseStamped g = h->goal(6.0, 1.5, 0.0).goal;
  h->goal_pub_.publish(g);
  ASSERT_TRUE(h->waitFor(
      [results_before] {
        for (std::size_t k = results_before; k < h->results_.size(); ++k)
          if (h->results_[k].status.status == actionlib_msgs::GoalStatus::REJECTED &&
              h->results_[k].result.result_code == Result::GOAL_IN_COLLISION)
            return true;
        return false;
      },
      10.0))
      << "the topic goal was not rejected";
  h->waitFor([] { return false; }, 0.3);
  EXPECT_EQ(h->client->getState(), actionlib::SimpleClientGoalState::ACTIVE);
  EXPECT_EQ(h->paths_, paths_active);
  ASSERT_EQ(h->path_.poses.size(), path.poses.size());
  EXPECT_EQ(h->path_.poses.back().pose.position.x, path.poses.back().pose.position.x);

  // A valid new goal preempts the active one and is planned: a pose of the active path.
  const auto& mid = path.poses[2 * path.poses.size() / 3].pose;
  const double new_x = mid.position.x;
  other.sendGoal(h->goal(new_x, mid.position.y, tf2::getYaw(mid.orientation)));
  ASSERT_TRUE(h->waitFor([] { return h->client->getState().isDone(); }, 10.0));
  EXPECT_EQ(h->client->getState(), actionlib::SimpleClientGoalState::PREEMPTED);
  EXPECT_EQ(h->client->getResult()->result_code, Result::PREEMPTED);
  ASSERT_TRUE(h->waitFor(
      [&other, new_x] {
        return other.getState() == actionlib::SimpleClientGoalState::ACTIVE && !h->path_.poses.empty() &&
               std::fabs(h->path_.poses.back().pose.position.x - new_x) < 0.01;
      },
      10.0))
      << other.getState().toString();
  other.cancelGoal();
  ASSERT_TRUE(h->waitFor([&other] { return other.getState().isDone(); }, 5.0));
  EXPECT_EQ(other.getState(), actionlib::SimpleClientGoalState::PREEMPTED);
  EXPECT_TRUE(h->waitFor([] { return h->path_.poses.empty(); }, 2.0));
}

// Invalid parameters: the nodelet logs a FATAL naming the key and throws out of onInit(), so the
// manager's load_nodelet fails (and trolley_common/spawn_nodelet exits non-zero). The control: the
// same load with valid parameters (and every topic remapped away from the running planner) works.
TEST(PlannerRos, InvalidParametersFailTheLoad)
{
  ros::ServiceClient load = h->nh_.serviceClient<nodelet::NodeletLoad>("/planner_test_manager/load_nodelet");
  ros::ServiceClient unload = h->nh_.serviceClient<nodelet::NodeletUnload>("/planner_test_manager/unload_nodelet");
  ASSERT_TRUE(load.waitForExistence(ros::Duration(10.0)));
  int n = 0;
  // Loads a planner nodelet with `key: value` (none when key is empty); true when it loaded.
  auto tryLoad = [&](const std::string& key, const XmlRpc::XmlRpcValue& value) {
    const std::string name = "/bad_planner_" + std::to_string(n++);
    if (!key.empty())
      ros::param::set(name + "/" + key, value);
    nodelet::NodeletLoad srv;
    srv.request.name = name;
    srv.request.type = "trolley_hybrid_astar/PlannerNodelet";
    for (const char* topic : { "/map", "/trolley/state", "/trolley/goal", "/trolley/global_path",
                               "/trolley/transport/goal", "/trolley/transport/cancel", "/trolley/transport/status",
                               "/trolley/transport/feedback", "/trolley/transport/result", "/diagnostics" })
    {
      srv.request.remap_source_args.push_back(topic);
      srv.request.remap_target_args.push_back("/param_test" + std::string(topic));
    }
    const bool loaded = load.call(srv) && srv.response.success;  // a failed load fails the call
    if (loaded)
    {
      nodelet::NodeletUnload u;
      u.request.name = name;
      EXPECT_TRUE(unload.call(u) && u.response.success);
    }
    ros::param::del(name);
    return loaded;
  };
  EXPECT_TRUE(tryLoad("", XmlRpc::XmlRpcValue())) << "control: defaults load";
  EXPECT_TRUE(tryLoad("time_budget", XmlRpc::XmlRpcValue(3))) << "control: an int for a double";
  EXPECT_FALSE(tryLoad("xy_resolution", XmlRpc::XmlRpcValue("abc")));
  EXPECT_FALSE(tryLoad("time_budget", XmlRpc::XmlRpcValue(std::nan(""))));
  EXPECT_FALSE(tryLoad("time_budget", XmlRpc::XmlRpcValue(-1.0)));
  EXPECT_FALSE(tryLoad("heading_bins", XmlRpc::XmlRpcValue(24.5)));
  EXPECT_FALSE(tryLoad("max_steer_deg", XmlRpc::XmlRpcValue(60.0)));  // beyond the 45 deg bearing limit
  EXPECT_FALSE(tryLoad("smooth", XmlRpc::XmlRpcValue("yes")));
  EXPECT_FALSE(tryLoad("frame_id", XmlRpc::XmlRpcValue(3)));
}

// Last: it replaces the map. A wall across the passage ahead of the assembly makes the active
// path blocked and the goal unreachable: the planner replans and aborts with BLOCKED.
TEST(PlannerRos, MapChangeTriggersReplanningAndBlocked)
{
  h->setState(kStartX, kStartY, 0.0, true);
  const int paths_before = h->paths_;
  h->client->sendGoal(h->goal(kGoalX, kGoalY, 0.0));
  ASSERT_TRUE(h->waitFor(
      [paths_before] {
        return h->paths_ > paths_before && !h->path_.poses.empty() &&
               h->client->getState() == actionlib::SimpleClientGoalState::ACTIVE;
      },
      10.0));
  ASSERT_EQ(h->client->getState(), actionlib::SimpleClientGoalState::ACTIVE);
  nav_msgs::OccupancyGrid m = h->map_;
  ASSERT_GT(m.info.width, 0u);
  const int column = static_cast<int>((20.0 - m.info.origin.position.x) / m.info.resolution);
  for (unsigned y = 0; y < m.info.height; ++y)
    for (int dx = 0; dx < 4; ++dx)
      m.data[y * m.info.width + column + dx] = 100;
  m.header.stamp = h->now_;
  h->map_pub_.publish(m);
  ASSERT_TRUE(h->waitFor([] { return h->client->getState().isDone(); }, 10.0));
  EXPECT_EQ(h->client->getState(), actionlib::SimpleClientGoalState::ABORTED);
  EXPECT_EQ(h->client->getResult()->result_code, Result::BLOCKED) << h->client->getResult()->message;
  EXPECT_TRUE(h->waitFor([] { return h->path_.poses.empty(); }, 2.0));
}

// ---- test/planner_nomap.test: no map server ------------------------------------------------

TEST(PlannerNoMap, GoalBeforeTheMapIsRejectedWithNoMap)
{
  ASSERT_TRUE(h->waitFor([] { return h->client->isServerConnected(); }, 30.0));
  h->setState(4.0, 5.0, 0.0, true);
  EXPECT_EQ(h->run(h->goal(14.0, 5.0, 0.0)), actionlib::SimpleClientGoalState::REJECTED);
  ASSERT_TRUE(h->client->getResult());
  EXPECT_EQ(h->client->getResult()->result_code, Result::NO_MAP) << h->client->getResult()->message;
  EXPECT_NE(h->client->getResult()->message.find("no map"), std::string::npos) << h->client->getResult()->message;
}

TEST(PlannerNoMap, MalformedMapsAreRefusedAndNamed)
{
  // An empty map, then one whose data does not match width x height: refused, still no map, and
  // the rejection says why.
  nav_msgs::OccupancyGrid empty = freeMap(20.0, 10.0);
  empty.info.width = empty.info.height = 0;
  empty.data.clear();
  nav_msgs::OccupancyGrid short_data = freeMap(20.0, 10.0);
  short_data.data.resize(10);
  for (const nav_msgs::OccupancyGrid* m : { &empty, &short_data })
  {
    h->map_pub_.publish(*m);
    h->waitFor([] { return false; }, 0.5);
    EXPECT_EQ(h->run(h->goal(14.0, 5.0, 0.0)), actionlib::SimpleClientGoalState::REJECTED);
    ASSERT_TRUE(h->client->getResult());
    EXPECT_EQ(h->client->getResult()->result_code, Result::NO_MAP);
    EXPECT_NE(h->client->getResult()->message.find("the last /map was rejected: occupancy grid is empty"),
              std::string::npos)
        << h->client->getResult()->message;
  }
}

TEST(PlannerNoMap, AValidMapThenPlans)
{
  h->map_pub_.publish(freeMap(20.0, 10.0));
  h->waitFor([] { return false; }, 0.5);
  h->setState(4.0, 5.0, 0.0, true);
  const int paths_before = h->paths_;
  h->client->sendGoal(h->goal(14.0, 5.0, M_PI));  // facing west, too
  ASSERT_TRUE(h->waitFor([paths_before] { return h->paths_ > paths_before || h->client->getState().isDone(); }, 10.0));
  EXPECT_EQ(h->client->getState(), actionlib::SimpleClientGoalState::ACTIVE)
      << (h->client->getResult() ? h->client->getResult()->message : "");
  EXPECT_FALSE(h->path_.poses.empty());
  h->client->cancelGoal();
  EXPECT_TRUE(h->waitFor([] { return h->client->getState().isDone(); }, 5.0));
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "planner_ros_test");
  h = std::make_unique<Harness>(kStartX, kStartY);
  const int rc = RUN_ALL_TESTS();
  h.reset();
  return rc;
}
