// build_map's input side: the robot's odometry and LiDAR read from a rosbag (ROS message types
// and rosbag only; the algorithm is in the core).
#ifndef TROLLEY_MAPPING_BAG_INPUT_H
#define TROLLEY_MAPPING_BAG_INPUT_H

#include <functional>
#include <string>
#include <vector>

#include <rosbag/bag.h>

#include "trolley_mapping/mapping_params.h"
#include "trolley_mapping/odometry_buffer.h"

namespace trolley_mapping
{

/// A fatal input problem: what() names the topic or frame and what is wrong.
class InputError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

struct BagTopics
{
  std::string robot{ "leader" };
  std::string cloud;            ///< PointCloud2 topic (default /<robot>/lidar/points)
  std::string scan;             ///< LaserScan topic (default /<robot>/scan; used when no cloud topic is in the bag)
  std::string odom;             ///< nav_msgs/Odometry topic (default /<robot>/odom; used when tf has no odometry)
  bool odom_explicit{ false };  ///< --odom-topic given: that topic, not tf
  std::string truth;            ///< nav_msgs/Odometry truth for evaluation (empty: none)
  std::string odom_frame;       ///< default <robot>/odom
  std::string base_frame;       ///< default <robot>/base_link
  void fillDefaults();
};

/// Counts of pass 2.
struct ScanCounts
{
  long messages{ 0 };
  long malformed{ 0 };      ///< the cloud's layout cannot be read
  long too_few{ 0 };        ///< blind LiDAR (cloud_layout coverage) or nothing in the height band
  long no_odometry{ 0 };    ///< outside the odometry's time span
  long not_key{ 0 };        ///< not read: `want` said the mapper would drop it (not a key scan)
  long used{ 0 };           ///< handed to the mapper
  std::string first_error;  ///< the first malformed cloud's message
};

/// Pass 1: the odometry (tf first, else the Odometry topic). Throws InputError when there is none
/// or time goes backwards. `source` receives a description ("tf leader/odom -> leader/base_link").
OdometryBuffer readOdometry(rosbag::Bag& bag, const BagTopics& t, std::string& source);

/// The truth poses of topic t.truth with their times (empty when the topic is not given or absent).
void readTruth(rosbag::Bag& bag, const BagTopics& t, std::vector<double>& times, std::vector<Pose2>& poses);

/// The LiDAR's mount in the base frame (x, y, z, yaw) from /tf_static (base frame -> the scans'
/// frame), else from the parameters. `source` says which.
void lidarMount(rosbag::Bag& bag, const BagTopics& t, const ScanInputParams& in, double mount[4], std::string& source);

/// Pass 2: every LiDAR message as a 2D scan in the base frame with its odometry pose.
/// `scan_cb(time, odom, points)`; `progress(done, total)`; `want(time, odom)` (may be empty): false
/// skips the message before its cloud is converted (the mapper would drop it: with 128 rings the
/// conversion is most of the cost). Throws InputError when the bag has neither the cloud nor the
/// scan topic, or when scan time goes backwards.
ScanCounts readScans(rosbag::Bag& bag, const BagTopics& t, const ScanInputParams& in, const double mount[4],
                     const OdometryBuffer& odom,
                     const std::function<void(double, const Pose2&, const Points2&)>& scan_cb,
                     const std::function<void(long, long)>& progress, std::string& topic_used,
                     const std::function<bool(double, const Pose2&)>& want = {});

}  // namespace trolley_mapping

#endif
