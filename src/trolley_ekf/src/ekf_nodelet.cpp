/// @file ekf_nodelet.cpp
/// trolley_ekf/EkfNodelet: adapts trolley_ekf::AsyncFilter to ROS. Converts the localization
/// poses, odometry and marker messages into filter events, publishes /trolley/state and tf
/// map -> assembly at `rate` on ROS time, and reports per-sensor diagnostics. No algorithm here.

#include <diagnostic_updater/diagnostic_updater.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <tf2/utils.h>
#include <tf2_ros/transform_broadcaster.h>
#include <trolley_msgs/AssemblyState.h>

#include <array>
#include <cmath>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <cctype>
#include <cmath>
#include <string>

#include "trolley_common/ros_conversions.h"
#include "trolley_common/ros_param_table.h"
#include "trolley_ekf/async_filter.h"
#include "trolley_ekf/node_settings.h"
#include "trolley_ekf/sensor_health.h"

namespace trolley_ekf
{

using trolley::ClockReading;

namespace
{

/// The filter's and the node's parameters from the private namespace (config/ekf.yaml), through
/// their tables: a wrong type, NaN or a value out of bounds throws trolley::ParamError naming the key.
EkfParams loadFilterParams(const ros::NodeHandle& pnh)
{
  const EkfParams p = trolley::loadParams(pnh, trolley_ekf::ekfParamTable());
  p.validate();
  return p;
}

NodeSettings loadSettings(const ros::NodeHandle& pnh)
{
  const NodeSettings s = trolley::loadParams(pnh, trolley_ekf::nodeSettingsTable());
  s.validate();
  return s;
}

/// Both clocks now: ROS time (sim time in simulation) and the steady wall clock (staleness.h).
ClockReading clocksNow()
{
  return ClockReading{ ros::Time::now().toSec(), ros::SteadyTime::now().toSec() };
}

/// x, y, yaw block of a ROS 6x6 pose covariance (x y z roll pitch yaw).
Eigen::Matrix3d poseCovariance(const boost::array<double, 36>& c)
{
  static constexpr int idx[3] = { 0, 1, 5 };
  Eigen::Matrix3d m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      m(i, j) = c[6 * idx[i] + idx[j]];
  return m;
}

}  // namespace

class EkfNodelet : public nodelet::Nodelet
{
public:
  EkfNodelet() = default;
  ~EkfNodelet() override
  {
    timer_.stop();
    for (auto& s : subs_)
      s.shutdown();
  }

private:
  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    try
    {
      settings_ = loadSettings(pnh);
      filter_ = std::make_unique<AsyncFilter>(loadFilterParams(pnh));
      stack_length_ = trolley::loadAssembly().stackLength();
    }
    catch (const std::exception& e)
    {
      NODELET_FATAL("trolley_ekf: invalid configuration, not starting: %s", e.what());
      throw;
    }

    state_pub_ = nh.advertise<trolley_msgs::AssemblyState>("trolley/state", 10);
    // No Nagle on the 50 Hz odometry and the marker: on the robots they cross the link between the two
    // computers, where a delayed ACK would hold a message up to 40 ms (README, two computers).
    const ros::TransportHints fast = ros::TransportHints().tcpNoDelay();
    subs_.push_back(nh.subscribe<geometry_msgs::PoseWithCovarianceStamped>(
        "leader/localization/pose", 20,
        [this](const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& m) { onPose(*m, Robot::kLeader); },
        ros::VoidConstPtr(), fast));
    subs_.push_back(nh.subscribe<geometry_msgs::PoseWithCovarianceStamped>(
        "follower/localization/pose", 20,
        [this](const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& m) { onPose(*m, Robot::kFollower); },
        ros::VoidConstPtr(), fast));
    subs_.push_back(nh.subscribe<nav_msgs::Odometry>(
        "leader/odom", 50, [this](const nav_msgs::Odometry::ConstPtr& m) { onOdom(*m, Robot::kLeader); },
        ros::VoidConstPtr(), fast));
    subs_.push_back(nh.subscribe<nav_msgs::Odometry>(
        "follower/odom", 50, [this](const nav_msgs::Odometry::ConstPtr& m) { onOdom(*m, Robot::kFollower); },
        ros::VoidConstPtr(), fast));
    subs_.push_back(nh.subscribe<geometry_msgs::PoseWithCovarianceStamped>(
        "trolley/marker", 20, [this](const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& m) { onMarker(*m); },
        ros::VoidConstPtr(), fast));

