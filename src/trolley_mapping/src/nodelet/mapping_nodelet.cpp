// MappingNodelet: online mapping while a person drives the robot. Adapts only: the robot's cloud
// (or LaserScan) and the odometry from tf go into trolley_mapping::Mapper (the core); /map is
// published (latched) every publish_period, tf map -> <robot>/odom from the latest estimate, and
// the std_srvs/Trigger service ~save_map writes the map (map_server format) to ~save_path.
#include <memory>
#include <mutex>

#include <nav_msgs/OccupancyGrid.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_srvs/Trigger.h>
#include <tf2/utils.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>

#include "trolley_common/cloud_layout.h"
#include "trolley_common/ros_param_table.h"
#include "trolley_common/ros_params.h"
#include "trolley_mapping/map_writer.h"
#include "trolley_mapping/mapper.h"
#include "trolley_mapping/mapping_params.h"

namespace trolley_mapping
{
namespace loc = trolley::localization;

class MappingNodelet : public nodelet::Nodelet
{
  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    try
    {
      MappingConfig cfg{ params_, input_ };
      trolley::loadParams(pnh, mappingParamTable(), cfg);
      params_ = cfg.mapper;
      input_ = cfg.scan;
      trolley::readParam(pnh, "robot", robot_);
      trolley::readParam(pnh, "save_path", save_path_);
      trolley::readParam(pnh, "publish_period", publish_period_);
      params_.validate();
      input_.filter(input_.lidar_x, input_.lidar_y, input_.lidar_yaw, input_.lidar_z).validate();
      input_.merge().validate();
      if (!(publish_period_ > 0.0))
        throw std::invalid_argument("mapping parameter 'publish_period' must be > 0");
      if (save_path_.empty())
        throw std::invalid_argument("mapping parameter 'save_path' must name the map to write (without extension)");
    }
    catch (const std::exception& e)
    {
      NODELET_FATAL("trolley_mapping: invalid configuration: %s", e.what());
      throw;
    }
    mapper_ = std::make_unique<Mapper>(params_);
    odom_frame_ = robot_ + "/odom";
    base_frame_ = robot_ + "/base_link";
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(tf_buffer_);
    map_pub_ = nh.advertise<nav_msgs::OccupancyGrid>("map", 1, true);
    cloud_sub_ = nh.subscribe("/" + robot_ + "/lidar/points", 2, &MappingNodelet::cloud, this);
    scan_sub_ = nh.subscribe("/" + robot_ + "/scan", 2, &MappingNodelet::laser, this);
    save_srv_ = pnh.advertiseService("save_map", &MappingNodelet::save, this);
    timer_ = nh.createTimer(ros::Duration(publish_period_), &MappingNodelet::publish, this);
    NODELET_INFO("trolley_mapping: mapping %s at %.3f m, ~save_map writes %s.yaml/.pgm", robot_.c_str(),
                 params_.resolution, save_path_.c_str());
  }

  /// The odometry pose and the LiDAR mount at `stamp`; false (throttled warning) when tf has none.
  bool lookup(const std::string& frame, const ros::Time& stamp, Pose2& odom, double mount[4])
  {
    try
    {
      const auto o = tf_buffer_.lookupTransform(odom_frame_, base_frame_, stamp, ros::Duration(0.1));
      odom = { o.transform.translation.x, o.transform.translation.y, tf2::getYaw(o.transform.rotation) };
      const auto m = tf_buffer_.lookupTransform(base_frame_, frame, stamp, ros::Duration(0.1));
      mount[0] = m.transform.translation.x;
      mount[1] = m.transform.translation.y;
      mount[2] = m.transform.translation.z;
      mount[3] = tf2::getYaw(m.transform.rotation);
      return true;
    }
    catch (const tf2::TransformException& e)
    {
      NODELET_WARN_THROTTLE(5.0, "trolley_mapping: scan dropped, no tf: %s", e.what());
      return false;
    }
  }

  void add(const ros::Time& stamp, const Pose2& odom, const loc::Scan2D& scan, const double mount[4])
  {
    Points2 pts;
    for (std::size_t i = 0; i < scan.size(); ++i)
      if (scan.valid[i])
        pts.emplace_back(scan.points[i].x, scan.points[i].y);
    add(stamp, odom, pts, mount);
  }

