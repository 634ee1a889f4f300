/// rostest of the marker nodelet on sim time: this node drives /clock, publishes synthetic OS1-128
/// frames on /follower/lidar/points and checks /trolley/marker (within 1 cm, right frame and
/// stamp) and that a frame without the marker publishes nothing (counted through /diagnostics).

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <gtest/gtest.h>
#include <nodelet/NodeletLoad.h>
#include <nodelet/NodeletUnload.h>
#include <ros/ros.h>
#include <ros/callback_queue.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/PointCloud2.h>
#include <trolley_msgs/AssemblyState.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "trolley_marker_detect/synthetic_os1.h"

namespace tmd = trolley_marker_detect;

namespace
{
constexpr double kPosTol = 0.01;       ///< [m]
constexpr double kWallTimeout = 20.0;  ///< safety net only; every wait ends on a message [s]

class MarkerNodeTest : public ::testing::Test
{
protected:
  void SetUp() override
  {
    clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10);
    cloud_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("/follower/lidar/points", 2);
    marker_sub_ = nh_.subscribe("/trolley/marker", 10, &MarkerNodeTest::onMarker, this);
    diag_sub_ = nh_.subscribe("/diagnostics", 10, &MarkerNodeTest::onDiag, this);
    state_pub_ = nh_.advertise<trolley_msgs::AssemblyState>("/trolley/state", 2);
    setClock(next_t_);
    ASSERT_TRUE(waitFor([this] {
      return cloud_pub_.getNumSubscribers() > 0 && state_pub_.getNumSubscribers() > 0 &&
             marker_sub_.getNumPublishers() > 0;
    })) << "marker nodelet did not connect";
  }

  void TearDown() override { next_t_ = now_ + 10.0; }

  void setClock(double t)
  {
    now_ = t;
    rosgraph_msgs::Clock c;
    c.clock = ros::Time(t);
    clock_pub_.publish(c);
  }

  template <typename Pred>
  bool waitFor(Pred done, double clock_step = 0.0)
  {
    const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(kWallTimeout);
    while (ros::ok() && ros::WallTime::now() < deadline)
    {
      if (done())
        return true;
      if (clock_step > 0.0)
        setClock(now_ + clock_step);
      else
        setClock(now_);
      ros::getGlobalCallbackQueue()->callAvailable(ros::WallDuration(0.02));
    }
    return done();
  }

  void publishFrame(const tmd::Scenario& sc, uint32_t seed, double stamp,
                    const std::function<void(sensor_msgs::PointCloud2&)>& tamper = nullptr)
  {
    std::mt19937 rng(seed);
    const tmd::SyntheticFrame f = tmd::renderOs1(sc.scene, tmd::Os1Config(), rng);
    sensor_msgs::PointCloud2 msg;
    msg.header.stamp = ros::Time(stamp);
    msg.header.frame_id = "follower/lidar";
    msg.width = f.width;
    msg.height = f.height;
    msg.point_step = f.point_step;
    msg.row_step = f.row_step;
    msg.is_bigendian = false;
    msg.is_dense = false;
    for (const trolley::CloudField& fd : f.fields)
    {
      sensor_msgs::PointField pf;
      pf.name = fd.name;
      pf.offset = fd.offset;
      pf.datatype = fd.datatype;
      pf.count = fd.count;
      msg.fields.push_back(pf);
    }
    msg.data = f.data;
    if (tamper)
      tamper(msg);
    setClock(stamp);
    cloud_pub_.publish(msg);
  }

  void onMarker(const geometry_msgs::PoseWithCovarianceStamped& m) { markers_.push_back(m); }

