/// @file marker_detect_nodelet.cpp
/// Adapter of MarkerDetector: PointCloud2 -> CloudView (no copy, no PCL header here), tf or the
/// assembly's LiDAR mount -> lidar_to_base, /trolley/state -> prediction, result ->
/// PoseWithCovarianceStamped on /trolley/marker and diagnostics.
///
/// Topics (remap at launch): subscribes `lidar_points` (sensor_msgs/PointCloud2, default
/// /follower/lidar/points) and `state` (trolley_msgs/AssemblyState, optional prediction);
/// publishes `marker` (geometry_msgs/PoseWithCovarianceStamped in base_frame).

#include <diagnostic_updater/diagnostic_updater.h>
#include <dynamic_reconfigure/server.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <trolley_msgs/AssemblyState.h>

#include <cmath>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "trolley_common/cloud_layout.h"
#include "trolley_common/ros_conversions.h"
#include "trolley_common/ros_param_table.h"
#include "trolley_marker_detect/MarkerDetectConfig.h"
#include "trolley_marker_detect/marker_detector.h"

namespace trolley_marker_detect
{

class MarkerDetectNodelet : public nodelet::Nodelet
{
public:
  ~MarkerDetectNodelet() override
  {
    cloud_sub_.shutdown();
    state_sub_.shutdown();
    diag_timer_.stop();
  }
  void onInit() override;

private:
  /// Parameters: marker geometry from /trolley/assembly, overridable by ~radius, ~z_min, ~z_max.
  MarkerDetectorParams loadParams(const ros::NodeHandle& pnh, const trolley::AssemblyParams& assembly);
  void cloudCallback(const sensor_msgs::PointCloud2ConstPtr& msg);
  void stateCallback(const trolley_msgs::AssemblyStateConstPtr& msg);
  /// Pose of the cloud's frame in settings_.base_frame: tf when available, else the assembly mount.
  bool lidarToBase(const std::string& frame, const ros::Time& stamp, Eigen::Isometry3d& out);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat);
  /// dynamic_reconfigure: validated like start-up; a rejected set is reverted to the running one.
  void reconfigure(MarkerDetectConfig& config, uint32_t level);

  std::unique_ptr<MarkerDetector> detector_;
  NodeSettings settings_;  ///< frames, prediction and timeouts (config/marker.yaml)
  Eigen::Isometry3d mount_{ Eigen::Isometry3d::Identity() };

  std::mutex mutex_;  // guards the members up to the ROS handles (and *detector_ replacement)
  trolley_msgs::AssemblyState last_state_;
  bool have_state_{ false };
  bool warned_mount_{ false };
  unsigned long frames_{ 0 };
  unsigned long detections_{ 0 };
  unsigned long misses_{ 0 };
  unsigned long consecutive_misses_{ 0 };
  double last_residual_{ 0.0 };
  int last_points_{ 0 };
  std::size_t last_returns_{ 0 };
  unsigned long bad_clouds_{ 0 };     ///< malformed clouds dropped
  unsigned long sparse_clouds_{ 0 };  ///< clouds with too few valid returns dropped
  std::string last_cloud_fault_;      ///< why the last cloud was dropped; empty when it was used
  std::string last_message_{ "no cloud received yet" };
  ros::Time last_cloud_time_;

  // Declared last: destroyed first, so no callback runs on destroyed members.
  boost::recursive_mutex reconf_mutex_;
  std::shared_ptr<dynamic_reconfigure::Server<MarkerDetectConfig>> reconf_server_;
  std::shared_ptr<tf2_ros::Buffer> tf_buffer_;
  std::shared_ptr<tf2_ros::TransformListener> tf_listener_;
  std::shared_ptr<diagnostic_updater::Updater> updater_;
  ros::Publisher marker_pub_;
  ros::Timer diag_timer_;
  ros::Subscriber state_sub_;
  ros::Subscriber cloud_sub_;
};

MarkerDetectorParams MarkerDetectNodelet::loadParams(const ros::NodeHandle& pnh,
                                                     const trolley::AssemblyParams& assembly)
{
  MarkerDetectorParams p;
  p.marker_radius = assembly.marker_radius;
  p.marker_z_min = assembly.marker_z_min;
  p.marker_z_max = assembly.marker_z_max;
  p.expected_range = assembly.stackLength();
  p.max_bearing = std::min(M_PI, assembly.bearing_limit + settings_.bearing_margin);
  if (trolley::loadParams(pnh, markerGeometryTable(), p) > 0)
    NODELET_WARN("marker geometry overridden by private parameters (assembly: radius %.3f, z %.2f..%.2f)",
                 assembly.marker_radius, assembly.marker_z_min, assembly.marker_z_max);
  trolley::loadParams(pnh, markerParamTable(), p);
  p.validate();
  return p;
}

