// rostest of the obstacle detector nodelet on sim time. This node publishes /clock, a latched /map
// rasterised from the synthetic room, static tf map -> <robot>/lidar, /trolley/state and both
// robots' synthetic OS1-128 clouds at 10 Hz; one person walks past the parked assembly. Also:
// malformed clouds (the manager must survive them), blind (empty) LiDARs (no output, ERROR) and
// bad parameters (the load fails).
#include <diagnostic_msgs/DiagnosticArray.h>
#include <dynamic_reconfigure/Reconfigure.h>
#include <gtest/gtest.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nodelet/NodeletLoad.h>
#include <nodelet/NodeletUnload.h>
#include <pcl_conversions/pcl_conversions.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <trolley_msgs/AssemblyState.h>
#include <trolley_msgs/ObstacleArray.h>

#include <cstring>
#include <deque>
#include <functional>
#include <limits>
#include <set>

#include "trolley_common/ros_conversions.h"
#include "trolley_obstacle_detect/synthetic_cloud.h"

namespace tod = trolley_obstacle_detect;
namespace syn = trolley_obstacle_detect::synthetic;

namespace
{
/// Changes the leader's (or the follower's) cloud of a scan before it is published.
using Tamper = std::function<void(sensor_msgs::PointCloud2&)>;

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
    static_tf_.sendTransform(
        { tf(leader_, assembly_.leader_lidar_x, assembly_.leader_lidar_z, "leader/lidar"),
          tf(follower_, assembly_.follower_lidar_x, assembly_.follower_lidar_z, "follower/lidar") });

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
      {
        diag_level_ = st.level;
        diag_message_ = st.message;
        if (st.level == diagnostic_msgs::DiagnosticStatus::ERROR)
          error_messages_.push_back(st.message);
        for (const auto& kv : st.values)
        {
          if (kv.key == "points" && kv.value != "0")  // "0": before the first frame
            points_per_frame_.insert(kv.value);
          if (kv.key == "malformed clouds")
            malformed_clouds_ = std::stoi(kv.value);
          if (kv.key == "sparse clouds")
            sparse_clouds_ = std::stoi(kv.value);
        }
      }
  }

  /// Spins (bounded) until `done`; the clock stands still (every wait ends on a message).
  bool waitFor(const std::function<bool()>& done)
  {
    const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(10.0);
    while (ros::ok() && ros::WallTime::now() < deadline && !done())
    {
      ros::WallDuration(0.002).sleep();
      ros::spinOnce();
    }
    return done();
  }

  bool receivedAt(double t) const
  {
    for (const trolley_msgs::ObstacleArray& a : received_)
      if (a.header.stamp == ros::Time(t))
        return true;
    return false;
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
  /// answer stamped with this scan's time. Returns it, or nullptr when none came. With a tamper
  /// function for one cloud the scan is published but not waited for.
  const trolley_msgs::ObstacleArray* frame(const Tamper& leader_tamper = nullptr,
                                           const Tamper& follower_tamper = nullptr)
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
    sensor_msgs::PointCloud2 fc = cloud(follower_, assembly_.follower_lidar_x, assembly_.follower_lidar_z,
                                        "follower/lidar");
    sensor_msgs::PointCloud2 lc = cloud(leader_, assembly_.leader_lidar_x, assembly_.leader_lidar_z, "leader/lidar");
    if (leader_tamper)
      leader_tamper(lc);
    if (follower_tamper)
      follower_tamper(fc);
    const bool follower_first = (++frame_count_ % 2) == 0;
    (follower_first ? follower_pub_ : leader_pub_).publish(follower_first ? fc : lc);
    ros::WallDuration(0.005).sleep();
    ros::spinOnce();
    (follower_first ? leader_pub_ : follower_pub_).publish(follower_first ? lc : fc);
    scene_.step(0.1);
    if (leader_tamper || follower_tamper)
      return nullptr;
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
  int diag_level_{ -1 };
  std::string diag_message_;
  std::vector<std::string> error_messages_;  // messages of every ERROR status
  int malformed_clouds_{ 0 }, sparse_clouds_{ 0 };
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

// Issue 19: an unmapped cart (not person-like: 1.4 x 0.8 m) placed after the map was made is
// reported CLASS_STATIC once it has stood still for static_time (3 s), with its still time and the
// track's covariance; the person walking past stays CLASS_PERSON.
TEST_F(ObstacleNodeTest, UnmappedCartBecomesStaticAfterStaticTimePersonStaysPerson)
{
  syn::Box3 cart;
  cart.x = 1.5;
  cart.y = 2.2;
  cart.half_length = 0.7;
  cart.half_width = 0.4;
  cart.z_max = 1.0;
  scene_.boxes.push_back(cart);
  double first_static = -1.0, still_at_first = 0.0, cov_at_first = 0.0;
  int person_frames = 0;
  for (int k = 0; k < 45; ++k)
  {
    const double px = scene_.people[0].x, py = scene_.people[0].y;
    const trolley_msgs::ObstacleArray* out = frame();
    if (k < 3 || !out)
      continue;
    for (const trolley_msgs::Obstacle& o : out->obstacles)
    {
      if (std::hypot(o.position.x - px, o.position.y - py) < 0.5)
      {
        EXPECT_EQ(o.classification, trolley_msgs::Obstacle::CLASS_PERSON) << "frame " << k;
        EXPECT_GT(o.velocity_covariance[0], 0.0);
        ++person_frames;
      }
      else if (std::hypot(o.position.x - cart.x, o.position.y - cart.y) < 0.6)
      {
        EXPECT_NE(o.classification, trolley_msgs::Obstacle::CLASS_PERSON) << "frame " << k;
        if (o.classification == trolley_msgs::Obstacle::CLASS_STATIC && first_static < 0.0)
        {
          first_static = k * 0.1;
          still_at_first = o.still_time;
          cov_at_first = o.position_covariance[0];
        }
      }
    }
  }
  EXPECT_GT(person_frames, 30);
  ASSERT_GT(first_static, 0.0) << "the cart never became CLASS_STATIC";
  EXPECT_GT(still_at_first, 3.0);
  EXPECT_LT(still_at_first, 3.5) << "static as soon as static_time has passed";
  EXPECT_GT(cov_at_first, 0.0);
  EXPECT_LT(cov_at_first, 0.08 * 0.08);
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
/// The malformed clouds of the trials (each from a good one). The old check (data.size() >=
/// row_step * height) passed the first two and pcl::fromROSMsg then read far past the data.
std::vector<std::pair<std::string, Tamper>> malformedClouds()
{
  using C = sensor_msgs::PointCloud2;
  return {
    { "huge width, short buffer",
      [](C& c) {
        c.height = 1;
        c.row_step = static_cast<uint32_t>(c.data.size());
        c.width = 50000000;
      } },
    { "width x point_step wrapping 32 bits",
      [](C& c) {
        c.height = 1;
        c.width = (1u << 27) + 1u;            // x 32 bytes = 2^32 + 32
        c.row_step = c.width * c.point_step;  // wraps to 32
      } },
    { "width x height beyond 32 bits",
      [](C& c) {
        c.width = 65536;
        c.height = 65536;
      } },
    { "field outside point_step", [](C& c) { c.fields[0].offset = c.point_step; } },
    { "big-endian", [](C& c) { c.is_bigendian = true; } },
    { "no z", [](C& c) { c.fields.erase(c.fields.begin() + 2); } },
  };
}

TEST_F(ObstacleNodeTest, MalformedCloudsAreDroppedAndTheNodeletKeepsWorking)
{
  for (int k = 0; k < 3; ++k)  // start-up
    frame();
  ASSERT_NE(frame(), nullptr) << "no output for a good scan";
  int expected = 0;
  for (const bool on_leader : { true, false })
    for (const auto& [name, tamper] : malformedClouds())
    {
      SCOPED_TRACE(name + (on_leader ? " (leader)" : " (follower)"));
      const double bad_t = t_ + 0.1;
      on_leader ? frame(tamper) : frame(nullptr, tamper);
      ++expected;
      // The next good scan is answered: the manager survived and the bad scan was handled first
      // (one subscription's callbacks run in order).
      ASSERT_NE(frame(), nullptr) << "no output after the malformed cloud: did the manager die?";
      EXPECT_FALSE(receivedAt(bad_t)) << "published obstacles for a scan with a malformed cloud";
    }
  // Counted in the diagnostics (published at once for each dropped scan), with an ERROR naming the problem.
  EXPECT_TRUE(waitFor([&] { return malformed_clouds_ >= expected; }))
      << "diagnostics counted " << malformed_clouds_ << " malformed clouds of " << expected;
  bool named = false;
  for (const std::string& m : error_messages_)
    named = named || m.find("malformed cloud: ") != std::string::npos;
  EXPECT_TRUE(named) << "no diagnostics ERROR naming the malformed cloud";
  // And still detecting the person.
  int with = 0;
  for (int k = 0; k < 5; ++k)
  {
    const trolley_msgs::ObstacleArray* out = frame();
    with += out && !out->obstacles.empty() ? 1 : 0;
  }
  EXPECT_GE(with, 4);
}

TEST_F(ObstacleNodeTest, EmptyCloudsStopTheOutputWithAnErrorUntilGoodCloudsReturn)
{
  for (int k = 0; k < 3; ++k)  // start-up
    frame();
  ASSERT_NE(frame(), nullptr);
  auto empty = [](sensor_msgs::PointCloud2& c) {  // well formed, no returns
    c.width = 0;
    c.height = 1;
    c.row_step = 0;
    c.data.clear();
  };
  auto nan = [](sensor_msgs::PointCloud2& c) {  // organised, every return lost (NaN)
    const float q = std::numeric_limits<float>::quiet_NaN();
    for (std::size_t i = 0; i + 12 <= c.data.size(); i += c.point_step)
      for (int k = 0; k < 3; ++k)
        std::memcpy(&c.data[i + 4 * k], &q, 4);
  };
  // 1.5 s of blind leader scans, then of blind follower scans. Each dropped scan publishes the
  // diagnostics at once: the test waits for them, scan by scan.
  std::vector<double> blind;
  int expected = 0;
  for (int k = 0; k < 30; ++k)
  {
    blind.push_back(t_ + 0.1);
    if (k < 15)
      frame(k % 2 ? Tamper(empty) : Tamper(nan));
    else
      frame(nullptr, k % 2 ? Tamper(empty) : Tamper(nan));
    ++expected;
    ASSERT_TRUE(waitFor([&] { return sparse_clouds_ >= expected; })) << "scan " << k << " not reported as sparse";
    EXPECT_EQ(diag_level_, diagnostic_msgs::DiagnosticStatus::ERROR) << diag_message_;
    EXPECT_NE(diag_message_.find("LiDAR returned 0 of "), std::string::npos) << diag_message_;
    EXPECT_NE(diag_message_.find(k < 15 ? "'leader/lidar'" : "'follower/lidar'"), std::string::npos) << diag_message_;
  }
  // Good scans again: output resumes and the diagnostics recover (at their 1 s period).
  for (int k = 0; k < 3; ++k)
    ASSERT_NE(frame(), nullptr) << "output did not resume";
  for (int k = 0; k < 30 && diag_level_ == diagnostic_msgs::DiagnosticStatus::ERROR; ++k)
    frame();
  EXPECT_NE(diag_level_, diagnostic_msgs::DiagnosticStatus::ERROR) << diag_message_;
  for (double t : blind)
    EXPECT_FALSE(receivedAt(t)) << "an ObstacleArray for a blind scan at " << t;
}

/// Loads a second detector into the manager with `params` in its namespace; returns whether it loaded.
bool loadWith(const std::string& name, const std::vector<std::pair<std::string, XmlRpc::XmlRpcValue>>& params)
{
  for (auto [key, value] : params)
    ros::param::set("/" + name + "/" + key, value);
  nodelet::NodeletLoad srv;
  srv.request.name = "/" + name;
  srv.request.type = "trolley_obstacle_detect/ObstacleDetectNodelet";
  EXPECT_TRUE(ros::service::waitForService("/trolley_manager/load_nodelet", ros::Duration(10.0)));
  // A failed onInit fails the call (or answers success = false).
  return ros::service::call("/trolley_manager/load_nodelet", srv) && srv.response.success;
}

TEST_F(ObstacleNodeTest, BadParametersFailTheLoad)
{
  // Non-numeric and NaN values, a wrong type, and a value validate() rejects: each fails onInit.
  EXPECT_FALSE(loadWith("bad_detect_text", { { "min_range", XmlRpc::XmlRpcValue("abc") } }));
  EXPECT_FALSE(loadWith("bad_detect_nan", { { "min_valid_fraction", XmlRpc::XmlRpcValue(std::nan("")) } }));
  EXPECT_FALSE(loadWith("bad_detect_tracker", { { "tracker/confirm_hits", XmlRpc::XmlRpcValue(2.5) } }));
  EXPECT_FALSE(loadWith("bad_detect_timing", { { "primary_timeout", XmlRpc::XmlRpcValue(0.0) } }));
  EXPECT_FALSE(loadWith("bad_detect_bool", { { "use_follower", XmlRpc::XmlRpcValue(1) } }));
  // The same load with good values succeeds (it is unloaded again).
  ASSERT_TRUE(loadWith("good_detect", { { "min_range", XmlRpc::XmlRpcValue(0.4) } }));
  nodelet::NodeletUnload unload;
  unload.request.name = "/good_detect";
  EXPECT_TRUE(ros::service::call("/trolley_manager/unload_nodelet", unload) && unload.response.success);
  // The running detector is untouched.
  frame();
  EXPECT_NE(frame(), nullptr);
}
}  // namespace

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "obstacle_node_test");
  return RUN_ALL_TESTS();
}
