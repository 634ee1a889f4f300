// sim_mapping_drive SCENARIO.yaml --out RUN.bag [--maps DIR] [--rings N]
// Drives one robot (no trolleys) along the scenario's mapping route through trolley_sim's world with
// its people, and records what a real mapping drive records: /<robot>/lidar/points (PointCloud2 in
// the simulator's layout: x y z intensity FLOAT32, ring UINT16), tf <robot>/odom -> <robot>/base_link
// and /<robot>/odom (drifting wheel odometry), tf_static base_link -> lidar, and the truth on
// /<robot>/ground_truth (nav_msgs/Odometry in map, for evaluation only).
#include <cstdio>
#include <cstring>
#include <string>

#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_msgs/TFMessage.h>

#include "trolley_mapping/mapping_drive.h"

using namespace trolley_mapping;

namespace
{
ros::Time stamp(double t)
{
  return ros::Time(1.0 + t);
}

geometry_msgs::Quaternion yawQuat(double yaw)
{
  geometry_msgs::Quaternion q;
  q.z = std::sin(0.5 * yaw);
  q.w = std::cos(0.5 * yaw);
  return q;
}

geometry_msgs::TransformStamped tfOf(double t, const std::string& parent, const std::string& child, double x, double y,
                                     double z, double yaw)
{
  geometry_msgs::TransformStamped tf;
  tf.header.stamp = stamp(t);
  tf.header.frame_id = parent;
  tf.child_frame_id = child;
  tf.transform.translation.x = x;
  tf.transform.translation.y = y;
  tf.transform.translation.z = z;
  tf.transform.rotation = yawQuat(yaw);
  return tf;
}

void usage()
{
  std::fprintf(stderr, "usage: sim_mapping_drive SCENARIO.yaml --out RUN.bag [--maps DIR] [--rings N]\n");
}
}  // namespace

int main(int argc, char** argv)
{
  std::string scenario, out, maps = TROLLEY_MAPPING_MAPS_DIR;
  int rings = 0;
  for (int i = 1; i < argc; ++i)
  {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc)
      out = argv[++i];
    else if (a == "--maps" && i + 1 < argc)
      maps = argv[++i];
    else if (a == "--rings" && i + 1 < argc)
      rings = std::atoi(argv[++i]);
    else if (a == "-h" || a == "--help")
    {
      usage();
      return 0;
    }
    else if (scenario.empty() && a[0] != '-')
      scenario = a;
    else
    {
      std::fprintf(stderr, "sim_mapping_drive: unknown argument '%s'\n", a.c_str());
      usage();
      return 2;
    }
  }
  if (scenario.empty() || out.empty())
  {
    usage();
    return 2;
  }
  try
  {
    DriveParams p = loadDriveParams(scenario);
    if (rings > 0)
      p.lidar.rings = rings;
    const std::string r = p.robot;
    const std::string tmp = out + ".tmp";
    rosbag::Bag bag;
    bag.open(tmp, rosbag::bagmode::Write);
    tf2_msgs::TFMessage stat;
    stat.transforms.push_back(tfOf(0.0, r + "/base_link", r + "/lidar", p.lidar_x, 0.0, p.lidar_z, 0.0));
    bag.write("/tf_static", stamp(0.0), stat);
    DriveSink sink;
    sink.odometry = [&](double t, const Pose2& o, double v, double w) {
      tf2_msgs::TFMessage m;
      m.transforms.push_back(tfOf(t, r + "/odom", r + "/base_link", o.x, o.y, 0.0, o.yaw));
      bag.write("/tf", stamp(t), m);
      nav_msgs::Odometry od;
      od.header.stamp = stamp(t);
      od.header.frame_id = r + "/odom";
      od.child_frame_id = r + "/base_link";
      od.pose.pose.position.x = o.x;
      od.pose.pose.position.y = o.y;
      od.pose.pose.orientation = yawQuat(o.yaw);
      od.twist.twist.linear.x = v;
      od.twist.twist.angular.z = w;
      bag.write("/" + r + "/odom", stamp(t), od);
    };
    sink.truth = [&](double t, const Pose2& g) {
      nav_msgs::Odometry od;
      od.header.stamp = stamp(t);
      od.header.frame_id = "map";
      od.child_frame_id = r + "/base_link";
      od.pose.pose.position.x = g.x;
      od.pose.pose.position.y = g.y;
      od.pose.pose.orientation = yawQuat(g.yaw);
      bag.write("/" + r + "/ground_truth", stamp(t), od);
    };
    sink.cloud = [&](double t, const std::vector<trolley_sim::LidarPoint>& pts) {
      sensor_msgs::PointCloud2 c;
      c.header.stamp = stamp(t);
      c.header.frame_id = r + "/lidar";
      const char* names[5] = { "x", "y", "z", "intensity", "ring" };
      for (int k = 0; k < 5; ++k)
      {
        sensor_msgs::PointField f;
        f.name = names[k];
        f.offset = 4 * k;
        f.datatype = k < 4 ? sensor_msgs::PointField::FLOAT32 : sensor_msgs::PointField::UINT16;
        f.count = 1;
        c.fields.push_back(f);
      }
      c.point_step = 18;
      c.height = 1;
      c.width = static_cast<uint32_t>(pts.size());
      c.row_step = c.point_step * c.width;
      c.is_dense = true;
      c.data.resize(static_cast<std::size_t>(c.row_step));
      for (std::size_t i = 0; i < pts.size(); ++i)
      {
        uint8_t* d = c.data.data() + i * c.point_step;
        std::memcpy(d, &pts[i].x, 4);
        std::memcpy(d + 4, &pts[i].y, 4);
        std::memcpy(d + 8, &pts[i].z, 4);
        std::memcpy(d + 12, &pts[i].intensity, 4);
        std::memcpy(d + 16, &pts[i].ring, 2);
      }
      bag.write("/" + r + "/lidar/points", stamp(t), c);
    };
    const DriveSummary s = runDrive(scenario, maps, p, sink);
    bag.close();
    if (std::rename(tmp.c_str(), out.c_str()) != 0)
      throw std::runtime_error("cannot rename " + tmp + " to " + out);
    std::printf("{\"bag\": \"%s\", \"duration_s\": %.1f, \"distance_m\": %.1f, \"scans\": %ld, \"rings\": %d, "
                "\"route_completed\": %s, \"odom_end_error_m\": %.3f, \"odom_end_error_deg\": %.2f}\n",
                out.c_str(), s.duration, s.distance, s.scans, p.lidar.rings, s.completed ? "true" : "false",
                std::hypot(s.odom_end_error.x, s.odom_end_error.y), s.odom_end_error.yaw * 180.0 / M_PI);
    return s.completed ? 0 : 1;
  }
  catch (const std::exception& e)
  {
    std::fprintf(stderr, "sim_mapping_drive: %s\n", e.what());
    return 1;
  }
}