  void add(const ros::Time& stamp, const Pose2& odom, const Points2& pts, const double mount[4])
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const ScanOutcome o = mapper_->addScan(stamp.toSec(), odom, pts, Eigen::Vector2d(mount[0], mount[1]));
    if (o == ScanOutcome::kEmpty || o == ScanOutcome::kBadOdometry)
      NODELET_WARN_THROTTLE(5.0, "trolley_mapping: scan not used: %s", toString(o));
    last_odom_ = odom;
    last_stamp_ = stamp;
  }

  void cloud(const sensor_msgs::PointCloud2::ConstPtr& msg)
  {
    Pose2 odom;
    double mount[4];
    if (!lookup(msg->header.frame_id, msg->header.stamp, odom, mount))
      return;
    const trolley::CloudLayout layout = trolley::layoutOf(*msg);
    trolley::CloudCoverageParams cov;
    cov.min_valid_points = 50;
    cov.min_valid_fraction = 0.0;
    const trolley::ScanCheck check = trolley::checkScan(msg->data.data(), layout, cov,
                                                        { { { "ring" }, { trolley::kUint16 }, false } });
    if (!check.ok() || (msg->height > 1 && msg->row_step != msg->width * msg->point_step))
    {
      NODELET_WARN_THROTTLE(5.0, "trolley_mapping: cloud dropped: %s",
                            check.ok() ? "padded rows are not supported online" : check.message.c_str());
      return;
    }
    const auto off = [&](int i) { return layout.fields[static_cast<std::size_t>(check.layout.field_index[i])].offset; };
    loc::CloudView view;
    view.size = static_cast<std::size_t>(layout.points());
    view.x = reinterpret_cast<const float*>(msg->data.data() + off(0));
    view.y = reinterpret_cast<const float*>(msg->data.data() + off(1));
    view.z = reinterpret_cast<const float*>(msg->data.data() + off(2));
    view.stride = msg->point_step;
    if (check.layout.field_index[3] >= 0)
    {
      view.ring = reinterpret_cast<const uint16_t*>(msg->data.data() + off(3));
      view.ring_stride = msg->point_step;
    }
    Points2 pts;
    if (mergedScanFromCloud(view, input_.filter(mount[0], mount[1], mount[3], mount[2]), input_.merge(), pts).ok())
      add(msg->header.stamp, odom, pts, mount);
  }

  void laser(const sensor_msgs::LaserScan::ConstPtr& msg)
  {
    Pose2 odom;
    double mount[4];
    if (!lookup(msg->header.frame_id, msg->header.stamp, odom, mount))
      return;
    loc::Scan2D scan;
    if (loc::scanFromRanges(msg->ranges, msg->angle_min, msg->angle_increment, msg->range_min, msg->range_max,
                            input_.filter(mount[0], mount[1], mount[3], mount[2]), scan)
            .ok())
      add(msg->header.stamp, odom, scan, mount);
  }

  trolley::Grid render()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return mapper_->render();
  }

  void publish(const ros::TimerEvent&)
  {
    Pose2 map_odom;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (mapper_->keyScans().empty())
        return;
      map_odom = mapper_->pose(last_odom_) * last_odom_.inverse();
    }
    geometry_msgs::TransformStamped tf;
    tf.header.stamp = last_stamp_ + ros::Duration(0.1);
    tf.header.frame_id = "map";
    tf.child_frame_id = odom_frame_;
    tf.transform.translation.x = map_odom.x;
    tf.transform.translation.y = map_odom.y;
    tf.transform.rotation.z = std::sin(0.5 * map_odom.yaw);
    tf.transform.rotation.w = std::cos(0.5 * map_odom.yaw);
    tf_broadcaster_.sendTransform(tf);
    const trolley::Grid g = render();
    nav_msgs::OccupancyGrid m;
    m.header.stamp = last_stamp_;
    m.header.frame_id = "map";
    m.info.map_load_time = last_stamp_;
    m.info.resolution = static_cast<float>(g.resolution);
    m.info.width = static_cast<uint32_t>(g.width);
    m.info.height = static_cast<uint32_t>(g.height);
    m.info.origin.position.x = g.origin_x;
    m.info.origin.position.y = g.origin_y;
    m.info.origin.orientation.w = 1.0;
    m.data = g.data;
    map_pub_.publish(m);
  }

  bool save(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res)
  {
    const trolley::Grid g = render();
    if (g.empty())
    {
      res.success = false;
      res.message = "no map yet (no key scan)";
      return true;
    }
    try
    {
      writeMap(g, save_path_, "built online by trolley_mapping/MappingNodelet");
      res.success = true;
      res.message = "saved " + save_path_ + ".yaml and .pgm";
      NODELET_INFO("trolley_mapping: %s", res.message.c_str());
    }
    catch (const std::exception& e)
    {
      res.success = false;
      res.message = e.what();
      NODELET_ERROR("trolley_mapping: save_map failed: %s", e.what());
    }
    return true;
  }

  MapperParams params_;
  ScanInputParams input_;
  std::string robot_{ "leader" };
  std::string save_path_{ "/tmp/trolley_map" };
  double publish_period_{ 2.0 };
  std::string odom_frame_, base_frame_;
  std::unique_ptr<Mapper> mapper_;
  std::mutex mutex_;
  Pose2 last_odom_;
  ros::Time last_stamp_;
  tf2_ros::Buffer tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;
  ros::Publisher map_pub_;
  ros::Subscriber cloud_sub_, scan_sub_;
  ros::ServiceServer save_srv_;
  ros::Timer timer_;
};

}  // namespace trolley_mapping

PLUGINLIB_EXPORT_CLASS(trolley_mapping::MappingNodelet, nodelet::Nodelet)