void MarkerDetectNodelet::onInit()
{
  ros::NodeHandle& nh = getNodeHandle();
  ros::NodeHandle& pnh = getPrivateNodeHandle();
  try
  {
    const trolley::AssemblyParams assembly = trolley::loadAssembly();
    settings_ = trolley::loadParams(pnh, nodeSettingsTable());  // typed, bounded, frames non-empty
    mount_.translation() = Eigen::Vector3d(assembly.follower_lidar_x, 0.0, assembly.follower_lidar_z);
    if (!mount_.matrix().allFinite())
      throw std::invalid_argument("/trolley/assembly lidar/follower mount is not finite");
    detector_ = std::make_unique<MarkerDetector>(loadParams(pnh, assembly), mount_);
  }
  catch (const std::exception& e)
  {
    // Thrown on: nodelet's loader fails the load, the spawner exits non-zero.
    NODELET_FATAL("marker detector: invalid configuration, not starting: %s", e.what());
    throw;
  }

  tf_buffer_ = std::make_shared<tf2_ros::Buffer>();
  tf_listener_ = std::make_shared<tf2_ros::TransformListener>(*tf_buffer_, nh);
  marker_pub_ = nh.advertise<geometry_msgs::PoseWithCovarianceStamped>("marker", 5);
  updater_ = std::make_shared<diagnostic_updater::Updater>(nh, pnh, getName());
  updater_->setHardwareID(settings_.base_frame);
  updater_->add("marker detection", this, &MarkerDetectNodelet::diagnose);
  diag_timer_ = nh.createTimer(ros::Duration(1.0), [this](const ros::TimerEvent&) { updater_->update(); });
  reconf_server_ = std::make_shared<dynamic_reconfigure::Server<MarkerDetectConfig>>(reconf_mutex_, pnh);
  reconf_server_->setCallback([this](MarkerDetectConfig& config, uint32_t level) { reconfigure(config, level); });
  if (settings_.use_prediction)
    state_sub_ = nh.subscribe("state", 1, &MarkerDetectNodelet::stateCallback, this);
  cloud_sub_ = nh.subscribe("lidar_points", 1, &MarkerDetectNodelet::cloudCallback, this);
  const MarkerDetectorParams p = detector_->params();
  NODELET_INFO("marker detector: radius %.3f m, z %.2f..%.2f m, l %.3f +- %.2f m, bearing <= %.2f rad, "
               "intensity >= %.0f, base frame %s",
               p.marker_radius, p.marker_z_min, p.marker_z_max, p.expected_range, p.range_margin, p.max_bearing,
               p.intensity_min, settings_.base_frame.c_str());
}

void MarkerDetectNodelet::stateCallback(const trolley_msgs::AssemblyStateConstPtr& msg)
{
  std::lock_guard<std::mutex> lock(mutex_);
  last_state_ = *msg;
  have_state_ = true;
}

