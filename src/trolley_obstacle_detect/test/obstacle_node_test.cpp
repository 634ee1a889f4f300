// rostest of the obstacle detector nodelet on sim time. This node publishes /clock, a latched /map
// rasterised from the synthetic room, static tf map -> <robot>/lidar, /trolley/state and both
// robots' synthetic OS1-128 clouds at 10 Hz; one person walks past the parked assembly.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <dynamic_reconfigure/Reconfigure.h>
#include <gtest/gtest.h>
#include <nav_msgs/OccupancyGrid.h>
#include <pcl_conversions/pcl_conversions.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <trolley_msgs/AssemblyState.h>
#include <trolley_msgs/ObstacleArray.h>

#include <deque>
#include <set>

#include "trolley_common/ros_conversions.h"
#include "trolley_obstacle_detect/synthetic_cloud.h"

namespace tod = trolley_obstacle_detect;
namespace syn = trolley_obstacle_detect::synthetic;

namespace
{
class ObstacleNodeTest : public ::testing::Test
{
protected:
  void TearDown() override { next_t_ = t_ + 5.0; }

  void SetUp() override
  {
    assembly_ = trolley::loadAssembly();
    follower_ = { leader_.x - assembly_.stackLength(), 0.0, 0.0 };
    scene_ = syn::makeRoom(assembly_, leader_, follower_, 0, 1);
    syn::Person p;
    p.x = -4.0;
    p.y = -1.6;
    p.vx = 1.0;
    scene_.people.push_back(p);

    clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10);
    map_pub_ = nh_.advertise<nav_msgs::OccupancyGrid>("/map", 1, true);
    state_pub_ = nh_.advertise<trolley_msgs::AssemblyState>("/trolley/state", 10);
    leader_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("/leader/lidar/points", 2);
    follower_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("/follower/lidar/points", 2);
    obstacles_sub_ = nh_.subscribe("/trolley/obstacles", 50, &ObstacleNodeTest::obstaclesCb, this);
    diag_sub_ = nh_.subscribe("/diagnostics", 10, &ObstacleNodeTest::diagCb, this);

    publishClock();
    nav_msgs::OccupancyGrid map = trolley::toMsg(scene_.rasterize(-6.0, -5.0, 12.0, 10.0, 0.05, 0.1));
    map.header.frame_id = "map";
    map.header.stamp = ros::Time(t_);
    map_pub_.publish(map);

    auto tf = [&](const tod::Pose2& pose, double mx, double mz, const std::string& frame) {
      geometry_msgs::TransformStamped ts = tf2::eigenToTransform(syn::lidarPose(pose, mx, mz));
      ts.header.frame_id = "map";
      ts.header.stamp = ros::Time(t_);
      ts.child_frame_id = frame;
      return ts;
    };
    static_tf_.sendTransform({ tf(leader_, assembly_.leader_lidar_x, assembly_.leader_lidar_z, "leader/lidar"),
                               tf(follower_, assembly_.follower_lidar_x, assembly_.follower_lidar_z,
                                  "follower/lidar") });

    const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(20.0);
    while (ros::ok() && ros::WallTime::now() < deadline &&
           (obstacles_sub_.getNumPublishers() == 0 || leader_pub_.getNumSubscribers() == 0 ||
            follower_pub_.getNumSubscribers() == 0 || state_pub_.getNumSubscribers() == 0 ||
            map_pub_.getNumSubscribers() == 0))
    {
      ros::WallDuration(0.01).sleep();
      ros::spinOnce();
    }
    ASSERT_GT(obstacles_sub_.getNumPublishers(), 0u) << "nodelet did not come up";
  }

  void obstaclesCb(const trolley_msgs::ObstacleArray::ConstPtr& msg) { received_.push_back(*msg); }
  void diagCb(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg)
  {
    for (const auto& st : msg->status)
      if (st.name.find("obstacle detector") != std::string::npos)
        for (const auto& kv : st.values)
          if (kv.key == "points" && kv.value != "0")  // "0": before the first frame
            points_per_frame_.insert(kv.value);
  }