    diagnostics_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, getName());
    diagnostics_->setHardwareID("trolley_ekf");
    diagnostics_->add("filter", this, &EkfNodelet::diagnoseFilter);
    for (int k = 0; k < trolley_ekf::kSensorCount; ++k)
    {
      const Sensor s = static_cast<Sensor>(k);
      diagnostics_->add(std::string("input ") + trolley_ekf::sensorName(s),
                        [this, s](diagnostic_updater::DiagnosticStatusWrapper& stat) { diagnoseSensor(stat, s); });
    }
    timer_ = nh.createTimer(ros::Duration(1.0 / settings_.rate), &EkfNodelet::onTimer, this);
    NODELET_INFO("trolley_ekf: started (l = %.4f m, rate %.1f Hz, history %.2f s)", stack_length_, settings_.rate,
                 filter_->params().history_length);
  }

  /// Common stamp checks; returns false (and warns) when the message must be dropped.
  bool acceptStamp(const ros::Time& stamp, const char* what)
  {
    if (stamp.isZero())
    {
      NODELET_WARN_THROTTLE(2.0, "trolley_ekf: %s with zero stamp dropped", what);
      return false;
    }
    const ros::Time now = ros::Time::now();
    if (!now.isZero() && stamp.toSec() > now.toSec() + settings_.future_tolerance)
    {
      NODELET_WARN_THROTTLE(2.0, "trolley_ekf: %s stamped %.3f s in the future dropped", what,
                            stamp.toSec() - now.toSec());
      return false;
    }
    return true;
  }

  void report(const AddResult& r, const char* what)
  {
    switch (r.outcome)
    {
      case Outcome::kReset:
        NODELET_WARN("trolley_ekf: %s", r.reason.c_str());
        break;
      case Outcome::kRejectedInvalid:
      case Outcome::kRejectedGate:
      case Outcome::kRejectedTooOld:
        NODELET_WARN_THROTTLE(2.0, "trolley_ekf: %s %s: %s", what, trolley_ekf::outcomeName(r.outcome),
                              r.reason.c_str());
        break;
      default:
        break;
    }
  }

  void onPose(const geometry_msgs::PoseWithCovarianceStamped& m, Robot robot)
  {
    const char* what = robot == Robot::kLeader ? "leader pose" : "follower pose";
    if (m.header.frame_id != settings_.map_frame)
    {
      NODELET_WARN_THROTTLE(2.0, "trolley_ekf: %s in frame '%s' dropped (expected '%s')", what,
                            m.header.frame_id.c_str(), settings_.map_frame.c_str());
      return;
    }
    if (!acceptStamp(m.header.stamp, what))
      return;
    const double yaw = tf2::getYaw(m.pose.pose.orientation);
    const Eigen::Vector3d z(m.pose.pose.position.x, m.pose.pose.position.y, yaw);
    std::lock_guard<std::mutex> lock(mutex_);
    report(filter_->addPose(m.header.stamp.toSec(), robot, z, poseCovariance(m.pose.covariance), clocksNow()), what);
  }

  void onOdom(const nav_msgs::Odometry& m, Robot robot)
  {
    const char* what = robot == Robot::kLeader ? "leader odom" : "follower odom";
    if (!acceptStamp(m.header.stamp, what))
      return;
    std::lock_guard<std::mutex> lock(mutex_);
    report(filter_->addOdometry(m.header.stamp.toSec(), robot, m.twist.twist.linear.x, m.twist.twist.angular.z,
                                clocksNow()),
           what);
  }

  void onMarker(const geometry_msgs::PoseWithCovarianceStamped& m)
  {
    if (m.header.frame_id != settings_.follower_base_frame)
    {
      NODELET_WARN_THROTTLE(2.0, "trolley_ekf: marker in frame '%s' dropped (expected '%s')", m.header.frame_id.c_str(),
                            settings_.follower_base_frame.c_str());
      return;
    }
    if (!acceptStamp(m.header.stamp, "marker"))
      return;
    const Eigen::Vector2d z(m.pose.pose.position.x, m.pose.pose.position.y);
    Eigen::Matrix2d R;
    R << m.pose.covariance[0], m.pose.covariance[1], m.pose.covariance[6], m.pose.covariance[7];
    std::lock_guard<std::mutex> lock(mutex_);
    report(filter_->addMarker(m.header.stamp.toSec(), z, R, clocksNow()), "marker");
  }

  /// What the filter reports (a sensor stale or never received, a gate streak) is logged when it changes,
  /// numbers aside, at most once a second, and once when everything is fine again: the state's status
  /// alone left a 3 s marker occlusion without a log line (the soak's marker_occlusion fault).
  void logStatusChange(const std::string& status, bool valid, double wall_now)
  {
    std::string key;
    for (char c : status)
      if (!std::isdigit(static_cast<unsigned char>(c)) && c != '.')
        key += c;
    if (key == logged_status_key_ || (!status.empty() && wall_now - logged_status_wall_ < 1.0))
      return;
    if (!status.empty())
      NODELET_WARN("trolley_ekf: %s%s", status.c_str(), valid ? "" : " (state invalid)");
    else if (!logged_status_key_.empty())
      NODELET_INFO("trolley_ekf: every input fresh again");
    logged_status_key_ = key;
    logged_status_wall_ = wall_now;
  }

  void onTimer(const ros::TimerEvent&)
  {
    const ClockReading clocks = clocksNow();
    const ros::Time now(clocks.ros);
    trolley_msgs::AssemblyState msg;
    trolley_ekf::Estimate est;
    trolley_ekf::Health health;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (now.toSec() < last_now_.toSec() - 1.0)
      {
        NODELET_WARN("trolley_ekf: ROS time jumped back %.2f s: filter reset", last_now_.toSec() - now.toSec());
        filter_->reset();
      }
      last_now_ = now;
      est = filter_->estimate(now.toSec());
      health = filter_->health(clocks);
    }
    const auto g = trolley_ekf::geometry(est.x);
    msg.header.stamp = now;
    msg.header.frame_id = settings_.map_frame;
    msg.leader = trolley::toPose2DMsg(est.x(0), est.x(1), est.x(2));
    msg.follower = trolley::toPose2DMsg(est.x(3), est.x(4), est.x(5));
    msg.reference = trolley::toPose2DMsg(g.ref_x, g.ref_y, g.ref_theta);
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j)
        msg.covariance[6 * i + j] = est.P(i, j);
    msg.v_leader = est.u(0);
    msg.omega_leader = est.u(1);
    msg.v_follower = est.u(2);
    msg.omega_follower = est.u(3);
    msg.l = stack_length_;
    msg.r = g.r;
    msg.e_p = g.r - stack_length_;
    msg.phi_leader = g.phi_leader;
    msg.phi_follower = g.phi_follower;
    msg.valid = health.valid && est.initialized;
    msg.status = health.status;
    state_pub_.publish(msg);
    last_valid_ = msg.valid;
    last_status_ = msg.status;
    logStatusChange(msg.status, msg.valid, std::isfinite(clocks.wall) ? clocks.wall : clocks.ros);

    if (settings_.publish_tf && est.initialized && now > last_tf_stamp_)
    {
      geometry_msgs::TransformStamped tf;
      tf.header.stamp = now;
      tf.header.frame_id = settings_.map_frame;
      tf.child_frame_id = settings_.assembly_frame;
      tf.transform.translation.x = g.ref_x;
      tf.transform.translation.y = g.ref_y;
      tf.transform.rotation = trolley::yawToQuaternion(g.ref_theta);
      tf_broadcaster_.sendTransform(tf);
      last_tf_stamp_ = now;
    }
    diagnostics_->update();
  }

  void diagnoseFilter(diagnostic_updater::DiagnosticStatusWrapper& stat)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const double now = ros::Time::now().toSec();
    const auto est = filter_->estimate(now);
    if (last_valid_)
      stat.summary(last_status_.empty() ? diagnostic_msgs::DiagnosticStatus::OK
                                        : diagnostic_msgs::DiagnosticStatus::WARN,
                   last_status_.empty() ? "estimate valid" : last_status_);
    else
      stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, last_status_.empty() ? "not valid" : last_status_);
    stat.add("leader resets", filter_->resetCount(Robot::kLeader));
    stat.add("follower resets", filter_->resetCount(Robot::kFollower));
    if (filter_->resetCount(Robot::kLeader) + filter_->resetCount(Robot::kFollower) > 0)
    {
      const auto& r = filter_->lastReset();
      stat.addf("last reset", "%s at %.3f s: %.3f m, %.3f rad", r.robot == Robot::kLeader ? "leader" : "follower",
                r.stamp, r.distance, r.yaw);
    }
    stat.addf("leader position std-dev [m]", "%.4f", std::sqrt(std::max(est.P(0, 0), est.P(1, 1))));
    stat.addf("follower position std-dev [m]", "%.4f", std::sqrt(std::max(est.P(3, 3), est.P(4, 4))));
    stat.add("marker gated in a row", filter_->markerRejectionStreak());
    stat.add("leader pose gated in a row", filter_->poseRejectionStreak(Robot::kLeader));
    stat.add("follower pose gated in a row", filter_->poseRejectionStreak(Robot::kFollower));
    stat.add("history events", filter_->historySize());
  }

  void diagnoseSensor(diagnostic_updater::DiagnosticStatusWrapper& stat, Sensor s)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto& st = filter_->stats(s);
    const trolley_ekf::SensorHealth h = health_monitor_.report(*filter_, s, clocksNow());
    switch (h.level)
    {
      case trolley_ekf::HealthLevel::kOk:
        stat.summary(diagnostic_msgs::DiagnosticStatus::OK, h.message);
        break;
      case trolley_ekf::HealthLevel::kWarn:
        stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, h.message);
        break;
      case trolley_ekf::HealthLevel::kError:
        stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, h.message);
        break;
    }
    stat.addf("rate [Hz]", "%.1f", h.rate);
    stat.addf("age [s]", "%.3f", h.age);
    stat.addf("wall age [s]", "%.3f", h.wall_age);
    stat.add("received", st.received);
    stat.add("accepted", st.accepted);
    stat.add("rejected by gate", st.rejected_gate);
    stat.add("rejected invalid", st.rejected_invalid);
    stat.add("rejected too old", st.rejected_old);
    stat.add("late (replayed)", st.replays);
    stat.addf("last mahalanobis^2", "%.2f", st.last_mahalanobis2);
  }

  NodeSettings settings_;
  std::unique_ptr<AsyncFilter> filter_;
  double stack_length_{ 0.0 };
  std::mutex mutex_;
  ros::Publisher state_pub_;
  std::vector<ros::Subscriber> subs_;
  ros::Timer timer_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;
  std::unique_ptr<diagnostic_updater::Updater> diagnostics_;
  ros::Time last_now_;
  ros::Time last_tf_stamp_;
  bool last_valid_{ false };
  std::string last_status_;
  std::string logged_status_key_;      ///< the status last logged, numbers removed
  double logged_status_wall_{ -1e9 };  ///< when it was logged [s]
  trolley_ekf::SensorHealthMonitor health_monitor_;
};

}  // namespace trolley_ekf

PLUGINLIB_EXPORT_CLASS(trolley_ekf::EkfNodelet, nodelet::Nodelet)
