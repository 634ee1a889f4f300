/// @file ekf_nodelet.cpp
/// trolley_ekf/EkfNodelet: adapts trolley::ekf::AsyncFilter to ROS. Converts the localization
/// poses, odometry and marker messages into filter events, publishes /trolley/state and tf
/// map -> assembly at `rate` on ROS time, and reports per-sensor diagnostics. No algorithm here.

#include <diagnostic_updater/diagnostic_updater.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2/utils.h>
#include <tf2_ros/transform_broadcaster.h>
#include <trolley_msgs/AssemblyState.h>

#include <array>
#include <cmath>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>

#include "trolley_common/legacy_param_list.h"
#include "trolley_common/ros_conversions.h"
#include "trolley_ekf/async_filter.h"

namespace trolley_ekf
{

using trolley::ekf::AddResult;
using trolley::ClockReading;
using trolley::ekf::AsyncFilter;
using trolley::ekf::EkfParams;
using trolley::ekf::Outcome;
using trolley::ekf::Robot;
using trolley::ekf::Sensor;

/// ROS-side settings (the filter's own parameters are in EkfParams).
struct NodeSettings
{
  double rate{ 50.0 };                             ///< output rate [Hz] (ROS time)
  std::string map_frame{ "map" };
  std::string assembly_frame{ "assembly" };
  std::string follower_base_frame{ "follower/base_link" };  ///< frame of the marker measurement
  bool publish_tf{ true };
  double future_tolerance{ 0.5 };                  ///< measurements stamped further ahead are rejected [s]

