/// @file base_driver_nodelet.cpp
/// Adapter: cmd_vel / e_stop in, odom + tf + /diagnostics out, BaseDriver::update() on a ROS-time
/// timer (so it runs on /clock in simulation). No protocol logic here.

#include <diagnostic_updater/diagnostic_updater.h>
#include <geometry_msgs/TransformStamped.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <std_msgs/Bool.h>
#include <std_srvs/SetBool.h>
#include <tf2_ros/transform_broadcaster.h>

#include <array>
#include <cmath>
#include <memory>
#include <mutex>

#include "ros_params.h"
#include "trolley_base_driver/base_driver.h"

namespace trolley
{
namespace base_driver
{

class BaseDriverNodelet : public nodelet::Nodelet
{
private:
  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    // Bad configuration: FATAL naming the key, then throw out of onInit() so that the manager's
    // load_nodelet fails and the spawner exits non-zero (a driver that half-starts is worse).
    try
    {
      robot_ = "leader";
      readText(pnh, "robot", robot_);
      odom_frame_ = robot_ + "/odom";
      base_frame_ = robot_ + "/base_link";
      readText(pnh, "odom_frame_id", odom_frame_);
      readText(pnh, "base_frame_id", base_frame_);
      readBool(pnh, "publish_tf", publish_tf_);
      readDiagonal(pnh, "pose_covariance_diagonal", pose_cov_);
      readDiagonal(pnh, "twist_covariance_diagonal", twist_cov_);
      params_ = loadDriverParams(pnh);
      transport_ = makeTransport(pnh, 20001, 20002);
      openUdpOrThrow(pnh, *transport_);  // a second instance on our port fails here, clearly
      driver_ = std::make_unique<BaseDriver>(params_, transport_);
    }
    catch (const std::exception& e)
    {
      NODELET_FATAL("%s base driver: %s; not starting", robot_.c_str(), e.what());
      throw std::runtime_error(robot_ + " base driver: " + e.what());
    }
    odom_pub_ = nh.advertise<nav_msgs::Odometry>("odom", 20);
    cmd_sub_ = nh.subscribe("cmd_vel", 10, &BaseDriverNodelet::onCmd, this, ros::TransportHints().tcpNoDelay());
    estop_sub_ = nh.subscribe("e_stop", 2, &BaseDriverNodelet::onEStop, this);
    estop_srv_ = nh.advertiseService("e_stop", &BaseDriverNodelet::onEStopService, this);
    updater_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh);
    updater_->setHardwareID(robot_ + " chassis (" + transport_->describe() + ")");
    updater_->add(robot_ + " base driver", this, &BaseDriverNodelet::diagnose);
    timer_ = nh.createTimer(ros::Duration(params_.control_period), &BaseDriverNodelet::onTimer, this);
    NODELET_INFO("%s base driver on %s: nodes %d/%d, %.0f Hz, watchdog %.2f s; master node %d, heartbeat "
                 "%.0f ms, drives quick-stop after %.0f ms without it or %.0f ms without RPDO",
                 robot_.c_str(), transport_->describe().c_str(), params_.left.node_id, params_.right.node_id,
                 1.0 / params_.control_period, params_.cmd_timeout, params_.master_node_id,
                 params_.master_heartbeat_period * 1000.0, params_.master_heartbeat_timeout * 1000.0,
                 params_.rpdo_deadline * 1000.0);
  }

  /// One log line per core event (the core throttles repeats on ROS time).
  void logEvents()
  {
    for (const DriverEvent& e : driver_->takeEvents())
    {
      switch (e.level)
      {
        case DriverStatus::kError:
          NODELET_ERROR("%s base driver: %s", robot_.c_str(), e.text.c_str());
          break;
        case DriverStatus::kWarn:
          NODELET_WARN("%s base driver: %s", robot_.c_str(), e.text.c_str());
          break;
        default:
          NODELET_INFO("%s base driver: %s", robot_.c_str(), e.text.c_str());
          break;
      }
    }
  }

  /// Restarts the core if ROS time jumped backwards (simulation reset).
  bool checkTime(const ros::Time& now)
  {
    if (!last_time_.isZero() && now + ros::Duration(1.0) < last_time_)
    {
      NODELET_WARN("%s base driver: time jumped back %.3f s -> restarting the driver core", robot_.c_str(),
                   (last_time_ - now).toSec());
      logEvents();
      transport_->close();
      driver_ = std::make_unique<BaseDriver>(params_, transport_);
      last_odom_stamp_ = ros::Time();
    }
    last_time_ = now;
    return !now.isZero();
  }