  void publishClock()
  {
    rosgraph_msgs::Clock c;
    c.clock = ros::Time(t_);
    clock_pub_.publish(c);
  }

  sensor_msgs::PointCloud2 cloud(const tod::Pose2& pose, double mx, double mz, const std::string& frame)
  {
    const double c = std::cos(pose.theta), s = std::sin(pose.theta);
    const auto scan = scene_.scan(pose.x + mx * c, pose.y + mx * s, mz, pose.theta, model_, rng_);
    sensor_msgs::PointCloud2 msg;
    pcl::toROSMsg(syn::toCloud(scan, model_), msg);
    msg.header.frame_id = frame;
    msg.header.stamp = ros::Time(t_);
    return msg;
  }

  /// One LiDAR period: clock, state, follower cloud, leader cloud; then waits (bounded) for the
  /// answer stamped with this scan's time. Returns it, or nullptr when none came.
  const trolley_msgs::ObstacleArray* frame()
  {
    t_ += 0.1;
    publishClock();
    trolley_msgs::AssemblyState st;
    st.header.stamp = ros::Time(t_);
    st.header.frame_id = "map";
    st.leader.x = leader_.x;
    st.follower.x = follower_.x;
    st.valid = true;
    state_pub_.publish(st);
    // Alternate which cloud of the scan comes first: both orders must give one frame with both.
    const sensor_msgs::PointCloud2 fc =
        cloud(follower_, assembly_.follower_lidar_x, assembly_.follower_lidar_z, "follower/lidar");
    const sensor_msgs::PointCloud2 lc = cloud(leader_, assembly_.leader_lidar_x, assembly_.leader_lidar_z, "leader/lidar");
    const bool follower_first = (++frame_count_ % 2) == 0;
    (follower_first ? follower_pub_ : leader_pub_).publish(follower_first ? fc : lc);
    ros::WallDuration(0.005).sleep();
    ros::spinOnce();
    (follower_first ? leader_pub_ : follower_pub_).publish(follower_first ? lc : fc);
    scene_.step(0.1);
    const ros::Time stamp(t_);
    const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(5.0);
    while (ros::ok() && ros::WallTime::now() < deadline)
    {
      for (auto it = received_.rbegin(); it != received_.rend(); ++it)
        if (it->header.stamp == stamp)
          return &*it;
      ros::WallDuration(0.002).sleep();
      ros::spinOnce();
    }
    return nullptr;
  }

  ros::NodeHandle nh_;
  ros::Publisher clock_pub_, map_pub_, state_pub_, leader_pub_, follower_pub_;
  ros::Subscriber obstacles_sub_, diag_sub_;
  std::set<std::string> points_per_frame_;  // "points" of the detector's diagnostics
  tf2_ros::StaticTransformBroadcaster static_tf_;
  trolley::AssemblyParams assembly_;
  tod::Pose2 leader_{ 0.8, 0.0, 0.0 }, follower_;
  syn::Scene scene_;
  syn::LidarModel model_;
  std::mt19937 rng_{ 5 };
  std::deque<trolley_msgs::ObstacleArray> received_;  // deque: pointers stay valid on push_back
  double t_{ next_t_ };
  static inline double next_t_ = 50.0;  ///< sim time keeps running across the tests (no jump back)
  int frame_count_{ 0 };
};

