/// @file localization_nodelet.cpp
/// trolley_localization/LocalizationNodelet: adapts trolley::localization::Localizer to ROS, as AMCL
/// does: cloud (or LaserScan) + odometry from tf + /map in; pose, tf map -> odom, particles and
/// diagnostics out; /<robot>/initialpose and the global_localization service. Converts messages,
/// parameters and time only; the algorithm and the health rules are in the core.

#include <diagnostic_updater/diagnostic_updater.h>
#include <geometry_msgs/PoseArray.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_srvs/Empty.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2/utils.h>
#include <message_filters/subscriber.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/message_filter.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <memory>
#include <mutex>

#include "params.h"
#include "trolley_common/ros_conversions.h"

namespace trolley_localization
{

using trolley::localization::CloudView;
using trolley::localization::Localizer;
using trolley::localization::LocalizerOutput;
using trolley::localization::LocalizerParams;
using trolley::localization::LocalizerState;
using trolley::localization::Pose2;
using trolley::localization::Scan2D;
using trolley::localization::UpdateOutcome;

namespace
{
Pose2 toPose2(const geometry_msgs::Transform& t)
{
  return { t.translation.x, t.translation.y, tf2::getYaw(t.rotation) };
}
geometry_msgs::Quaternion yawQuat(double yaw)
{
  tf2::Quaternion q;
  q.setRPY(0.0, 0.0, yaw);
  geometry_msgs::Quaternion m;
  m.x = q.x();
  m.y = q.y();
  m.z = q.z();
  m.w = q.w();
  return m;
}
}  // namespace

class LocalizationNodelet : public nodelet::Nodelet
{
public:
  void onInit() override
  {
    ros::NodeHandle& nh = getMTNodeHandle();
    ros::NodeHandle& pnh = getMTPrivateNodeHandle();
    LocalizerParams p;
    try
    {
      loadParams(pnh, s_, p);
      loc_ = std::make_unique<Localizer>(p);
    }
    catch (const std::exception& e)
    {
      NODELET_FATAL("trolley_localization: invalid configuration, not starting: %s", e.what());
      throw;
    }
    scan_params_ = p.scan;
    diag_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh);
    diag_->setHardwareID(s_.robot + " localization");
    diag_->add("localization", this, &LocalizationNodelet::diagnose);
    tf_buffer_ = std::make_unique<tf2_ros::Buffer>(ros::Duration(10.0));
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh);
    const std::string ns = "/" + s_.robot + "/";
    pose_pub_ = nh.advertise<geometry_msgs::PoseWithCovarianceStamped>(ns + "localization/pose", 5);
    particles_pub_ = nh.advertise<geometry_msgs::PoseArray>(ns + "localization/particles", 1);
    if (s_.set_initial_pose)
    {
      Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
      c.diagonal() << s_.initial_cov_xx, s_.initial_cov_yy, s_.initial_cov_aa;
      loc_->setPose({ s_.initial_pose_x, s_.initial_pose_y, s_.initial_pose_a }, c);
      initialised_by_ = "parameter";
    }
    map_sub_ = nh.subscribe(s_.map_topic, 1, &LocalizationNodelet::onMap, this);
    initial_sub_ = nh.subscribe(ns + "initialpose", 2, &LocalizationNodelet::onInitialPose, this);
    if (!s_.initial_pose_topic.empty() && !s_.set_initial_pose)
      once_sub_ = nh.subscribe(s_.initial_pose_topic, 1, &LocalizationNodelet::onFirstPose, this);
    global_srv_ = nh.advertiseService(ns + "global_localization", &LocalizationNodelet::onGlobal, this);
    // scans wait (as in AMCL) until the odometry at their stamp is there: the drivers' odometry
    // lags the LiDAR by a cycle or two
    if (s_.input == "cloud")
    {
      cloud_sub_.subscribe(nh, s_.cloud_topic, 2);
      cloud_filter_ = std::make_unique<tf2_ros::MessageFilter<sensor_msgs::PointCloud2>>(cloud_sub_, *tf_buffer_,
                                                                                         s_.odom_frame, 5, nh);
      cloud_filter_->registerCallback(&LocalizationNodelet::onCloud, this);
      cloud_filter_->registerFailureCallback([this](const sensor_msgs::PointCloud2::ConstPtr& m,
                                                    tf2_ros::FilterFailureReason r) { onCloudDropped(m, r); });
    }
    else
    {
      laser_sub_.subscribe(nh, s_.scan_topic, 2);
      laser_filter_ = std::make_unique<tf2_ros::MessageFilter<sensor_msgs::LaserScan>>(laser_sub_, *tf_buffer_,
                                                                                       s_.odom_frame, 5, nh);
      laser_filter_->registerCallback(&LocalizationNodelet::onLaser, this);
    }
    watchdog_ = nh.createTimer(ros::Duration(1.0 / s_.publish_rate), &LocalizationNodelet::onWatchdog, this);
    NODELET_INFO("trolley_localization: %s from %s, odometry %s -> %s, map %s%s", s_.robot.c_str(),
                 s_.input == "cloud" ? s_.cloud_topic.c_str() : s_.scan_topic.c_str(), s_.odom_frame.c_str(),
                 s_.base_frame.c_str(), s_.map_topic.c_str(),
                 s_.set_initial_pose ? " (initial pose from parameters)" : "");
  }