  void onDiag(const diagnostic_msgs::DiagnosticArray& a)
  {
    for (const auto& s : a.status)
      if (s.name.find("marker detection") != std::string::npos)
      {
        level_ = s.level;
        message_ = s.message;
        for (const auto& kv : s.values)
        {
          if (kv.key == "malformed clouds")
            malformed_ = std::stoi(kv.value);
          if (kv.key == "sparse clouds")
            sparse_ = std::stoi(kv.value);
          if (kv.key == "frames")
            frames_ = std::stoi(kv.value);
          if (kv.key == "misses")
            misses_ = std::stoi(kv.value);
          if (kv.key == "prediction")
            prediction_ = kv.value;
        }
      }
  }

  static tmd::Scenario scenario(bool marker, double range, double bearing, uint32_t seed)
  {
    tmd::ScenarioOptions o;
    o.marker = marker;
    o.marker_range = range;
    o.marker_bearing = bearing;
    return tmd::makeScenario(o, seed);
  }

  ros::NodeHandle nh_;
  /// An EKF state whose leader lies at (x, y) in the follower frame (follower at (1, 2), yaw 0.5).
  void publishState(double x, double y, double stamp)
  {
    trolley_msgs::AssemblyState st;
    st.header.stamp = ros::Time(stamp);
    st.header.frame_id = "map";
    st.follower.x = 1.0;
    st.follower.y = 2.0;
    st.follower.theta = 0.5;
    const double c = std::cos(0.5), s = std::sin(0.5);
    st.leader.x = 1.0 + c * x - s * y;
    st.leader.y = 2.0 + s * x + c * y;
    st.valid = true;
    state_pub_.publish(st);
  }

  ros::Publisher clock_pub_, cloud_pub_, state_pub_;
  ros::Subscriber marker_sub_, diag_sub_;
  std::vector<geometry_msgs::PoseWithCovarianceStamped> markers_;
  int frames_{ -1 };
  int misses_{ -1 };
  std::string prediction_;
  int level_{ -1 };
  std::string message_;
  int malformed_{ -1 }, sparse_{ -1 };
  double now_{ 0.0 };
  static inline double next_t_ = 100.0;  ///< sim time keeps running across the tests (no jump back)
};

