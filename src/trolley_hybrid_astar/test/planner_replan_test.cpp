// rostest of replanning around unmapped static objects (test/planner_replan.test, issue 19): the
// planner nodelet gets /map, /trolley/state and /trolley/obstacles from this node. A static object
// on the path: a new path around it within 3 s of its first report (sim and wall time), feedback
// with the replan; a wall of static objects: the path stops before it, BLOCKED_WAITING, the
// transport continues when the objects leave, and ends with BLOCKED after the patience otherwise.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "trolley_msgs/ObstacleArray.h"

#include "planner_harness.h"

namespace
{
using namespace planner_test;
using Feedback = trolley_msgs::TransportFeedback;
constexpr double kStartX = 3.0, kStartY = 4.0, kGoalX = 26.0, kGoalY = 4.0;
constexpr double kCartX = 14.0;

std::unique_ptr<Harness> h;
ros::Publisher obstacles_pub;
std::set<int> phases;  ///< feedback phases seen since the last sendGoal()

trolley_msgs::Obstacle staticObject(std::uint32_t id, double x, double y, double r)
{
  trolley_msgs::Obstacle o;
  o.id = id;
  o.classification = trolley_msgs::Obstacle::CLASS_STATIC;
  o.position.x = x;
  o.position.y = y;
  o.radius = r;
  o.confidence = 1.0;
  o.still_time = 3.5;
  return o;
}

/// A wall of static objects across the hall at x = kCartX (no way around).
std::vector<trolley_msgs::Obstacle> wall()
{
  std::vector<trolley_msgs::Obstacle> w;
  for (int k = 0; k < 5; ++k)
    w.push_back(staticObject(20 + k, kCartX, 0.8 + 1.6 * k, 1.0));
  return w;
}

void publishObstacles(const std::vector<trolley_msgs::Obstacle>& obstacles)
{
  trolley_msgs::ObstacleArray a;
  a.header.frame_id = "map";
  a.header.stamp = h->now_;
  a.obstacles = obstacles;
  obstacles_pub.publish(a);
}

/// Pumps like Harness::waitFor, publishing `obstacles` at 10 Hz (sim time) as the detector would.
bool waitPublishing(const std::vector<trolley_msgs::Obstacle>& obstacles, const std::function<bool()>& pred,
                    double sim_seconds)
{
  int step = 0;
  return h->waitFor(
      [&] {
        if (step++ % 5 == 0)
          publishObstacles(obstacles);
        return pred();
      },
      sim_seconds);
}

void sendGoal()
{
  h->setState(kStartX, kStartY, 0.0, true);
  phases.clear();
  h->client->sendGoal(h->goal(kGoalX, kGoalY, 0.0), Client::SimpleDoneCallback(), Client::SimpleActiveCallback(),
                      [](const trolley_msgs::TransportFeedbackConstPtr& f) {
                        h->feedback_ = *f;
                        ++h->feedbacks_;
                        phases.insert(f->phase);
                      });
}

bool pathReachesGoal()
{
  return !h->path_.poses.empty() && std::hypot(h->path_.poses.back().pose.position.x - kGoalX,
                                               h->path_.poses.back().pose.position.y - kGoalY) < 0.1;
}

double minDistance(const nav_msgs::Path& p, double x, double y)
{
  double d = 1e9;
  for (const auto& ps : p.poses)
    d = std::min(d, std::hypot(ps.pose.position.x - x, ps.pose.position.y - y));
  return d;
}

void cancelAndClear()
{
  h->client->cancelGoal();
  EXPECT_TRUE(h->waitFor([] { return h->client->getState().isDone(); }, 5.0));
  h->waitFor([] { return false; }, 2.0);  // no reports for clear_time (1.5 s): the layer empties
}
}  // namespace

TEST(PlannerReplan, ServerComesUpWithTheMap)
{
  h->map_pub_.publish(freeMap(30.0, 8.0));
  // The server, and the planner subscribed to the state (a goal before its first state is NO_STATE).
  ASSERT_TRUE(h->waitFor([] { return h->client->isServerConnected() && h->state_pub_.getNumSubscribers() > 0; }, 30.0));
  h->waitFor([] { return false; }, 1.0);
}