private:
  // ---- inputs -----------------------------------------------------------------------------------
  void onMap(const nav_msgs::OccupancyGrid::ConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    try
    {
      const auto t0 = std::chrono::steady_clock::now();
      loc_->setMap(trolley::fromMsg(*msg));
      map_error_.clear();
      ++maps_;
      NODELET_INFO("trolley_localization: %s: map %u x %u at %.3f m (%s), distance field in %.0f ms", s_.robot.c_str(),
                   msg->info.width, msg->info.height, msg->info.resolution, maps_ > 1 ? "changed" : "first",
                   std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
    catch (const std::exception& e)
    {
      map_error_ = std::string("unusable map: ") + e.what();
      NODELET_ERROR("trolley_localization: %s: %s (%s)", s_.robot.c_str(), map_error_.c_str(),
                    loc_->hasMap() ? "keeping the previous map" : "no map");
    }
  }

  bool setPoseFrom(const geometry_msgs::PoseWithCovarianceStamped& msg, const char* source)
  {
    const auto& q = msg.pose.pose;
    const Pose2 pose{ q.position.x, q.position.y, tf2::getYaw(q.orientation) };
    if (!pose.finite() || !std::isfinite(q.orientation.w))
    {
      NODELET_ERROR_THROTTLE(2.0, "trolley_localization: %s: %s pose is not finite; ignored", s_.robot.c_str(), source);
      return false;
    }
    if (!msg.header.frame_id.empty() && msg.header.frame_id != s_.map_frame)
    {
      NODELET_ERROR_THROTTLE(2.0, "trolley_localization: %s: %s pose in frame '%s', needs '%s'; ignored",
                             s_.robot.c_str(), source, msg.header.frame_id.c_str(), s_.map_frame.c_str());
      return false;
    }
    const auto& c = msg.pose.covariance;
    Eigen::Matrix3d cov;
    cov << c[0], c[1], c[5], c[6], c[7], c[11], c[30], c[31], c[35];
    loc_->setPose(pose, cov);
    initialised_by_ = source;
    NODELET_INFO("trolley_localization: %s: initial pose (%.2f, %.2f, %.1f deg) from %s", s_.robot.c_str(), pose.x,
                 pose.y, pose.yaw * 180.0 / M_PI, source);
    return true;
  }

  void onInitialPose(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    setPoseFrom(*msg, "initialpose");
  }

  void onFirstPose(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (initialised_by_.empty() && setPoseFrom(*msg, s_.initial_pose_topic.c_str()))
      once_sub_.shutdown();
  }

  bool onGlobal(std_srvs::Empty::Request&, std_srvs::Empty::Response&)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!loc_->startGlobal())
    {
      NODELET_ERROR("trolley_localization: %s: global localization needs a map", s_.robot.c_str());
      return false;
    }
    initialised_by_ = "global_localization";
    NODELET_INFO("trolley_localization: %s: global localization started", s_.robot.c_str());
    return true;
  }

  /// Odometry pose of the base at `stamp` and the sensor's mount, from tf. False (and an error) when missing.
  bool lookup(const std::string& sensor_frame, const ros::Time& stamp, Pose2& odom)
  {
    try
    {
      const auto t = tf_buffer_->lookupTransform(s_.odom_frame, s_.base_frame, stamp, ros::Duration(s_.odom_timeout));
      odom = toPose2(t.transform);
      if (!odom.finite())
        throw tf2::TransformException("odometry pose is not finite");
      if (sensor_frame != mount_frame_)
      {
        const auto m = tf_buffer_->lookupTransform(s_.base_frame, sensor_frame, ros::Time(0), ros::Duration(0.5));
        scan_params_.mount = toPose2(m.transform);
        scan_params_.mount_z = m.transform.translation.z;
        if (!scan_params_.mount.finite() || !std::isfinite(scan_params_.mount_z))
          throw tf2::TransformException("sensor mount is not finite");
        mount_frame_ = sensor_frame;
      }
      odom_error_.clear();
      return true;
    }
    catch (const tf2::TransformException& e)
    {
      odom_error_ = std::string("no odometry/mount tf: ") + e.what();
      NODELET_ERROR_THROTTLE(2.0, "trolley_localization: %s: %s", s_.robot.c_str(), odom_error_.c_str());
      return false;
    }
  }

  void onCloudDropped(const sensor_msgs::PointCloud2::ConstPtr& msg, tf2_ros::FilterFailureReason reason)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++scans_in_;
    odom_error_ = std::string("scan dropped: no odometry tf ") + s_.odom_frame + " -> " + msg->header.frame_id +
                  " at its stamp (" + (reason == tf2_ros::filter_failure_reasons::OutTheBack ? "too old" : "missing") +
                  ")";
    NODELET_ERROR_THROTTLE(2.0, "trolley_localization: %s: %s", s_.robot.c_str(), odom_error_.c_str());
  }

  void onCloud(const sensor_msgs::PointCloud2::ConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++scans_in_;
    const trolley::CloudLayout layout = trolley::layoutOf(*msg);
    const trolley::ScanCheck check = trolley::checkScan(msg->data.data(), layout, s_.coverage,
                                                        { { { "ring" }, {}, false } });
    if (!check.ok())
      return badScan(msg->header.stamp, check.message);
    const auto off = [&](int i) { return layout.fields[static_cast<std::size_t>(check.layout.field_index[i])].offset; };
    const int ring_i = check.layout.field_index[3];
    const bool dense = msg->height <= 1 || msg->row_step == msg->width * msg->point_step;
    const bool ring16 = ring_i >= 0 && layout.fields[static_cast<std::size_t>(ring_i)].datatype == trolley::kUint16;
    CloudView v;
    v.size = static_cast<std::size_t>(msg->width) * msg->height;
    if (dense && (ring_i < 0 || ring16))
    {
      const uint8_t* d = msg->data.data();
      v.x = reinterpret_cast<const float*>(d + off(0));
      v.y = reinterpret_cast<const float*>(d + off(1));
      v.z = reinterpret_cast<const float*>(d + off(2));
      v.stride = v.ring_stride = msg->point_step;
      v.ring = ring_i >= 0 ? reinterpret_cast<const uint16_t*>(d + off(3)) : nullptr;
    }
    else
    {  // padded rows or another ring datatype: copy
      copy_.resize(v.size * 3);
      rings_.resize(ring_i >= 0 ? v.size : 0);
      const uint8_t dt = ring_i >= 0 ? layout.fields[static_cast<std::size_t>(ring_i)].datatype : 0;
      std::size_t k = 0;
      for (uint32_t r = 0; r < msg->height; ++r)
        for (uint32_t c = 0; c < msg->width; ++c, ++k)
        {
          const uint8_t* pt = msg->data.data() + r * msg->row_step + c * msg->point_step;
          std::memcpy(&copy_[3 * k], pt + off(0), 4);
          std::memcpy(&copy_[3 * k + 1], pt + off(1), 4);
          std::memcpy(&copy_[3 * k + 2], pt + off(2), 4);
          if (ring_i >= 0)
            rings_[k] = readRing(pt + off(3), dt);
        }
      v.x = &copy_[0];
      v.y = &copy_[1];
      v.z = &copy_[2];
      v.stride = 3 * sizeof(float);
      v.ring = ring_i >= 0 ? rings_.data() : nullptr;
      v.ring_stride = sizeof(uint16_t);
    }
    Pose2 odom;
    if (!lookup(msg->header.frame_id, msg->header.stamp, odom))
      return publish(loc_->carry(msg->header.stamp.toSec(), nullptr, UpdateOutcome::kBadInput), msg->header.stamp);
    const auto t0 = std::chrono::steady_clock::now();
    const auto built = trolley::localization::scanFromCloud(v, scan_params_, scan_);
    if (!built.ok())
      return badScan(msg->header.stamp,
                     "no points left after the height band [" + std::to_string(scan_params_.z_min) + ", " +
                         std::to_string(scan_params_.z_max) + "] m, rings and range limits (" +
                         std::to_string(built.input) + " points in)",
                     &odom);
    process(msg->header.stamp, odom, t0);
  }

  static uint16_t readRing(const uint8_t* p, uint8_t datatype)
  {
    switch (datatype)
    {
      case trolley::kUint8:
      case trolley::kInt8:
        return *p;
      case trolley::kUint16:
      case trolley::kInt16:
      {
        uint16_t v;
        std::memcpy(&v, p, 2);
        return v;
      }
      case trolley::kUint32:
      case trolley::kInt32:
      {
        uint32_t v;
        std::memcpy(&v, p, 4);
        return static_cast<uint16_t>(std::min<uint32_t>(v, 65535));
      }
      case trolley::kFloat32:
      {
        float v;
        std::memcpy(&v, p, 4);
        return std::isfinite(v) && v >= 0.0f && v < 65535.0f ? static_cast<uint16_t>(v) : 65535;
      }
      default:
        return 65535;
    }
  }

  void onLaser(const sensor_msgs::LaserScan::ConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++scans_in_;
    if (msg->ranges.empty() || !std::isfinite(msg->angle_min) || !std::isfinite(msg->angle_increment))
      return badScan(msg->header.stamp, "LaserScan without ranges or with non-finite angles");
    Pose2 odom;
    if (!lookup(msg->header.frame_id, msg->header.stamp, odom))
      return publish(loc_->carry(msg->header.stamp.toSec(), nullptr, UpdateOutcome::kBadInput), msg->header.stamp);
    const auto t0 = std::chrono::steady_clock::now();
    const auto built = trolley::localization::scanFromRanges(msg->ranges, msg->angle_min, msg->angle_increment,
                                                             msg->range_min, msg->range_max, scan_params_, scan_);
    if (!built.ok())
      return badScan(msg->header.stamp, "LaserScan has no valid range", &odom);
    process(msg->header.stamp, odom, t0);
  }

  void badScan(const ros::Time& stamp, const std::string& why, const Pose2* odom = nullptr)
  {
    scan_error_ = why;
    drop_reason_ = why;
    NODELET_ERROR_THROTTLE(2.0, "trolley_localization: %s: scan dropped: %s", s_.robot.c_str(), why.c_str());
    Pose2 o;
    if (!odom && lookup(mount_frame_.empty() ? s_.base_frame : mount_frame_, stamp, o))
      odom = &o;
    publish(loc_->carry(stamp.toSec(), odom, UpdateOutcome::kBadInput), stamp);
  }

  void process(const ros::Time& stamp, const Pose2& odom, std::chrono::steady_clock::time_point t0)
  {
    const LocalizerOutput out = loc_->process(stamp.toSec(), odom, scan_);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    scan_error_.clear();
    drop_reason_.clear();
    last_scan_wall_ = ros::WallTime::now();
    last_scan_stamp_ = stamp;
    if (out.outcome == UpdateOutcome::kUpdated)
    {
      update_times_.push_back(stamp.toSec());
      while (!update_times_.empty() && update_times_.front() < stamp.toSec() - 5.0)
        update_times_.pop_front();
      update_ms_ = ms;
      window_ms_.push_back(ms);
      if (window_start_.isZero())
        window_start_ = stamp;
      if ((stamp - window_start_).toSec() >= 30.0 && !window_ms_.empty())
      {  // the CPU cost in the log, one line per 30 s of ROS time
        std::sort(window_ms_.begin(), window_ms_.end());
        NODELET_INFO(
            "trolley_localization: %s: %zu updates in %.0f s, update median %.2f ms, p99 %.2f ms, max %.2f ms, "
            "%d particles, %s",
            s_.robot.c_str(), window_ms_.size(), (stamp - window_start_).toSec(), window_ms_[window_ms_.size() / 2],
            window_ms_[window_ms_.size() * 99 / 100], window_ms_.back(), out.particles,
            trolley::localization::toString(out.state));
        window_ms_.clear();
        window_start_ = stamp;
      }
      if (out.match.usable())
        score_ = out.match.score, inliers_ = out.match.inlier_ratio;
    }
    if (out.outcome == UpdateOutcome::kOdometryJump)
      NODELET_WARN_THROTTLE(2.0,
                            "trolley_localization: %s: odometry jumped (beyond odom_jump_distance/angle); "
                            "the step was not applied",
                            s_.robot.c_str());
    publish(out, stamp);
  }

  // ---- outputs ----------------------------------------------------------------------------------
  void publish(const LocalizerOutput& out, const ros::Time& stamp)
  {
    last_ = out;
    have_last_ = true;
    // converged, or the last good pose carried through bad input (its covariance growing)
    const bool carried_through = out.outcome == UpdateOutcome::kBadInput || out.outcome == UpdateOutcome::kNoMap ||
                                 out.outcome == UpdateOutcome::kOdometryJump;
    const bool publishable = out.has_pose && (out.state == LocalizerState::kTracking || s_.publish_unconverged ||
                                              (carried_through && loc_->state() != LocalizerState::kSearching));
    if (out.has_pose && publishable)
    {
      geometry_msgs::PoseWithCovarianceStamped m;
      m.header.stamp = stamp;
      m.header.frame_id = s_.map_frame;
      m.pose.pose.position.x = out.pose.x;
      m.pose.pose.position.y = out.pose.y;
      m.pose.pose.orientation = yawQuat(out.pose.yaw);
      const int idx[3] = { 0, 1, 5 };
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          m.pose.covariance[idx[i] * 6 + idx[j]] = out.covariance(i, j);
      m.pose.covariance[2 * 6 + 2] = m.pose.covariance[3 * 6 + 3] = m.pose.covariance[4 * 6 + 4] = 1e6;
      pose_pub_.publish(m);
    }
    if (out.has_pose && s_.publish_tf)
    {
      geometry_msgs::TransformStamped t;
      t.header.stamp = stamp + ros::Duration(s_.transform_tolerance);
      t.header.frame_id = s_.map_frame;
      t.child_frame_id = s_.odom_frame;
      t.transform.translation.x = out.map_to_odom.x;
      t.transform.translation.y = out.map_to_odom.y;
      t.transform.rotation = yawQuat(out.map_to_odom.yaw);
      tf_broadcaster_.sendTransform(t);
    }
    if (s_.particles_rate > 0.0 && particles_pub_.getNumSubscribers() > 0 &&
        (stamp - last_particles_).toSec() >= 1.0 / s_.particles_rate)
    {
      last_particles_ = stamp;
      geometry_msgs::PoseArray a;
      a.header.stamp = stamp;
      a.header.frame_id = s_.map_frame;
      for (const auto& q : loc_->filter().particles())
      {
        geometry_msgs::Pose p;
        p.position.x = q.pose.x;
        p.position.y = q.pose.y;
        p.orientation = yawQuat(q.pose.yaw);
        a.poses.push_back(p);
      }
      particles_pub_.publish(a);
    }
    diag_->update();
  }

  /// Without scans (or odometry), keeps publishing the carried pose with its growing covariance.
  void onWatchdog(const ros::TimerEvent&)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const ros::Time now = ros::Time::now();
    if (have_last_ && (now - last_scan_stamp_).toSec() > s_.scan_timeout && !now.isZero())
    {
      scan_error_ = "no usable scan for " + std::to_string((now - last_scan_stamp_).toSec()) + " s" +
                    (drop_reason_.empty() ? std::string() : " (last dropped: " + drop_reason_ + ")");
      NODELET_ERROR_THROTTLE(5.0, "trolley_localization: %s: %s", s_.robot.c_str(), scan_error_.c_str());
      Pose2 odom;
      const bool ok = lookup(mount_frame_.empty() ? s_.base_frame : mount_frame_, ros::Time(0), odom);
      publish(loc_->carry(now.toSec(), ok ? &odom : nullptr, UpdateOutcome::kBadInput), now);
    }
    diag_->update();
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& st)
  {
    using diagnostic_msgs::DiagnosticStatus;
    const double rate = update_times_.size() > 1
                            ? (update_times_.size() - 1) / std::max(1e-3, update_times_.back() - update_times_.front())
                            : 0.0;
    const LocalizerState state = loc_->state();
    const trolley::localization::SearchKind search = loc_->filter().searching();
    char search_text[96];
    std::snprintf(search_text, sizeof search_text, "global search in progress (%s, %.0f %% done)",
                  trolley::localization::toString(search), 100.0 * loc_->filter().searchProgress());
    if (!map_error_.empty() && !loc_->hasMap())
      st.summary(DiagnosticStatus::ERROR, map_error_);
    else if (!loc_->hasMap())
      st.summary(DiagnosticStatus::ERROR, "no map on " + s_.map_topic);
    else if (scans_in_ == 0)
      st.summary(DiagnosticStatus::ERROR,
                 "no scan received on " + (s_.input == "cloud" ? s_.cloud_topic : s_.scan_topic));
    else if (!odom_error_.empty())
      st.summary(DiagnosticStatus::ERROR, odom_error_);
    else if (!scan_error_.empty())
      st.summary(DiagnosticStatus::ERROR, scan_error_);
    else if (search != trolley::localization::SearchKind::kNone)
      st.summary(DiagnosticStatus::WARN, search_text);
    else if (state == LocalizerState::kUninitialised)
      st.summary(DiagnosticStatus::WARN, "no initial pose (initialpose, global_localization or set_initial_pose)");
    else if (state == LocalizerState::kSearching)
      st.summary(DiagnosticStatus::WARN, "not converged");
    else if (!map_error_.empty())
      st.summary(DiagnosticStatus::WARN, map_error_ + " (previous map kept)");
    else if (score_ < s_.min_score)
      st.summary(DiagnosticStatus::WARN, "poor match (score below min_score)");
    else
      st.summary(DiagnosticStatus::OK, "tracking");
    st.add("state", trolley::localization::toString(state));
    st.add("converged", state == LocalizerState::kTracking);
    st.add("update rate [Hz]", rate);
    st.add("update time [ms]", update_ms_);
    st.add("match score", score_);
    st.add("inlier ratio", inliers_);
    st.add("particles", static_cast<int>(loc_->filter().particles().size()));
    st.add("global search", search == trolley::localization::SearchKind::kNone ? std::string("-") : search_text);
    st.add("scans received", scans_in_);
    st.add("initialised by", initialised_by_.empty() ? std::string("-") : initialised_by_);
    if (have_last_)
    {
      st.add("std x/y [m]", std::sqrt(std::max(last_.covariance(0, 0), last_.covariance(1, 1))));
      st.add("std yaw [rad]", std::sqrt(last_.covariance(2, 2)));
      st.add("since good update [s]", last_.since_good);
      st.add("last outcome", trolley::localization::toString(last_.outcome));
    }
  }

  NodeSettings s_;
  trolley::localization::ScanFilterParams scan_params_;
  std::unique_ptr<Localizer> loc_;
  std::unique_ptr<diagnostic_updater::Updater> diag_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;
  ros::Publisher pose_pub_, particles_pub_;
  ros::Subscriber map_sub_, initial_sub_, once_sub_;
  message_filters::Subscriber<sensor_msgs::PointCloud2> cloud_sub_;
  message_filters::Subscriber<sensor_msgs::LaserScan> laser_sub_;
  std::unique_ptr<tf2_ros::MessageFilter<sensor_msgs::PointCloud2>> cloud_filter_;
  std::unique_ptr<tf2_ros::MessageFilter<sensor_msgs::LaserScan>> laser_filter_;
  ros::ServiceServer global_srv_;
  ros::Timer watchdog_;
  std::mutex mutex_;
  Scan2D scan_;
  std::vector<float> copy_;
  std::vector<uint16_t> rings_;
  std::string mount_frame_, drop_reason_, map_error_, odom_error_, scan_error_, initialised_by_;
  int maps_{ 0 }, scans_in_{ 0 };
  std::deque<double> update_times_;
  double update_ms_{ 0.0 }, score_{ 0.0 }, inliers_{ 0.0 };
  LocalizerOutput last_;
  bool have_last_{ false };
  ros::Time last_scan_stamp_, last_particles_, window_start_;
  std::vector<double> window_ms_;
  ros::WallTime last_scan_wall_;
};

}  // namespace trolley_localization

PLUGINLIB_EXPORT_CLASS(trolley_localization::LocalizationNodelet, nodelet::Nodelet)
