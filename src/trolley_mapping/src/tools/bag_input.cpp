#include "bag_input.h"

#include <cmath>
#include <cstring>

#include <nav_msgs/Odometry.h>
#include <rosbag/view.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_msgs/TFMessage.h>

#include "trolley_common/cloud_layout.h"
#include "trolley_localization/scan2d.h"

namespace trolley_mapping
{
namespace loc = trolley::localization;
namespace
{
double yawOf(const geometry_msgs::Quaternion& q)
{
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}
std::string strip(const std::string& f)
{
  return !f.empty() && f[0] == '/' ? f.substr(1) : f;
}
bool hasTopic(rosbag::Bag& bag, const std::string& topic)
{
  rosbag::View v(bag, rosbag::TopicQuery(topic));
  return v.size() > 0;
}
}  // namespace

void BagTopics::fillDefaults()
{
  if (cloud.empty())
    cloud = "/" + robot + "/lidar/points";
  if (scan.empty())
    scan = "/" + robot + "/scan";
  if (odom.empty())
    odom = "/" + robot + "/odom";
  if (odom_frame.empty())
    odom_frame = robot + "/odom";
  if (base_frame.empty())
    base_frame = robot + "/base_link";
}

OdometryBuffer readOdometry(rosbag::Bag& bag, const BagTopics& t, std::string& source)
{
  OdometryBuffer buf;
  const auto add = [&](double time, const Pose2& p, const std::string& what) {
    if (buf.add(time, p) == OdometrySample::kBackwards)
      throw InputError(what + ": time goes backwards (" + std::to_string(time) + " s after " +
                       std::to_string(buf.end()) + " s); no map written");
  };
  if (!t.odom_explicit)
  {
    rosbag::View v(bag, rosbag::TopicQuery("/tf"));
    const std::string what = "tf " + t.odom_frame + " -> " + t.base_frame;
    for (const rosbag::MessageInstance& m : v)
    {
      const tf2_msgs::TFMessage::ConstPtr tf = m.instantiate<tf2_msgs::TFMessage>();
      if (!tf)
        continue;
      for (const geometry_msgs::TransformStamped& s : tf->transforms)
        if (strip(s.header.frame_id) == t.odom_frame && strip(s.child_frame_id) == t.base_frame)
          add(s.header.stamp.toSec(),
              { s.transform.translation.x, s.transform.translation.y, yawOf(s.transform.rotation) }, what);
    }
    if (!buf.empty())
    {
      source = what;
      return buf;
    }
  }
  rosbag::View v(bag, rosbag::TopicQuery(t.odom));
  for (const rosbag::MessageInstance& m : v)
  {
    const nav_msgs::Odometry::ConstPtr o = m.instantiate<nav_msgs::Odometry>();
    if (!o)
      throw InputError("topic " + t.odom + " is not nav_msgs/Odometry (it is " + m.getDataType() + ")");
    add(o->header.stamp.toSec(), { o->pose.pose.position.x, o->pose.pose.position.y, yawOf(o->pose.pose.orientation) },
        "topic " + t.odom);
  }
  if (buf.empty())
    throw InputError("no odometry in the bag: neither tf " + t.odom_frame + " -> " + t.base_frame + " on /tf nor " +
                     t.odom + " (nav_msgs/Odometry); give --odom-topic or --robot");
  source = "topic " + t.odom;
  return buf;
}

void readTruth(rosbag::Bag& bag, const BagTopics& t, std::vector<double>& times, std::vector<Pose2>& poses)
{
  if (t.truth.empty())
    return;
  rosbag::View v(bag, rosbag::TopicQuery(t.truth));
  for (const rosbag::MessageInstance& m : v)
  {
    const nav_msgs::Odometry::ConstPtr o = m.instantiate<nav_msgs::Odometry>();
    if (!o)
      continue;
    times.push_back(o->header.stamp.toSec());
    poses.push_back({ o->pose.pose.position.x, o->pose.pose.position.y, yawOf(o->pose.pose.orientation) });
  }
}

void lidarMount(rosbag::Bag& bag, const BagTopics& t, const ScanInputParams& in, double mount[4], std::string& source)
{
  mount[0] = in.lidar_x;
  mount[1] = in.lidar_y;
  mount[2] = in.lidar_z;
  mount[3] = in.lidar_yaw;
  source = "parameters scan/lidar_*";
  // The scans' frame.
  std::string frame;
  for (const std::string& topic : { t.cloud, t.scan })
  {
    rosbag::View v(bag, rosbag::TopicQuery(topic));
    for (const rosbag::MessageInstance& m : v)
    {
      if (const auto c = m.instantiate<sensor_msgs::PointCloud2>())
        frame = strip(c->header.frame_id);
      else if (const auto s = m.instantiate<sensor_msgs::LaserScan>())
        frame = strip(s->header.frame_id);
      break;
    }
    if (!frame.empty())
      break;
  }
  if (frame.empty() || frame == t.base_frame)
  {
    if (frame == t.base_frame)
    {
      mount[0] = mount[1] = mount[3] = 0.0;
      source = "the scans are in " + t.base_frame;
    }
    return;
  }
  rosbag::View v(bag, rosbag::TopicQuery("/tf_static"));
  for (const rosbag::MessageInstance& m : v)
  {
    const auto tf = m.instantiate<tf2_msgs::TFMessage>();
    if (!tf)
      continue;
    for (const geometry_msgs::TransformStamped& s : tf->transforms)
      if (strip(s.header.frame_id) == t.base_frame && strip(s.child_frame_id) == frame)
      {
        mount[0] = s.transform.translation.x;
        mount[1] = s.transform.translation.y;
        mount[2] = s.transform.translation.z;
        mount[3] = yawOf(s.transform.rotation);
        source = "/tf_static " + t.base_frame + " -> " + frame;
        return;
      }
  }
}

ScanCounts readScans(rosbag::Bag& bag, const BagTopics& t, const ScanInputParams& in, const double mount[4],
                     const OdometryBuffer& odom,
                     const std::function<void(double, const Pose2&, const Points2&)>& scan_cb,
                     const std::function<void(long, long)>& progress, std::string& topic_used,
                     const std::function<bool(double, const Pose2&)>& want)
{
  ScanCounts c;
  const bool cloud = hasTopic(bag, t.cloud);
  if (!cloud && !hasTopic(bag, t.scan))
    throw InputError("no LiDAR in the bag: neither " + t.cloud + " (sensor_msgs/PointCloud2) nor " + t.scan +
                     " (sensor_msgs/LaserScan); give --cloud-topic / --scan-topic or --robot");
  topic_used = cloud ? t.cloud : t.scan;
  const loc::ScanFilterParams filter = in.filter(mount[0], mount[1], mount[3], mount[2]);
  filter.validate();
  trolley::CloudCoverageParams coverage;
  coverage.min_valid_points = 50;
  coverage.min_valid_fraction = 0.0;
  rosbag::View v(bag, rosbag::TopicQuery(topic_used));
  const long total = static_cast<long>(v.size());
  double last = -1e300;
  loc::Scan2D scan;
  std::vector<uint8_t> packed;
  for (const rosbag::MessageInstance& m : v)
  {
    ++c.messages;
    if (progress)
      progress(c.messages, total);
    double stamp = 0.0;
    scan.clear();
    Points2 pts;
    Pose2 pose;
    bool ok = false;
    // Time order, odometry and `want` before the conversion.
    const auto skip = [&]() {
      if (stamp < last)
        throw InputError("topic " + topic_used + ": time goes backwards (" + std::to_string(stamp) + " s after " +
                         std::to_string(last) + " s); no map written");
      last = stamp;
      if (!odom.at(stamp, pose))
      {
        ++c.no_odometry;
        return true;
      }
      if (want && !want(stamp, pose))
      {
        ++c.not_key;
        return true;
      }
      return false;
    };
    if (cloud)
    {
      const auto msg = m.instantiate<sensor_msgs::PointCloud2>();
      if (!msg)
        throw InputError("topic " + topic_used + " is not sensor_msgs/PointCloud2 (it is " + m.getDataType() + ")");
      stamp = msg->header.stamp.toSec();
      if (skip())
        continue;
      const trolley::CloudLayout layout = trolley::layoutOf(*msg);
      const trolley::ScanCheck check = trolley::checkScan(msg->data.data(), layout, coverage,
                                                          { { { "ring" }, { trolley::kUint16 }, false } });
      if (check.status == trolley::ScanStatus::kMalformed)
      {
        if (c.first_error.empty())
          c.first_error = check.message;
        ++c.malformed;
        continue;
      }
      if (!check.ok())
      {
        ++c.too_few;
        continue;
      }
      // Rows padded beyond width * point_step: pack them so that one stride reads every point.
      const uint8_t* data = msg->data.data();
      const std::size_t row = static_cast<std::size_t>(msg->width) * msg->point_step;
      if (msg->height > 1 && msg->row_step != row)
      {
        packed.resize(row * msg->height);
        for (uint32_t r = 0; r < msg->height; ++r)
          std::memcpy(packed.data() + r * row, data + static_cast<std::size_t>(r) * msg->row_step, row);
        data = packed.data();
      }
      const auto off = [&](int i) {
        return layout.fields[static_cast<std::size_t>(check.layout.field_index[i])].offset;
      };
      loc::CloudView view;
      view.size = static_cast<std::size_t>(layout.points());
      view.x = reinterpret_cast<const float*>(data + off(0));
      view.y = reinterpret_cast<const float*>(data + off(1));
      view.z = reinterpret_cast<const float*>(data + off(2));
      view.stride = msg->point_step;
      if (check.layout.field_index[3] >= 0)
      {
        view.ring = reinterpret_cast<const uint16_t*>(data + off(3));
        view.ring_stride = msg->point_step;
      }
      ok = mergedScanFromCloud(view, filter, in.merge(), pts).ok();
    }
    else
    {
      const auto msg = m.instantiate<sensor_msgs::LaserScan>();
      if (!msg)
        throw InputError("topic " + topic_used + " is not sensor_msgs/LaserScan (it is " + m.getDataType() + ")");
      stamp = msg->header.stamp.toSec();
      if (skip())
        continue;
      if (!std::isfinite(msg->angle_min) || !std::isfinite(msg->angle_increment) || msg->ranges.empty())
      {
        ++c.malformed;
        if (c.first_error.empty())
          c.first_error = "LaserScan without ranges or with non-finite angles";
        continue;
      }
      ok = loc::scanFromRanges(msg->ranges, msg->angle_min, msg->angle_increment, msg->range_min, msg->range_max,
                               filter, scan)
               .ok();
      for (std::size_t i = 0; ok && i < scan.size(); ++i)
        if (scan.valid[i])
          pts.emplace_back(scan.points[i].x, scan.points[i].y);
    }
    if (!ok)
    {
      ++c.too_few;
      continue;
    }
    ++c.used;
    scan_cb(stamp, pose, pts);
  }
  return c;
}

}  // namespace trolley_mapping