TEST_F(ObstacleNodeTest, TracksPersonWalkingPastWithStableId)
{
  // The person walks from x = -4 to x = 3.5 along y = -1.6 (1.6 m right of the stack axis).
  std::set<uint32_t> ids;
  int frames_with_person = 0, checked = 0;
  for (int k = 0; k < 75; ++k)
  {
    const double px = scene_.people[0].x, py = scene_.people[0].y;
    const trolley_msgs::ObstacleArray* out = frame();
    if (k < 3)  // start-up: map, tf and state reach the nodelet
      continue;
    ASSERT_NE(out, nullptr) << "no /trolley/obstacles stamped with the scan of frame " << k;
    const trolley_msgs::ObstacleArray& a = *out;
    EXPECT_EQ(a.header.frame_id, "map");
    ++checked;
    for (const trolley_msgs::Obstacle& o : a.obstacles)
    {
      // Nothing on the walls or the stack: every obstacle is the person.
      EXPECT_LT(std::hypot(o.position.x - px, o.position.y - py), 0.5) << "frame " << k;
      EXPECT_EQ(o.classification, trolley_msgs::Obstacle::CLASS_PERSON);
      EXPECT_NEAR(o.velocity.x, 1.0, 0.4);
      ids.insert(o.id);
    }
    if (!a.obstacles.empty())
      ++frames_with_person;
  }
  EXPECT_EQ(ids.size(), 1u);
  EXPECT_GE(frames_with_person, static_cast<int>(0.95 * checked));
  // One output per leader cloud (the LiDAR rate).
  EXPECT_GE(received_.size(), 72u);
  // Every frame held both clouds, whichever arrived first.
  EXPECT_EQ(points_per_frame_, std::set<std::string>{ std::to_string(2 * 1024 * 128) });
}

/// Sets parameters through the detector's dynamic_reconfigure service; returns the config it reports.
dynamic_reconfigure::Config reconfigure(const std::vector<std::pair<std::string, int>>& ints,
                                        const std::vector<std::pair<std::string, double>>& doubles)
{
  dynamic_reconfigure::Reconfigure srv;
  for (const auto& [name, value] : ints)
  {
    dynamic_reconfigure::IntParameter p;
    p.name = name;
    p.value = value;
    srv.request.config.ints.push_back(p);
  }
  for (const auto& [name, value] : doubles)
  {
    dynamic_reconfigure::DoubleParameter p;
    p.name = name;
    p.value = value;
    srv.request.config.doubles.push_back(p);
  }
  EXPECT_TRUE(ros::service::waitForService("/obstacle_detect/set_parameters", ros::Duration(10.0)));
  EXPECT_TRUE(ros::service::call("/obstacle_detect/set_parameters", srv));
  return srv.response.config;
}

double doubleOf(const dynamic_reconfigure::Config& c, const std::string& name)
{
  for (const dynamic_reconfigure::DoubleParameter& p : c.doubles)
    if (p.name == name)
      return p.value;
  return std::nan("");
}

TEST_F(ObstacleNodeTest, ReconfigureTakesEffectAndRejectsAnInconsistentSet)
{
  // Counts the frames (of n) that report an obstacle.
  auto seen = [this](int n) {
    int with = 0;
    for (int k = 0; k < n; ++k)
    {
      const trolley_msgs::ObstacleArray* out = frame();
      with += out && !out->obstacles.empty() ? 1 : 0;
    }
    return with;
  };
  seen(3);  // start-up
  EXPECT_GE(seen(8), 6) << "the walking person is not detected with the configured parameters";
  // Larger clusters than any person: nothing is reported once the track has run out.
  reconfigure({ { "min_cluster_points", 10000 } }, {});
  seen(3);
  EXPECT_EQ(seen(5), 0) << "min_cluster_points 10000 did not take effect";
  // An inconsistent set (person_min_radius above person_max_radius) keeps the previous values.
  const dynamic_reconfigure::Config c = reconfigure({ { "min_cluster_points", 10 } }, { { "person_min_radius", 0.7 } });
  EXPECT_NEAR(doubleOf(c, "person_min_radius"), 0.08, 1e-9) << "the rejected value was reported as set";
  EXPECT_EQ(seen(5), 0) << "the rejected set was partly applied";
  reconfigure({ { "min_cluster_points", 10 } }, {});
  seen(2);
  EXPECT_GE(seen(5), 4) << "detection did not come back";
}
}  // namespace

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "obstacle_node_test");
  return RUN_ALL_TESTS();
}
