// rostest: the published /map, /map_metadata and /static_map match trolley::loadMap() of the
// same file; a second map server on a bad file fails to load (spawn_nodelet records the reason).

#include <gtest/gtest.h>
#include <nav_msgs/GetMap.h>
#include <nav_msgs/MapMetaData.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nodelet/NodeletList.h>
#include <ros/ros.h>
#include <tf2/utils.h>

#include <algorithm>
#include <string>

#include "trolley_map_server/map_loader.h"

namespace
{

const ros::Duration kWait(30.0);  // generous bound for start-up on a loaded machine

std::string mapFile()
{
  std::string f;
  ros::NodeHandle("~").getParam("map_file", f);
  return f;
}

void expectInfoMatches(const nav_msgs::MapMetaData& info, const trolley::Grid& g)
{
  EXPECT_EQ(info.width, static_cast<uint32_t>(g.width));
  EXPECT_EQ(info.height, static_cast<uint32_t>(g.height));
  EXPECT_FLOAT_EQ(info.resolution, static_cast<float>(g.resolution));
  EXPECT_DOUBLE_EQ(info.origin.position.x, g.origin_x);
  EXPECT_DOUBLE_EQ(info.origin.position.y, g.origin_y);
  EXPECT_NEAR(tf2::getYaw(info.origin.orientation), g.origin_yaw, 1e-9);
}

TEST(MapServer, PublishedMapMatchesFile)
{
  ros::NodeHandle nh;
  const std::string file = mapFile();
  ASSERT_FALSE(file.empty());
  const trolley::Grid g = trolley::loadMap(file);
  const auto msg = ros::topic::waitForMessage<nav_msgs::OccupancyGrid>("/map", nh, kWait);
  ASSERT_TRUE(msg != nullptr) << "no /map within " << kWait.toSec() << " s";
  EXPECT_EQ(msg->header.frame_id, "map");
  expectInfoMatches(msg->info, g);
  ASSERT_EQ(msg->data.size(), g.data.size());
  EXPECT_TRUE(msg->data == g.data) << "cell values differ from the file";
  // the file's first image row (top of the map) is the message's last row: the narrow space has
  // its wall there and free space one wall-thickness below
  const std::size_t w = msg->info.width;
  const std::size_t top = (msg->info.height - 1) * w;
  EXPECT_EQ(msg->data[top + w / 2], 100);
  EXPECT_GT(std::count(msg->data.begin(), msg->data.end(), 0), 0);
}

TEST(MapServer, MapIsLatchedAndMetadataPublished)
{
  ros::NodeHandle nh;
  const trolley::Grid g = trolley::loadMap(mapFile());
  // A second, later subscription still receives the map published once at start-up: latched.
  const auto first = ros::topic::waitForMessage<nav_msgs::OccupancyGrid>("/map", nh, kWait);
  ASSERT_TRUE(first != nullptr);
  const auto again = ros::topic::waitForMessage<nav_msgs::OccupancyGrid>("/map", nh, kWait);
  ASSERT_TRUE(again != nullptr);
  EXPECT_EQ(again->header.stamp, first->header.stamp);
  const auto meta = ros::topic::waitForMessage<nav_msgs::MapMetaData>("/map_metadata", nh, kWait);
  ASSERT_TRUE(meta != nullptr);
  expectInfoMatches(*meta, g);
  EXPECT_EQ(meta->map_load_time, first->info.map_load_time);
}

TEST(MapServer, StaticMapService)
{
  ASSERT_TRUE(ros::service::waitForService("/static_map", kWait));
  nav_msgs::GetMap srv;
  ASSERT_TRUE(ros::service::call("/static_map", srv));
  const trolley::Grid g = trolley::loadMap(mapFile());
  expectInfoMatches(srv.response.map.info, g);
  EXPECT_TRUE(srv.response.map.data == g.data);
}

TEST(MapServer, BadFileFailsTheLoadWithTheReason)
{
  ros::NodeHandle pnh("~");
  std::string manager;
  pnh.param<std::string>("manager", manager, "/map_test_manager");
  // spawn_nodelet records the manager's reason when load_nodelet fails (bounded by the time limit)
  const std::string key = "/trolley/startup/failures/bad/bad_map_server/reason";
  std::string reason;
  for (int attempt = 0; attempt < 300 && !ros::param::get(key, reason) && ros::ok(); ++attempt)
    ros::WallDuration(0.1).sleep();
  ASSERT_FALSE(reason.empty()) << "no " << key << ": the bad map server was loaded (or its spawner hung)";
  EXPECT_NE(reason.find("failed to start"), std::string::npos) << reason;
  EXPECT_NE(reason.find("bad_mode.yaml"), std::string::npos) << reason;
  EXPECT_NE(reason.find("'mode'"), std::string::npos) << reason;
  // not in the manager, nothing advertised; the good one is unaffected
  nodelet::NodeletList srv;
  ASSERT_TRUE(ros::service::waitForService(manager + "/list", kWait));
  ASSERT_TRUE(ros::service::call(manager + "/list", srv));
  const auto& n = srv.response.nodelets;
  EXPECT_TRUE(std::find(n.begin(), n.end(), "/bad/bad_map_server") == n.end());
  ASSERT_TRUE(ros::topic::waitForMessage<nav_msgs::OccupancyGrid>("/map", kWait) != nullptr);
  ros::master::V_TopicInfo topics;
  ASSERT_TRUE(ros::master::getTopics(topics));
  for (const auto& t : topics)
    EXPECT_NE(t.name, "/bad/map") << "the bad map server must not publish";
  EXPECT_FALSE(ros::service::exists("/bad/static_map", false));
}

}  // namespace

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_map_server_ros");
  ros::AsyncSpinner spinner(1);
  spinner.start();
  return RUN_ALL_TESTS();
}