  void onCmd(const geometry_msgs::Twist::ConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const ros::Time now = ros::Time::now();
    if (!checkTime(now))
      return;
    const CommandResult r = driver_->setCommand(msg->linear.x, msg->angular.z, now.toSec());
    if (r == CommandResult::kAccepted)
      return;
    if (r == CommandResult::kClamped)
      NODELET_WARN_THROTTLE(2.0, "%s cmd_vel (%.3f m/s, %.3f rad/s) %s", robot_.c_str(), msg->linear.x, msg->angular.z,
                            toString(r));
    else
      NODELET_WARN_THROTTLE(1.0, "%s cmd_vel (%f, %f) %s", robot_.c_str(), msg->linear.x, msg->angular.z, toString(r));
  }

  void setEStop(bool engaged)
  {
    const ros::Time now = ros::Time::now();
    if (engaged != driver_->estopEngaged())
    {
      if (engaged)
        NODELET_WARN("%s e-stop ENGAGED: quick stop", robot_.c_str());
      else
        NODELET_INFO("%s e-stop released: the drives re-enable on the next cmd_vel", robot_.c_str());
    }
    driver_->setEStop(engaged, now.toSec());
  }

  void onEStop(const std_msgs::Bool::ConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    setEStop(msg->data);
  }

  bool onEStopService(std_srvs::SetBool::Request& req, std_srvs::SetBool::Response& res)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    setEStop(req.data);
    res.success = true;
    res.message = req.data ? "e-stop engaged" : "e-stop released";
    return true;
  }

  void onTimer(const ros::TimerEvent&)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const ros::Time now = ros::Time::now();
    if (!checkTime(now))
      return;
    driver_->update(now.toSec());
    logEvents();
    double stamp = 0.0;
    // On /clock the timer can fire twice within one clock tick: publish each odometry stamp once
    // (tf2 rejects repeated stamps).
    if (driver_->takeOdometry(stamp) && ros::Time(stamp) > last_odom_stamp_)
    {
      last_odom_stamp_ = ros::Time(stamp);
      publishOdometry(last_odom_stamp_);
    }
    updater_->update();
  }

  void publishOdometry(const ros::Time& stamp)
  {
    const Odometry& o = driver_->odometry();
    nav_msgs::Odometry msg;
    msg.header.stamp = stamp;
    msg.header.frame_id = odom_frame_;
    msg.child_frame_id = base_frame_;
    msg.pose.pose.position.x = o.x();
    msg.pose.pose.position.y = o.y();
    msg.pose.pose.orientation.z = std::sin(0.5 * o.yaw());
    msg.pose.pose.orientation.w = std::cos(0.5 * o.yaw());
    msg.twist.twist.linear.x = o.linear();
    msg.twist.twist.angular.z = o.angular();
    for (std::size_t i = 0; i < 6; ++i)
    {
      msg.pose.covariance[i * 7] = pose_cov_[i];
      msg.twist.covariance[i * 7] = twist_cov_[i];
    }
    odom_pub_.publish(msg);
    if (publish_tf_)
    {
      geometry_msgs::TransformStamped t;
      t.header = msg.header;
      t.child_frame_id = base_frame_;
      t.transform.translation.x = o.x();
      t.transform.translation.y = o.y();
      t.transform.rotation = msg.pose.pose.orientation;
      tf_.sendTransform(t);
    }
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat)
  {
    // called from updater_->update() inside onTimer (mutex held)
    const DriverStatus s = driver_->status(ros::Time::now().toSec());
    driver_->acknowledgeReport();  // every latched fault goes out once with this report
    const uint8_t level = s.level == DriverStatus::kError  ? diagnostic_msgs::DiagnosticStatus::ERROR
                          : s.level == DriverStatus::kWarn ? diagnostic_msgs::DiagnosticStatus::WARN
                                                           : diagnostic_msgs::DiagnosticStatus::OK;
    stat.summary(level, s.message);
    for (const auto& kv : s.values)
      stat.add(kv.first, kv.second);
    const Odometry& o = driver_->odometry();
    stat.add("odometry x [m]", o.x());
    stat.add("odometry y [m]", o.y());
    stat.add("odometry yaw [rad]", o.yaw());
  }

  std::mutex mutex_;
  std::string robot_, odom_frame_, base_frame_;
  bool publish_tf_{ true };
  std::array<double, 6> pose_cov_{ { 1e-3, 1e-3, 1e6, 1e6, 1e6, 1e-2 } };
  std::array<double, 6> twist_cov_{ { 1e-3, 1e-3, 1e6, 1e6, 1e6, 1e-2 } };
  BaseDriverParams params_;
  std::shared_ptr<can::Transport> transport_;
  std::unique_ptr<BaseDriver> driver_;
  ros::Publisher odom_pub_;
  ros::Subscriber cmd_sub_, estop_sub_;
  ros::ServiceServer estop_srv_;
  ros::Timer timer_;
  tf2_ros::TransformBroadcaster tf_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  ros::Time last_time_;
  ros::Time last_odom_stamp_;  ///< stamp of the last published odometry
};

}  // namespace base_driver
}  // namespace trolley

PLUGINLIB_EXPORT_CLASS(trolley::base_driver::BaseDriverNodelet, nodelet::Nodelet)