TEST_F(MarkerNodeTest, PublishesMarkerAndNothingWithoutIt)
{
  // The assembly in the test has 3 trolleys: l = 1.5929 m.
  const double l = 1.5929;

  // 1. A frame with the marker.
  const auto a = scenario(true, l + 0.01, 0.3, 11u);
  publishFrame(a, 12u, 100.1);
  ASSERT_TRUE(waitFor([this] { return markers_.size() >= 1; })) << "no /trolley/marker for a frame with the marker";
  const auto& m = markers_[0];
  EXPECT_EQ(m.header.frame_id, "follower/base_link");
  EXPECT_NEAR(m.header.stamp.toSec(), 100.1, 1e-6);
  EXPECT_NEAR(m.pose.pose.position.x, a.marker_x, kPosTol);
  EXPECT_NEAR(m.pose.pose.position.y, a.marker_y, kPosTol);
  EXPECT_DOUBLE_EQ(m.pose.pose.position.z, 0.0);
  EXPECT_DOUBLE_EQ(m.pose.pose.orientation.w, 1.0);
  EXPECT_GT(m.pose.covariance[0], 0.0);
  EXPECT_GT(m.pose.covariance[7], 0.0);
  EXPECT_LT(m.pose.covariance[0], 1e-3);

  // 2. A frame with decoys but no marker: processed (diagnostics count it) and nothing published.
  const auto b = scenario(false, l, 0.0, 21u);
  publishFrame(b, 22u, 100.2);
  ASSERT_TRUE(waitFor([this] { return frames_ >= 2; }, 0.1)) << "diagnostics never counted the second frame";
  EXPECT_EQ(misses_, 1);
  EXPECT_EQ(markers_.size(), 1u) << "a marker was published for a frame without it";

  // 3. The marker again, elsewhere: the next message is for this frame.
  const auto c = scenario(true, l - 0.01, -0.5, 31u);
  const double t3 = now_ + 0.1;
  publishFrame(c, 32u, t3);
  ASSERT_TRUE(waitFor([this] { return markers_.size() >= 2; }));
  EXPECT_NEAR(markers_[1].header.stamp.toSec(), t3, 1e-6);
  EXPECT_NEAR(markers_[1].pose.pose.position.x, c.marker_x, kPosTol);
  EXPECT_NEAR(markers_[1].pose.pose.position.y, c.marker_y, kPosTol);

  // 4. With an EKF prediction far from the marker the candidate is gated out (every state
  //    published here is far and within prediction_timeout, whichever the nodelet saw last) ...
  const auto d = scenario(true, l, 0.2, 41u);
  double t4 = now_ + 0.1;
  ASSERT_TRUE(waitFor(
      [&] {
        publishState(d.marker_x - 0.8, d.marker_y + 0.8, now_);
        return prediction_ == "from /trolley/state";
      },
      0.1))
      << "the nodelet never used /trolley/state";
  t4 = now_ + 0.01;
  publishState(d.marker_x - 0.8, d.marker_y + 0.8, t4);
  const int frames_before = frames_;
  publishFrame(d, 42u, t4);
  ASSERT_TRUE(waitFor([&] { return frames_ >= frames_before + 1; }, 0.1));
  EXPECT_EQ(markers_.size(), 2u) << "published a marker far from the prediction";

  // 5. ... and published again once that state is stale (prediction_timeout is 5 s in this test)
  //    with a new state near the marker: either way the marker must be published.
  const double t5 = t4 + 6.0;
  publishState(d.marker_x + 0.05, d.marker_y - 0.05, t5);
  publishFrame(d, 43u, t5);
  ASSERT_TRUE(waitFor([this] { return markers_.size() >= 3; }));
  EXPECT_NEAR(markers_[2].header.stamp.toSec(), t5, 1e-6);
  EXPECT_NEAR(markers_[2].pose.pose.position.x, d.marker_x, kPosTol);
  EXPECT_NEAR(markers_[2].pose.pose.position.y, d.marker_y, kPosTol);
}
TEST_F(MarkerNodeTest, BlindAndMalformedCloudsGiveNoMarkerAndAnError)
{
  const double l = 1.5929;
  const auto a = scenario(true, l, 0.1, 51u);
  // A good frame first (and the counters' baseline).
  publishFrame(a, 52u, now_ + 0.1);
  ASSERT_TRUE(waitFor([this] { return markers_.size() >= 1; }));
  ASSERT_TRUE(waitFor([this] { return sparse_ >= 0 && malformed_ >= 0; }, 0.1)) << "no diagnostics";
  const int sparse0 = sparse_, malformed0 = malformed_;
  const std::size_t markers0 = markers_.size();

  // The follower's LiDAR lost its returns: an empty, well-formed cloud, then an all-NaN frame
  // with the marker in view of the rays that are gone. No marker, ERROR at once.
  publishFrame(a, 53u, now_ + 0.1, [](sensor_msgs::PointCloud2& c) {
    c.width = 0;
    c.height = 1;
    c.row_step = 0;
    c.data.clear();
  });
  ASSERT_TRUE(waitFor([&] { return sparse_ >= sparse0 + 1; })) << "the empty cloud was not reported";
  EXPECT_EQ(level_, diagnostic_msgs::DiagnosticStatus::ERROR) << message_;
  EXPECT_NE(message_.find("LiDAR returned 0 of 0 points"), std::string::npos) << message_;
  publishFrame(a, 54u, now_ + 0.1, [](sensor_msgs::PointCloud2& c) {
    const float q = std::numeric_limits<float>::quiet_NaN();
    for (std::size_t i = 0; i + 12 <= c.data.size(); i += c.point_step)
      for (int k = 0; k < 3; ++k)
        std::memcpy(&c.data[i + 4 * k], &q, 4);
  });
  ASSERT_TRUE(waitFor([&] { return sparse_ >= sparse0 + 2; })) << "the all-NaN cloud was not reported";
  EXPECT_EQ(level_, diagnostic_msgs::DiagnosticStatus::ERROR) << message_;
  EXPECT_NE(message_.find("LiDAR returned 0 of 131072 points"), std::string::npos) << message_;

  // A malformed cloud (huge width over the buffer of one frame): dropped, counted, ERROR.
  publishFrame(a, 55u, now_ + 0.1, [](sensor_msgs::PointCloud2& c) { c.width = 1000000; });
  ASSERT_TRUE(waitFor([&] { return malformed_ >= malformed0 + 1; })) << "the malformed cloud was not reported";
  EXPECT_EQ(level_, diagnostic_msgs::DiagnosticStatus::ERROR) << message_;
  EXPECT_NE(message_.find("malformed cloud: row_step"), std::string::npos) << message_;
  EXPECT_EQ(markers_.size(), markers0) << "a marker was published for a blind or malformed cloud";

  // Good frames again: the marker is measured and the diagnostics recover.
  const double t = now_ + 0.1;
  publishFrame(a, 56u, t);
  ASSERT_TRUE(waitFor([&] { return markers_.size() >= markers0 + 1; })) << "no marker after good clouds returned";
  EXPECT_NEAR(markers_.back().header.stamp.toSec(), t, 1e-6);
  EXPECT_NEAR(markers_.back().pose.pose.position.x, a.marker_x, kPosTol);
  // (a LiDAR at 10 Hz until the 1 s diagnostics report OK)
  for (uint32_t k = 0; k < 30 && level_ != diagnostic_msgs::DiagnosticStatus::OK; ++k)
  {
    const std::size_t n = markers_.size();
    publishFrame(a, 57u + k, now_ + 0.1);
    ASSERT_TRUE(waitFor([&] { return markers_.size() > n; }));
  }
  EXPECT_EQ(level_, diagnostic_msgs::DiagnosticStatus::OK) << message_;
}