  void validate() const
  {
    if (!std::isfinite(rate) || rate <= 0.0)
      throw std::invalid_argument("ekf parameter 'rate' must be > 0, got " + std::to_string(rate));
    if (map_frame.empty() || assembly_frame.empty() || follower_base_frame.empty())
      throw std::invalid_argument("ekf parameters 'map_frame', 'assembly_frame', 'follower_base_frame' must be set");
    if (!std::isfinite(future_tolerance) || future_tolerance < 0.0)
      throw std::invalid_argument("ekf parameter 'future_tolerance' must be >= 0");
  }
};

namespace
{

EkfParams loadFilterParams(const ros::NodeHandle& pnh)
{
  EkfParams p;
  auto& q = p.process;
  trolley::LegacyParamList()
      .add("process_noise/position", q.position)
      .add("process_noise/yaw", q.yaw)
      .add("process_noise/linear", q.linear)
      .add("process_noise/linear_per_speed2", q.linear_per_speed2)
      .add("process_noise/angular", q.angular)
      .add("process_noise/angular_per_rate2", q.angular_per_rate2)
      .add("process_noise/angular_per_speed2", q.angular_per_speed2)
      .add("process_noise/no_odometry", q.no_odometry)
      .add("max_prediction_step", p.max_prediction_step)
      .add("history_length", p.history_length)
      .add("max_history_events", p.max_history_events)
      .add("pose_gate_chi2", p.pose_gate_chi2)
      .add("marker_gate_chi2", p.marker_gate_chi2)
      .add("jump_distance", p.jump_distance)
      .add("jump_yaw", p.jump_yaw)
      .add("jump_confirmations", p.jump_confirmations)
      .add("stuck_rejections", p.stuck_rejections)
      .add("rejection_warning", p.rejection_warning)
      .add("pose_timeout", p.pose_timeout)
      .add("odom_timeout", p.odom_timeout)
      .add("marker_timeout", p.marker_timeout)
      .add("stale_on_both_clocks", p.stale_on_both_clocks)
      .add("odom_required", p.odom_required)
      .add("marker_required", p.marker_required)
      .add("max_position_stddev", p.max_position_stddev)
      .add("default_pose_stddev_xy", p.default_pose_stddev_xy)
      .add("default_pose_stddev_yaw", p.default_pose_stddev_yaw)
      .add("default_marker_stddev", p.default_marker_stddev)
      .add("min_pose_stddev_xy", p.min_pose_stddev_xy)
      .add("min_pose_stddev_yaw", p.min_pose_stddev_yaw)
      .add("min_marker_stddev", p.min_marker_stddev)
      .add("max_speed", p.max_speed)
      .add("max_yaw_rate", p.max_yaw_rate)
      .load(pnh);
  p.validate();
  return p;
}

NodeSettings loadSettings(const ros::NodeHandle& pnh)
{
  NodeSettings s;
  trolley::LegacyParamList()
      .add("rate", s.rate)
      .add("map_frame", s.map_frame)
      .add("assembly_frame", s.assembly_frame)
      .add("follower_base_frame", s.follower_base_frame)
      .add("publish_tf", s.publish_tf)
      .add("future_tolerance", s.future_tolerance)
      .load(pnh);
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

geometry_msgs::Pose2D pose2D(double x, double y, double theta)
{
  geometry_msgs::Pose2D p;
  p.x = x;
  p.y = y;
  p.theta = theta;
  return p;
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
    subs_.push_back(nh.subscribe<geometry_msgs::PoseWithCovarianceStamped>(
        "leader/localization/pose", 20, [this](const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& m) { onPose(*m, Robot::Leader); }));
    subs_.push_back(nh.subscribe<geometry_msgs::PoseWithCovarianceStamped>(
        "follower/localization/pose", 20, [this](const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& m) { onPose(*m, Robot::Follower); }));
    subs_.push_back(nh.subscribe<nav_msgs::Odometry>("leader/odom", 50,
                                                     [this](const nav_msgs::Odometry::ConstPtr& m) { onOdom(*m, Robot::Leader); }));
    subs_.push_back(nh.subscribe<nav_msgs::Odometry>("follower/odom", 50,
                                                     [this](const nav_msgs::Odometry::ConstPtr& m) { onOdom(*m, Robot::Follower); }));
    subs_.push_back(nh.subscribe<geometry_msgs::PoseWithCovarianceStamped>(
        "trolley/marker", 20, [this](const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& m) { onMarker(*m); }));

    diagnostics_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, getName());
    diagnostics_->setHardwareID("trolley_ekf");
    diagnostics_->add("filter", this, &EkfNodelet::diagnoseFilter);
    for (int k = 0; k < trolley::ekf::kSensorCount; ++k)
    {
      const Sensor s = static_cast<Sensor>(k);
      diagnostics_->add(std::string("input ") + trolley::ekf::sensorName(s),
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
      case Outcome::Reset:
        NODELET_WARN("trolley_ekf: %s", r.reason.c_str());
        break;
      case Outcome::RejectedInvalid:
      case Outcome::RejectedGate:
      case Outcome::RejectedTooOld:
        NODELET_WARN_THROTTLE(2.0, "trolley_ekf: %s %s: %s", what, trolley::ekf::outcomeName(r.outcome),
                              r.reason.c_str());
        break;
      default:
        break;
    }
  }

  void onPose(const geometry_msgs::PoseWithCovarianceStamped& m, Robot robot)
  {
    const char* what = robot == Robot::Leader ? "leader pose" : "follower pose";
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
    const char* what = robot == Robot::Leader ? "leader odom" : "follower odom";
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
      NODELET_WARN_THROTTLE(2.0, "trolley_ekf: marker in frame '%s' dropped (expected '%s')",
                            m.header.frame_id.c_str(), settings_.follower_base_frame.c_str());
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

  void onTimer(const ros::TimerEvent&)
  {
    const ClockReading clocks = clocksNow();
    const ros::Time now(clocks.ros);
    trolley_msgs::AssemblyState msg;
    trolley::ekf::Estimate est;
    trolley::ekf::Health health;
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
    const auto g = trolley::ekf::geometry(est.x);
    msg.header.stamp = now;
    msg.header.frame_id = settings_.map_frame;
    msg.leader = pose2D(est.x(0), est.x(1), est.x(2));
    msg.follower = pose2D(est.x(3), est.x(4), est.x(5));
    msg.reference = pose2D(g.ref_x, g.ref_y, g.ref_theta);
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

    if (settings_.publish_tf && est.initialized && now > last_tf_stamp_)
    {
      geometry_msgs::TransformStamped tf;
      tf.header.stamp = now;
      tf.header.frame_id = settings_.map_frame;
      tf.child_frame_id = settings_.assembly_frame;
      tf.transform.translation.x = g.ref_x;
      tf.transform.translation.y = g.ref_y;
      tf2::Quaternion q;
      q.setRPY(0.0, 0.0, g.ref_theta);
      tf.transform.rotation.x = q.x();
      tf.transform.rotation.y = q.y();
      tf.transform.rotation.z = q.z();
      tf.transform.rotation.w = q.w();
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
      stat.summary(last_status_.empty() ? diagnostic_msgs::DiagnosticStatus::OK : diagnostic_msgs::DiagnosticStatus::WARN,
                   last_status_.empty() ? "estimate valid" : last_status_);
    else
      stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, last_status_.empty() ? "not valid" : last_status_);
    stat.add("leader resets", filter_->resetCount(Robot::Leader));
    stat.add("follower resets", filter_->resetCount(Robot::Follower));
    if (filter_->resetCount(Robot::Leader) + filter_->resetCount(Robot::Follower) > 0)
    {
      const auto& r = filter_->lastReset();
      stat.addf("last reset", "%s at %.3f s: %.3f m, %.3f rad", r.robot == Robot::Leader ? "leader" : "follower",
                r.stamp, r.distance, r.yaw);
    }
    stat.addf("leader position std-dev [m]", "%.4f", std::sqrt(std::max(est.P(0, 0), est.P(1, 1))));
    stat.addf("follower position std-dev [m]", "%.4f", std::sqrt(std::max(est.P(3, 3), est.P(4, 4))));
    stat.add("marker gated in a row", filter_->markerRejectionStreak());
    stat.add("leader pose gated in a row", filter_->poseRejectionStreak(Robot::Leader));
    stat.add("follower pose gated in a row", filter_->poseRejectionStreak(Robot::Follower));
    stat.add("history events", filter_->historySize());
  }

  void diagnoseSensor(diagnostic_updater::DiagnosticStatusWrapper& stat, Sensor s)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const int k = static_cast<int>(s);
    const auto& st = filter_->stats(s);
    const ros::Time now = ros::Time::now();
    double rate = 0.0;
    if (!last_diag_time_[k].isZero() && now > last_diag_time_[k])
      rate = static_cast<double>(st.received - last_received_[k]) / (now - last_diag_time_[k]).toSec();
    const std::uint64_t rejected_recent =
        (st.rejected_gate + st.rejected_invalid + st.rejected_old) - last_rejected_[k];
    last_diag_time_[k] = now;
    last_received_[k] = st.received;
    last_rejected_[k] = st.rejected_gate + st.rejected_invalid + st.rejected_old;

    const auto& p = filter_->params();
    const bool is_pose = s == Sensor::LeaderPose || s == Sensor::FollowerPose;
    const bool is_odom = s == Sensor::LeaderOdom || s == Sensor::FollowerOdom;
    const bool required = is_pose || (is_odom && p.odom_required) || (s == Sensor::Marker && p.marker_required);
    const trolley::Age a = filter_->age(s, ClockReading{ now.toSec(), ros::SteadyTime::now().toSec() });
    const double age = st.ever_received() ? a.ros : -1.0;
    const auto bad = required ? diagnostic_msgs::DiagnosticStatus::ERROR : diagnostic_msgs::DiagnosticStatus::WARN;
    if (!st.ever_received())
      stat.summary(bad, "never received");
    else if (a.freshness == trolley::Freshness::Stale)
      stat.summaryf(bad, "stale %.2f s (wall %.2f s)", a.ros, a.wall);
    else if (rejected_recent > 0)
      stat.summaryf(diagnostic_msgs::DiagnosticStatus::WARN, "%llu rejected since last report",
                    static_cast<unsigned long long>(rejected_recent));
    else
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "ok");
    stat.addf("rate [Hz]", "%.1f", rate);
    stat.addf("age [s]", "%.3f", age);
    stat.addf("wall age [s]", "%.3f", st.ever_received() ? a.wall : -1.0);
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
  std::array<ros::Time, trolley::ekf::kSensorCount> last_diag_time_;
  std::array<std::uint64_t, trolley::ekf::kSensorCount> last_received_{};
  std::array<std::uint64_t, trolley::ekf::kSensorCount> last_rejected_{};
};

}  // namespace trolley_ekf

PLUGINLIB_EXPORT_CLASS(trolley_ekf::EkfNodelet, nodelet::Nodelet)
