// build_map on bad bags: a clear error naming what is missing, a non-zero exit, no map written.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include <rosbag/bag.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_msgs/TFMessage.h>

namespace
{
std::string dir()
{
  return ::testing::TempDir();
}

/// Runs build_map on `bag`; returns the exit status and its stderr in `err`.
int run(const std::string& bag, const std::string& out, std::string& err)
{
  const std::string log = dir() + "build_map_test.log";
  const std::string cmd = std::string(BUILD_MAP_BIN) + " " + bag + " --robot leader --out " + out +
                          " --no-progress > /dev/null 2> " + log;
  const int rc = std::system(cmd.c_str());
  std::ifstream f(log);
  std::stringstream ss;
  ss << f.rdbuf();
  err = ss.str();
  return rc;
}
bool exists(const std::string& p)
{
  return std::ifstream(p).good();
}

geometry_msgs::TransformStamped odomTf(double t, double x)
{
  geometry_msgs::TransformStamped tf;
  tf.header.stamp = ros::Time(1.0 + t);
  tf.header.frame_id = "leader/odom";
  tf.child_frame_id = "leader/base_link";
  tf.transform.translation.x = x;
  tf.transform.rotation.w = 1.0;
  return tf;
}
sensor_msgs::PointCloud2 cloud(double t, bool malformed)
{
  sensor_msgs::PointCloud2 c;
  c.header.stamp = ros::Time(1.0 + t);
  c.header.frame_id = "leader/lidar";
  for (int k = 0; k < 3; ++k)
  {
    sensor_msgs::PointField f;
    f.name = std::string(1, static_cast<char>('x' + k));
    f.offset = 4 * k;
    f.datatype = sensor_msgs::PointField::FLOAT32;
    f.count = 1;
    c.fields.push_back(f);
  }
  c.point_step = 12;
  c.height = 1;
  c.width = 1000;
  c.row_step = 12000;
  c.data.resize(malformed ? 100 : 12000);  // malformed: far shorter than width x point_step
  return c;
}
}  // namespace

TEST(BuildMapInput, EmptyBag)
{
  const std::string bag = dir() + "empty.bag", out = dir() + "empty_map";
  {
    rosbag::Bag b(bag, rosbag::bagmode::Write);
  }
  std::string err;
  EXPECT_NE(run(bag, out, err), 0);
  EXPECT_NE(err.find("no odometry"), std::string::npos) << err;
  EXPECT_FALSE(exists(out + ".yaml"));
}

TEST(BuildMapInput, NoLidarTopic)
{
  const std::string bag = dir() + "nolidar.bag", out = dir() + "nolidar_map";
  {
    rosbag::Bag b(bag, rosbag::bagmode::Write);
    for (int i = 0; i < 100; ++i)
    {
      tf2_msgs::TFMessage m;
      m.transforms.push_back(odomTf(0.1 * i, 0.05 * i));
      b.write("/tf", ros::Time(1.0 + 0.1 * i), m);
    }
  }
  std::string err;
  EXPECT_NE(run(bag, out, err), 0);
  EXPECT_NE(err.find("/leader/lidar/points"), std::string::npos) << err;
  EXPECT_FALSE(exists(out + ".yaml"));
}

TEST(BuildMapInput, MalformedCloudsAndTimeBackwards)
{
  const std::string bag = dir() + "malformed.bag", out = dir() + "malformed_map";
  {
    rosbag::Bag b(bag, rosbag::bagmode::Write);
    for (int i = 0; i < 100; ++i)
    {
      tf2_msgs::TFMessage m;
      m.transforms.push_back(odomTf(0.1 * i, 0.05 * i));
      b.write("/tf", ros::Time(1.0 + 0.1 * i), m);
      b.write("/leader/lidar/points", ros::Time(1.0 + 0.1 * i), cloud(0.1 * i, true));
    }
  }
  std::string err;
  EXPECT_NE(run(bag, out, err), 0);
  EXPECT_NE(err.find("malformed"), std::string::npos) << err;
  EXPECT_FALSE(exists(out + ".yaml"));

  const std::string back = dir() + "backwards.bag";
  {
    rosbag::Bag b(back, rosbag::bagmode::Write);
    for (int i = 0; i < 100; ++i)
    {
      tf2_msgs::TFMessage m;
      m.transforms.push_back(odomTf(i == 50 ? 1.0 : 0.1 * i, 0.05 * i));
      b.write("/tf", ros::Time(1.0 + 0.1 * i), m);
    }
  }
  EXPECT_NE(run(back, out, err), 0);
  EXPECT_NE(err.find("time goes backwards"), std::string::npos) << err;
}

TEST(BuildMapInput, RobotThatNeverMoves)
{
  const std::string bag = dir() + "still.bag", out = dir() + "still_map";
  {
    rosbag::Bag b(bag, rosbag::bagmode::Write);
    for (int i = 0; i < 50; ++i)
    {
      tf2_msgs::TFMessage m;
      m.transforms.push_back(odomTf(0.1 * i, 0.0));
      b.write("/tf", ros::Time(1.0 + 0.1 * i), m);
      b.write("/leader/lidar/points", ros::Time(1.0 + 0.1 * i), cloud(0.1 * i, false));
    }
  }
  std::string err;
  EXPECT_NE(run(bag, out, err), 0);
  EXPECT_NE(err.find("never moves"), std::string::npos) << err;
  EXPECT_FALSE(exists(out + ".yaml"));
}