/// Loads a second marker detector with `params` in its namespace; returns whether it loaded.
bool loadWith(const std::string& name, const std::vector<std::pair<std::string, XmlRpc::XmlRpcValue>>& params)
{
  for (auto [key, value] : params)
    ros::param::set("/" + name + "/" + key, value);
  nodelet::NodeletLoad srv;
  srv.request.name = "/" + name;
  srv.request.type = "trolley_marker_detect/MarkerDetectNodelet";
  EXPECT_TRUE(ros::service::waitForService("/marker_test_manager/load_nodelet", ros::Duration(10.0)));
  return ros::service::call("/marker_test_manager/load_nodelet", srv) && srv.response.success;
}

TEST_F(MarkerNodeTest, BadParametersFailTheLoad)
{
  EXPECT_FALSE(loadWith("bad_marker_text", { { "cluster_tolerance", XmlRpc::XmlRpcValue("abc") } }));
  EXPECT_FALSE(loadWith("bad_marker_nan", { { "prediction_timeout", XmlRpc::XmlRpcValue(std::nan("")) } }));
  EXPECT_FALSE(loadWith("bad_marker_radius", { { "radius", XmlRpc::XmlRpcValue(std::nan("")) } }));
  EXPECT_FALSE(loadWith("bad_marker_int", { { "min_valid_points", XmlRpc::XmlRpcValue(10.5) } }));
  EXPECT_FALSE(loadWith("bad_marker_fraction", { { "min_valid_fraction", XmlRpc::XmlRpcValue(2.0) } }));
  // The same load with good values succeeds (it is unloaded again).
  ASSERT_TRUE(loadWith("good_marker", { { "cluster_tolerance", XmlRpc::XmlRpcValue(0.08) } }));
  nodelet::NodeletUnload unload;
  unload.request.name = "/good_marker";
  EXPECT_TRUE(ros::service::call("/marker_test_manager/unload_nodelet", unload) && unload.response.success);
}
}  // namespace

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "marker_detect_node_test");
  ros::NodeHandle nh;
  const int result = RUN_ALL_TESTS();
  ros::shutdown();
  return result;
}