bool MarkerDetectNodelet::lidarToBase(const std::string& frame, const ros::Time& stamp, Eigen::Isometry3d& out)
{
  if (frame == settings_.base_frame)
  {
    out = Eigen::Isometry3d::Identity();
    return true;
  }
  try
  {
    out = tf2::transformToEigen(tf_buffer_->lookupTransform(settings_.base_frame, frame, stamp, ros::Duration(0.0)));
    return true;
  }
  catch (const tf2::TransformException& e)
  {
    try
    {
      // The mount is static: the latest transform is as good as the stamped one.
      out = tf2::transformToEigen(tf_buffer_->lookupTransform(settings_.base_frame, frame, ros::Time(0)));
      return true;
    }
    catch (const tf2::TransformException&)
    {
    }
    if (frame != settings_.lidar_frame)
    {
      NODELET_WARN_THROTTLE(5.0, "no transform %s -> %s (%s); dropping cloud", frame.c_str(),
                            settings_.base_frame.c_str(), e.what());
      return false;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    if (!warned_mount_)
    {
      NODELET_WARN("no tf %s -> %s yet; using the LiDAR mount of /trolley/assembly (x %.3f, z %.3f)",
                   settings_.base_frame.c_str(), frame.c_str(), mount_.translation().x(), mount_.translation().z());
      warned_mount_ = true;
    }
    out = mount_;
    return true;
  }
}

void MarkerDetectNodelet::cloudCallback(const sensor_msgs::PointCloud2ConstPtr& msg)
{
  Eigen::Isometry3d lidar_to_base;
  if (!lidarToBase(msg->header.frame_id, msg->header.stamp, lidar_to_base))
    return;

  std::optional<Eigen::Vector2d> prediction;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (have_state_ && last_state_.valid &&
        std::fabs((msg->header.stamp - last_state_.header.stamp).toSec()) <= settings_.prediction_timeout)
    {
      // Leader rotation centre in the follower frame: R(thF)^T (pL - pF).
      const double c = std::cos(last_state_.follower.theta), s = std::sin(last_state_.follower.theta);
      const double dx = last_state_.leader.x - last_state_.follower.x;
      const double dy = last_state_.leader.y - last_state_.follower.y;
      const Eigen::Vector2d p(c * dx + s * dy, -s * dx + c * dy);
      if (p.allFinite())
        prediction = p;
    }
  }

  CloudView view;
  view.data = msg->data.data();
  view.layout = trolley::layoutOf(*msg);

  MarkerDetector detector = [this] {
    std::lock_guard<std::mutex> lock(mutex_);
    return *detector_;  // cheap copy: parameters and mount only
  }();
  detector.setLidarToBase(lidar_to_base);
  const DetectResult res = detector.detect(view, prediction);

  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++frames_;
    last_cloud_time_ = msg->header.stamp;
    last_returns_ = res.valid_returns;
    last_cloud_fault_.clear();
    if (res.status == DetectStatus::kBadCloud || res.status == DetectStatus::kSparseCloud)
    {
      ++(res.status == DetectStatus::kBadCloud ? bad_clouds_ : sparse_clouds_);
      last_cloud_fault_ = res.message;
    }
    if (res.detected())
    {
      ++detections_;
      consecutive_misses_ = 0;
      last_residual_ = res.residual_rms;
      last_points_ = res.marker_points;
      last_message_ = "detected";
    }
    else
    {
      ++misses_;
      ++consecutive_misses_;
      last_message_ = std::string(toString(res.status)) + ": " + res.message;
    }
  }
  if (!res.detected())
  {
    // A blind or unreadable LiDAR: no measurement (the EKF treats the marker as stale), an ERROR
    // in the log and at once in the diagnostics.
    if (res.status == DetectStatus::kBadCloud || res.status == DetectStatus::kSparseCloud)
    {
      NODELET_ERROR_THROTTLE(2.0, "marker detector: cloud in frame '%s' dropped: %s", msg->header.frame_id.c_str(),
                             res.message.c_str());
      updater_->force_update();
    }
    else
      NODELET_DEBUG("no marker: %s", res.message.c_str());
    return;
  }

  geometry_msgs::PoseWithCovarianceStamped out;
  out.header.stamp = msg->header.stamp;
  out.header.frame_id = settings_.base_frame;
  out.pose.pose.position.x = res.position.x();
  out.pose.pose.position.y = res.position.y();
  out.pose.pose.position.z = 0.0;
  out.pose.pose.orientation.w = 1.0;
  // Row-major 6x6 over (x, y, z, roll, pitch, yaw): xy from the fit; z is fixed (the floor
  // plane); the orientation is not measured (large variance).
  out.pose.covariance[0] = res.covariance(0, 0);
  out.pose.covariance[1] = res.covariance(0, 1);
  out.pose.covariance[6] = res.covariance(1, 0);
  out.pose.covariance[7] = res.covariance(1, 1);
  out.pose.covariance[14] = 1e-6;
  out.pose.covariance[21] = 1e6;
  out.pose.covariance[28] = 1e6;
  out.pose.covariance[35] = 1e6;
  marker_pub_.publish(out);
}

void MarkerDetectNodelet::reconfigure(MarkerDetectConfig& config, uint32_t /*level*/)
{
  std::lock_guard<std::mutex> lock(mutex_);
  MarkerDetectorParams p = detector_->params();
  const trolley::ReconfigureResult r = trolley::reconfigure(
      markerParamTable(), config, p, [](const MarkerDetectorParams& q) { q.validate(); }, "marker detector");
  if (!r.applied.empty())
    detector_->setParams(p);  // validated above
}

void MarkerDetectNodelet::diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat)
{
  std::lock_guard<std::mutex> lock(mutex_);
  stat.add("frames", frames_);
  stat.add("detections", detections_);
  stat.add("misses", misses_);
  stat.add("consecutive misses", consecutive_misses_);
  stat.add("last residual rms [m]", last_residual_);
  stat.add("last marker points", last_points_);
  stat.add("prediction", have_state_ && last_state_.valid ? "from /trolley/state" : "none");
  stat.add("last valid returns", last_returns_);
  stat.add("malformed clouds", bad_clouds_);
  stat.add("sparse clouds", sparse_clouds_);
  const double age = frames_ > 0 ? (ros::Time::now() - last_cloud_time_).toSec() : -1.0;
  if (frames_ == 0 || age > settings_.cloud_timeout)
    stat.summaryf(diagnostic_msgs::DiagnosticStatus::ERROR, "no LiDAR cloud for %.1f s",
                  frames_ == 0 ? settings_.cloud_timeout : age);
  else if (!last_cloud_fault_.empty())
    stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "last cloud dropped: " + last_cloud_fault_);
  else if (consecutive_misses_ >= static_cast<unsigned long>(settings_.miss_warn_frames))
    stat.summaryf(diagnostic_msgs::DiagnosticStatus::WARN, "marker not seen in %lu frames (%s)", consecutive_misses_,
                  last_message_.c_str());
  else
    stat.summary(diagnostic_msgs::DiagnosticStatus::OK, last_message_);
}

}  // namespace trolley_marker_detect

PLUGINLIB_EXPORT_CLASS(trolley_marker_detect::MarkerDetectNodelet, nodelet::Nodelet)