TEST(PlannerReplan, StaticObjectOnThePathIsAvoidedWithinThreeSeconds)
{
  sendGoal();
  ASSERT_TRUE(h->waitFor(pathReachesGoal, 10.0)) << h->client->getState().toString();
  ASSERT_LT(minDistance(h->path_, kCartX, kStartY), 0.3) << "the first path runs straight through the cart's place";
  const nav_msgs::Path first = h->path_;
  h->setState(kStartX, kStartY, 0.0, true, 0.5);  // moving at 0.5 m/s: the replan starts 0.5 m ahead
  const int paths_before = h->paths_;
  const ros::Time t0 = h->now_;
  const auto w0 = std::chrono::steady_clock::now();
  const std::vector<trolley_msgs::Obstacle> cart{ staticObject(7, kCartX, kStartY, 0.4) };
  ASSERT_TRUE(waitPublishing(
      cart, [paths_before] { return h->paths_ > paths_before && pathReachesGoal(); }, 3.0))
      << "no new path within 3 s (sim) of the static object's first report";
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  const double sim_s = (h->now_ - t0).toSec();
  std::printf("[ replan ] new path %.2f s (sim) / %.2f s (wall) after the first CLASS_STATIC report\n", sim_s, wall_s);
  EXPECT_LT(wall_s, 3.0);
  EXPECT_GT(minDistance(h->path_, kCartX, kStartY), 0.4 + 0.15) << "the new path keeps clear of the inflated cart";
  // Planning while moving: the new path keeps the old one up to the predicted pose (lookahead 1 s x
  // 0.5 m/s = 2 waypoints), so the reference under the assembly does not jump.
  ASSERT_GT(h->path_.poses.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k)
  {
    EXPECT_DOUBLE_EQ(h->path_.poses[k].pose.position.x, first.poses[k].pose.position.x) << k;
    EXPECT_DOUBLE_EQ(h->path_.poses[k].pose.position.y, first.poses[k].pose.position.y) << k;
  }
  h->setState(kStartX, kStartY, 0.0, true);
  ASSERT_TRUE(waitPublishing(
      cart, [] { return h->feedback_.replans >= 1u; }, 2.0));
  EXPECT_NE(h->feedback_.status.find("static obstacle 7"), std::string::npos) << h->feedback_.status;
  EXPECT_TRUE(phases.count(Feedback::REPLANNING));
  EXPECT_EQ(h->client->getState(), actionlib::SimpleClientGoalState::ACTIVE);
  // Still reported: the path stays (no flapping replans).
  const int paths_after = h->paths_;
  waitPublishing(
      cart, [] { return false; }, 1.5);
  EXPECT_EQ(h->paths_, paths_after);
  cancelAndClear();
}

TEST(PlannerReplan, NoWayAroundStopsBeforeItAndContinuesWhenItLeaves)
{
  sendGoal();
  ASSERT_TRUE(h->waitFor(pathReachesGoal, 10.0));
  ASSERT_TRUE(waitPublishing(
      wall(), [] { return h->feedback_.phase == Feedback::BLOCKED_WAITING; }, 3.0))
      << "phase " << int(h->feedback_.phase) << ": " << h->feedback_.status;
  EXPECT_EQ(h->client->getState(), actionlib::SimpleClientGoalState::ACTIVE);
  ASSERT_FALSE(h->path_.poses.empty()) << "the truncated path (standing 11 m before the wall)";
  EXPECT_LT(h->path_.poses.back().pose.position.x, kCartX - 1.15 - 0.5) << "ends before the wall";
  EXPECT_NE(h->feedback_.status.find("no way around"), std::string::npos) << h->feedback_.status;
  // The objects leave (no longer reported): cleared after clear_time, the next retry finds the way.
  ASSERT_TRUE(h->waitFor([] { return pathReachesGoal() && h->feedback_.phase == Feedback::EXECUTING; }, 4.0))
      << h->feedback_.status;
  EXPECT_EQ(h->client->getState(), actionlib::SimpleClientGoalState::ACTIVE);
  EXPECT_GE(h->feedback_.replans, 1u);
  cancelAndClear();
}

TEST(PlannerReplan, NoWayAroundEndsBlockedAfterThePatience)
{
  sendGoal();
  ASSERT_TRUE(h->waitFor(pathReachesGoal, 10.0));
  const ros::Time t0 = h->now_;
  ASSERT_TRUE(waitPublishing(
      wall(), [] { return h->client->getState().isDone(); }, 9.0));
  const double waited = (h->now_ - t0).toSec();
  EXPECT_EQ(h->client->getState(), actionlib::SimpleClientGoalState::ABORTED);
  ASSERT_TRUE(h->client->getResult());
  EXPECT_EQ(h->client->getResult()->result_code, Result::BLOCKED) << h->client->getResult()->message;
  EXPECT_NE(h->client->getResult()->message.find("patience 4.0 s"), std::string::npos)
      << h->client->getResult()->message;
  EXPECT_GE(waited, 4.0) << "not before the patience";
  EXPECT_TRUE(phases.count(Feedback::BLOCKED_WAITING));
  EXPECT_TRUE(h->waitFor([] { return h->path_.poses.empty(); }, 1.0)) << "standing: the path is cleared";
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "planner_replan_test");
  h = std::make_unique<Harness>(kStartX, kStartY);
  obstacles_pub = h->nh_.advertise<trolley_msgs::ObstacleArray>("/trolley/obstacles", 5);
  const int rc = RUN_ALL_TESTS();
  obstacles_pub.shutdown();
  h.reset();
  return rc;
}
