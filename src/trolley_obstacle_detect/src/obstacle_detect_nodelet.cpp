/// @file obstacle_detect_nodelet.cpp
/// Adapter of the LiDAR obstacle detector: PointCloud2 + tf -> pcl clouds in their sensor frames
/// with map_T_sensor, /map -> trolley::Grid, /trolley/state -> assembly pose; runs one detector
/// frame per leader cloud (with the follower's latest cloud when recent) and publishes
/// /trolley/obstacles. No algorithm here.

#include <boost/thread/recursive_mutex.hpp>
#include <diagnostic_updater/diagnostic_updater.h>
#include <dynamic_reconfigure/server.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nodelet/nodelet.h>
#include <pcl_conversions/pcl_conversions.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <trolley_msgs/AssemblyState.h>
#include <trolley_msgs/ObstacleArray.h>
#include <trolley_obstacle_detect/DetectorConfig.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <mutex>
#include <string>

#include "trolley_common/cloud_layout.h"
#include "trolley_common/ros_conversions.h"
#include "trolley_common/ros_param_table.h"
#include "trolley_obstacle_detect/detector.h"

namespace trolley_obstacle_detect
{

static_assert(static_cast<uint8_t>(TrackClass::kPerson) == trolley_msgs::Obstacle::CLASS_PERSON &&
                  static_cast<uint8_t>(TrackClass::kStatic) == trolley_msgs::Obstacle::CLASS_STATIC &&
                  static_cast<uint8_t>(TrackClass::kUnknown) == trolley_msgs::Obstacle::CLASS_UNKNOWN,
              "TrackClass must mirror trolley_msgs/Obstacle CLASS_*");

class ObstacleDetectNodelet : public nodelet::Nodelet
{
private:
  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    try
    {
      loadParams(pnh);
      detector_.setAssembly(trolley::loadAssembly());
    }
    catch (const std::exception& e)
    {
      // Thrown on: nodelet's loader fails the load, the spawner exits non-zero.
      NODELET_FATAL("trolley_obstacle_detect: invalid configuration, not starting: %s", e.what());
      throw;
    }
    // The updater first: every callback below (clouds, reconfigure) may report through it.
    updater_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh);
    updater_->setHardwareID("trolley_obstacle_detect");
    updater_->add("obstacle detector", this, &ObstacleDetectNodelet::diagnose);
    tf_buffer_ = std::make_unique<tf2_ros::Buffer>(ros::Duration(10.0));
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh);
    obstacles_pub_ = nh.advertise<trolley_msgs::ObstacleArray>("/trolley/obstacles", 5);
    map_sub_ = nh.subscribe("/map", 1, &ObstacleDetectNodelet::mapCb, this);
    state_sub_ = nh.subscribe("/trolley/state", 5, &ObstacleDetectNodelet::stateCb, this);
    leader_sub_ = nh.subscribe("/leader/lidar/points", 2, &ObstacleDetectNodelet::leaderCb, this);
    if (settings_.use_follower)
      follower_sub_ = nh.subscribe("/follower/lidar/points", 2, &ObstacleDetectNodelet::followerCb, this);

    // Live tuning (rqt_reconfigure): starts from the values loaded above.
    reconfigure_server_ = std::make_unique<dynamic_reconfigure::Server<DetectorConfig>>(reconfigure_mutex_, pnh);
    reconfigure_server_->setCallback([this](DetectorConfig& c, uint32_t) { reconfigure(c); });

    diag_timer_ = nh.createTimer(ros::Duration(1.0), [this](const ros::TimerEvent&) {
      std::lock_guard<std::mutex> lock(mutex_);
      updater_->update();
    });
  }

  // ---- parameters ------------------------------------------------------------------------------

  /// Typed reads through the tables (a wrong type, NaN or out of bounds throws naming the key).
  void loadParams(const ros::NodeHandle& pnh)
  {
    detector_.setParams(trolley::loadParams(pnh, detectorParamTable()));  // validated by setParams()
    const TrackerParams tracker = trolley::loadParams(ros::NodeHandle(pnh, "tracker"), trackerParamTable());
    detector_.setTrackerParams(tracker);
    settings_ = trolley::loadParams(pnh, nodeSettingsTable());
    tf_wait_ = settings_.tf_wait;
  }

  /// dynamic_reconfigure: cfg/Detector.cfg's keys are entries of detectorParamTable() (filters,
  /// clustering, classification) or nodeSettingsTable() (timing); changed keys are applied, each
  /// checked as at start-up, a refused key keeps its value (WARN, reported back).
  void reconfigure(DetectorConfig& c)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    DetectorParams p = detector_.params();
    const trolley::ReconfigureResult r = trolley::reconfigure(
        detectorParamTable(), c, p, [](const DetectorParams& q) { q.validate(); }, "trolley_obstacle_detect");
    if (!r.applied.empty())
      detector_.setParams(p);  // validated above
    trolley::reconfigure(nodeSettingsTable(), c, settings_, {}, "trolley_obstacle_detect");
    tf_wait_ = settings_.tf_wait;
  }

  // ---- inputs ----------------------------------------------------------------------------------

  void mapCb(const nav_msgs::OccupancyGrid::ConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!msg->header.frame_id.empty() && msg->header.frame_id != settings_.map_frame)
      NODELET_WARN("trolley_obstacle_detect: /map in frame '%s', expected '%s'; using it as '%s'",
                   msg->header.frame_id.c_str(), settings_.map_frame.c_str(), settings_.map_frame.c_str());
    try
    {
      detector_.setMap(trolley::fromMsg(*msg));
      map_error_.clear();
      NODELET_INFO("trolley_obstacle_detect: map %ux%u at %.3f m", msg->info.width, msg->info.height,
                   msg->info.resolution);
    }
    catch (const std::invalid_argument& e)
    {
      map_error_ = e.what();
      NODELET_ERROR("trolley_obstacle_detect: /map rejected: %s", e.what());
    }
  }

  void stateCb(const trolley_msgs::AssemblyState::ConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    state_ = *msg;
    have_state_ = true;
  }

  /// Waits up to tf_wait (ROS time) for tf map -> sensor at the cloud's stamp, outside the lock (the
  /// buffer is thread-safe): the odometry behind it comes over CAN a few ms after the scan, and the
  /// older pose that sensorPose() falls back to puts the walls 0.2-0.3 m off the map during a turn
  /// in place (phantom obstacles).
  void waitForPose(const sensor_msgs::PointCloud2& cloud) const
  {
    const double wait = tf_wait_.load();
    if (wait > 0.0 && !cloud.header.frame_id.empty())
      tf_buffer_->canTransform(settings_.map_frame, cloud.header.frame_id, cloud.header.stamp, ros::Duration(wait));
  }

  /// Follower cloud: completes a pending leader frame, or drives frames alone when the leader is silent.
  void followerCb(const sensor_msgs::PointCloud2::ConstPtr& msg)
  {
    waitForPose(*msg);
    std::lock_guard<std::mutex> lock(mutex_);
    follower_cloud_ = msg;
    last_follower_ = msg->header.stamp;
    if (first_follower_.isZero() || msg->header.stamp < first_follower_)
      first_follower_ = msg->header.stamp;
    if (pending_leader_)
    {
      if (std::fabs((msg->header.stamp - pending_leader_->header.stamp).toSec()) <= settings_.follower_max_age)
      {
        process(pending_leader_, msg);
        pending_leader_.reset();
        follower_cloud_.reset();
      }
      return;
    }
    const ros::Time since = last_leader_.isZero() ? first_follower_ : last_leader_;
    if ((msg->header.stamp - since).toSec() > settings_.primary_timeout)
    {
      NODELET_WARN_THROTTLE(5.0, "trolley_obstacle_detect: no leader cloud for %.1f s; using the follower's alone",
                            settings_.primary_timeout);
      process(msg, nullptr);
      follower_cloud_.reset();
    }
  }

  /// Leader cloud: a frame with the follower's cloud of the same scan time (within pair_tolerance);
  /// if that has not arrived yet, the frame waits for it (until the next leader cloud at most).
  void leaderCb(const sensor_msgs::PointCloud2::ConstPtr& msg)
  {
    waitForPose(*msg);
    std::lock_guard<std::mutex> lock(mutex_);
    last_leader_ = msg->header.stamp;
    const bool follower_alive = settings_.use_follower && !last_follower_.isZero() &&
                                (msg->header.stamp - last_follower_).toSec() <= settings_.primary_timeout;
    auto recent = [&](const sensor_msgs::PointCloud2::ConstPtr& leader, double tolerance) {
      return follower_cloud_ && std::fabs((leader->header.stamp - follower_cloud_->header.stamp).toSec()) <= tolerance;
    };
    if (pending_leader_)  // its follower cloud never came: run it with what there is
    {
      process(pending_leader_, recent(pending_leader_, settings_.follower_max_age) ? follower_cloud_ : nullptr);
      pending_leader_.reset();
    }
    if (!follower_alive)
      process(msg, nullptr);
    else if (recent(msg, settings_.pair_tolerance))
    {
      process(msg, follower_cloud_);
      follower_cloud_.reset();
    }
    else
      pending_leader_ = msg;
  }

  // ---- one frame ---------------------------------------------------------------------------------

  /// map_T_sensor at the cloud's stamp (see waitForPose), else the latest transform when within
  /// tf_tolerance.
  bool sensorPose(const sensor_msgs::PointCloud2& cloud, Eigen::Isometry3d& T)
  {
    try
    {
      geometry_msgs::TransformStamped tf;
      if (tf_buffer_->canTransform(settings_.map_frame, cloud.header.frame_id, cloud.header.stamp))
        tf = tf_buffer_->lookupTransform(settings_.map_frame, cloud.header.frame_id, cloud.header.stamp);
      else
      {
        tf = tf_buffer_->lookupTransform(settings_.map_frame, cloud.header.frame_id, ros::Time(0));
        const double gap = std::fabs((tf.header.stamp - cloud.header.stamp).toSec());
        if (!tf.header.stamp.isZero() && gap > settings_.tf_tolerance)  // stamp 0 = static transform
        {
          NODELET_WARN_THROTTLE(2.0, "trolley_obstacle_detect: tf %s -> %s is %.2f s away from the cloud; skipped",
                                settings_.map_frame.c_str(), cloud.header.frame_id.c_str(), gap);
          return false;
        }
      }
      T = tf2::transformToEigen(tf);
      return T.matrix().allFinite();
    }
    catch (const tf2::TransformException& e)
    {
      NODELET_WARN_THROTTLE(2.0, "trolley_obstacle_detect: no tf %s -> %s: %s", settings_.map_frame.c_str(),
                            cloud.header.frame_id.c_str(), e.what());
      return false;
    }
  }

  /// The shared layout and coverage checks (trolley::checkScan) before anything reads the cloud:
  /// a malformed cloud (it crashed the manager in pcl::fromROSMsg) or a blind LiDAR (too few
  /// returns: "0 obstacles" would read as a clear scene) is logged, counted and drops the frame.
  bool usableCloud(const sensor_msgs::PointCloud2& msg)
  {
    const trolley::ScanCheck check = trolley::checkScan(msg.data.data(), trolley::layoutOf(msg),
                                                        detector_.params().coverage);
    last_returns_ = check.coverage.returns;
    if (check.ok())
      return true;
    ++(check.status == trolley::ScanStatus::kMalformed ? malformed_clouds_ : sparse_clouds_);
    last_cloud_fault_ = "'" + msg.header.frame_id + "': " + check.message;
    NODELET_ERROR_THROTTLE(2.0, "trolley_obstacle_detect: cloud %s; not publishing obstacles for this scan",
                           last_cloud_fault_.c_str());
    return false;
  }

  /// Adds a cloud that passed usableCloud(); false without its sensor pose.
  bool addCloud(const sensor_msgs::PointCloud2& msg)
  {
    Eigen::Isometry3d T;
    if (!sensorPose(msg, T))
      return false;
    bool has_float_intensity = false;
    for (const sensor_msgs::PointField& f : msg.fields)
      has_float_intensity = has_float_intensity ||
                            (f.name == "intensity" && f.datatype == sensor_msgs::PointField::FLOAT32);
    if (has_float_intensity)
      pcl::fromROSMsg(msg, cloud_);
    else
    {
      pcl::PointCloud<pcl::PointXYZ> xyz;
      pcl::fromROSMsg(msg, xyz);
      pcl::copyPointCloud(xyz, cloud_);
    }
    detector_.addCloud(cloud_, T);
    return true;
  }

  void process(const sensor_msgs::PointCloud2::ConstPtr& primary, const sensor_msgs::PointCloud2::ConstPtr& secondary)
  {
    // Either LiDAR malformed or blind: no ObstacleArray for this scan, and the diagnostics say so at once.
    if (!usableCloud(*primary) || (secondary && !usableCloud(*secondary)))
    {
      updater_->force_update();
      return;
    }
    last_cloud_fault_.clear();
    if (!detector_.hasMap())
    {
      NODELET_WARN_THROTTLE(5.0, "trolley_obstacle_detect: no valid /map yet%s; not publishing",
                            map_error_.empty() ? "" : (" (" + map_error_ + ")").c_str());
      return;
    }
    const double state_age = have_state_ ? (primary->header.stamp - state_.header.stamp).toSec() : 1e9;
    const bool finite_poses = std::isfinite(state_.leader.x) && std::isfinite(state_.leader.y) &&
                              std::isfinite(state_.leader.theta) && std::isfinite(state_.follower.x) &&
                              std::isfinite(state_.follower.y) && std::isfinite(state_.follower.theta);
    if (!have_state_ || !state_.valid || std::fabs(state_age) > settings_.state_timeout || !finite_poses)
    {
      NODELET_WARN_THROTTLE(2.0, "trolley_obstacle_detect: no valid, recent /trolley/state (%s); not publishing",
                            have_state_ ? (!state_.valid  ? state_.status.c_str()
                                           : finite_poses ? "stale"
                                                          : "non-finite pose")
                                        : "none yet");
      return;
    }
    const auto t0 = std::chrono::steady_clock::now();
    detector_.setAssemblyPose({ state_.leader.x, state_.leader.y, state_.leader.theta },
                              { state_.follower.x, state_.follower.y, state_.follower.theta });
    detector_.beginFrame();
    if (!addCloud(*primary))
      return;
    if (secondary)
      addCloud(*secondary);
    const std::vector<Track> tracks = detector_.endFrame(primary->header.stamp.toSec());

    trolley_msgs::ObstacleArray out;
    out.header.stamp = primary->header.stamp;
    out.header.frame_id = settings_.map_frame;
    out.obstacles.reserve(tracks.size());
    for (const Track& t : tracks)
    {
      trolley_msgs::Obstacle o;
      o.id = t.id;
      o.classification = static_cast<uint8_t>(classify(t));  // TrackClass values are the CLASS_* codes
      o.position.x = t.x;
      o.position.y = t.y;
      o.velocity.x = t.vx;
      o.velocity.y = t.vy;
      o.radius = t.radius;
      o.confidence = t.confidence;
      for (int k = 0; k < 4; ++k)
      {
        o.position_covariance[k] = t.position_covariance[k];
        o.velocity_covariance[k] = t.velocity_covariance[k];
      }
      o.still_time = t.still_time;
      out.obstacles.push_back(o);
    }
    obstacles_pub_.publish(out);
    last_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    ++frames_;
    last_count_ = out.obstacles.size();
    updater_->update();
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat)
  {
    using diagnostic_msgs::DiagnosticStatus;
    // Called from process() with mutex_ held, or from the updater's timer.
    if (!last_cloud_fault_.empty())
      stat.summary(DiagnosticStatus::ERROR, "not publishing: cloud " + last_cloud_fault_);
    else if (!detector_.hasMap())
      stat.summary(DiagnosticStatus::WARN, "no map");
    else if (frames_ == 0)
      stat.summary(DiagnosticStatus::WARN, "no frame processed yet");
    else
      stat.summary(DiagnosticStatus::OK, std::to_string(last_count_) + " obstacles");
    const FrameStats& s = detector_.stats();
    stat.add("frames", frames_);
    stat.add("last frame [ms]", last_ms_);
    stat.add("points", s.points);
    stat.add("ground/ceiling", s.ground);
    stat.add("map background", s.map);
    stat.add("assembly", s.assembly);
    stat.add("foreground", s.foreground);
    stat.add("clusters", s.clusters);
    stat.add("large clusters dropped", s.large_clusters);
    stat.add("last valid returns", last_returns_);
    stat.add("malformed clouds", malformed_clouds_);
    stat.add("sparse clouds", sparse_clouds_);
  }

  std::mutex mutex_;
  Detector detector_;
  std::string map_error_;
  NodeSettings settings_;                ///< frames and timing (config/obstacles.yaml, cfg/Detector.cfg timing)
  std::atomic<double> tf_wait_{ 0.05 };  ///< settings_.tf_wait, read outside the lock (waitForPose)
  boost::recursive_mutex reconfigure_mutex_;
  std::unique_ptr<dynamic_reconfigure::Server<DetectorConfig>> reconfigure_server_;
  trolley_msgs::AssemblyState state_;
  bool have_state_{ false };
  sensor_msgs::PointCloud2::ConstPtr follower_cloud_, pending_leader_;
  ros::Time last_leader_, last_follower_, first_follower_;
  pcl::PointCloud<pcl::PointXYZI> cloud_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  ros::Publisher obstacles_pub_;
  ros::Subscriber map_sub_, state_sub_, leader_sub_, follower_sub_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  ros::Timer diag_timer_;
  double last_ms_{ 0.0 };
  std::size_t frames_{ 0 }, last_count_{ 0 };
  std::size_t last_returns_{ 0 };                           ///< valid returns of the last cloud checked
  std::size_t malformed_clouds_{ 0 }, sparse_clouds_{ 0 };  ///< clouds that dropped their scan
  std::string last_cloud_fault_;  ///< why the last scan was dropped ("'<frame>': ..."); empty once one is used
};

}  // namespace trolley_obstacle_detect

PLUGINLIB_EXPORT_CLASS(trolley_obstacle_detect::ObstacleDetectNodelet, nodelet::Nodelet)
