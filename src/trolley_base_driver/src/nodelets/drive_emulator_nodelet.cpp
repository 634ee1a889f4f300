/// @file drive_emulator_nodelet.cpp
/// Adapter for DriveEmulator: the wheel interface between the simulator and the real driver.
///   publishes  wheels/command (sensor_msgs/JointState): velocity [rad/s] commanded by the drives
///              after their ramps, position [rad] = encoder angle reported to the driver;
///   subscribes wheels/state (sensor_msgs/JointState): simulated wheel position [rad] and
///              velocity [rad/s] (with slip) -> encoder counts; without it the drives integrate
///              their own velocity;
///   subscribes ~inject_fault (std_msgs/String): fault requests of the reliability campaign, on
///              ROS (sim) time, grammar in fault_injection.h and the package README:
///              "can_loss fraction=0.3 duration=2.0", "latency delay=0.05 duration=2.0",
///              "emcy code=0x2310 [drive=left|right|both] [duration=S]",
///              "heartbeat_loss duration=1.5 [drive=...]", "dropout ...", "powerloss ...";
///              a malformed request is rejected with an ERROR naming the problem;
///   subscribes ~inject (std_msgs/String): the legacy forms "fault <left|right> <code>",
///              "dropout <left|right> <s>", "powerloss <left|right> <s>" (same parser).

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/String.h>

#include <cmath>
#include <memory>
#include <mutex>

#include "ros_params.h"
#include "trolley_common/ros_param_table.h"
#include "trolley_base_driver/drive_emulator.h"

namespace trolley
{
namespace base_driver
{

namespace
{
/// The emulator nodelet's own keys (its drives' keys are the driver's table, ros_params.h).
struct EmulatorNodeParams
{
  std::string robot{ "leader" };
  double update_rate{ 100.0 };     ///< [Hz]
  double drop_probability{ 0.0 };  ///< frames lost at random [-]
  int seed{ 1 };                   ///< of the loss
};

const trolley::ParamTable<EmulatorNodeParams>& emulatorNodeParamTable()
{
  using E = EmulatorNodeParams;
  static const auto t = trolley::ParamTable<E>()
                            .add("robot", &E::robot, "robot name (leader, follower)", trolley::nonEmpty())
                            .add("update_rate", &E::update_rate, "Hz", "emulation step rate",
                                 trolley::Bounds::positive())
                            .add("drop_probability", &E::drop_probability, "-", "frames lost at random",
                                 trolley::Bounds{ 0.0, 1.0, false, true })
                            .add("seed", &E::seed, "-", "seed of the random loss");
  return t;
}
}  // namespace

class DriveEmulatorNodelet : public nodelet::Nodelet
{
private:
  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    EmulatorNodeParams n;
    robot_ = n.robot;  // named in the FATAL below even when its own key is bad
    try
    {
      trolley::loadParams(pnh, emulatorNodeParamTable(), n);
      robot_ = n.robot;
      loadEmulatorParams(pnh, left_, right_);
      transport_ = makeTransport(pnh, 20002, 20001);
      openUdpOrThrow(pnh, *transport_);
      drop_ = n.drop_probability;
      seed_ = static_cast<unsigned>(n.seed);
      emulator_ = std::make_unique<DriveEmulator>(left_, right_, transport_, drop_, seed_);
    }
    catch (const std::exception& e)
    {
      NODELET_FATAL("%s drive emulator: %s; not starting", robot_.c_str(), e.what());
      throw std::runtime_error(robot_ + " drive emulator: " + e.what());
    }
    joints_[0] = robot_ + "/left_wheel_joint";
    joints_[1] = robot_ + "/right_wheel_joint";
    cmd_pub_ = nh.advertise<sensor_msgs::JointState>("wheels/command", 20);
    state_sub_ = nh.subscribe("wheels/state", 20, &DriveEmulatorNodelet::onWheelState, this,
                              ros::TransportHints().tcpNoDelay());
    inject_sub_ = pnh.subscribe("inject", 10, &DriveEmulatorNodelet::onInject, this);
    inject_fault_sub_ = pnh.subscribe("inject_fault", 10, &DriveEmulatorNodelet::onInject, this);
    timer_ = nh.createTimer(ros::Duration(1.0 / n.update_rate), &DriveEmulatorNodelet::onTimer, this);
    NODELET_INFO("%s drive emulator on %s at %.0f Hz", robot_.c_str(), transport_->describe().c_str(), n.update_rate);
  }

  void onWheelState(const sensor_msgs::JointState::ConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const double now = ros::Time::now().toSec();
    if (msg->position.size() != msg->name.size() ||
        (!msg->velocity.empty() && msg->velocity.size() != msg->name.size()))
    {
      NODELET_WARN_THROTTLE(2.0, "%s wheels/state: position/velocity sizes do not match names; ignored",
                            robot_.c_str());
      return;
    }
    for (std::size_t i = 0; i < msg->name.size(); ++i)
      for (int w = 0; w < 2; ++w)
        if (msg->name[i] == joints_[w])
        {
          const double vel = msg->velocity.empty() ? 0.0 : msg->velocity[i];
          if (!std::isfinite(msg->position[i]) || !std::isfinite(vel))
          {
            NODELET_WARN_THROTTLE(2.0, "%s wheels/state: non-finite value for %s; ignored", robot_.c_str(),
                                  joints_[w].c_str());
            continue;
          }
          emulator_->drive(w).setWheelState(msg->position[i], vel, now);
        }
  }

  void onInject(const std_msgs::String::ConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    FaultRequest r;
    std::string err;
    if (!parseFaultRequest(msg->data, r, err))
    {
      NODELET_ERROR("%s drive emulator: rejected %s", robot_.c_str(), err.c_str());
      return;
    }
    const double now = ros::Time::now().toSec();
    emulator_->inject(r, now);
    NODELET_WARN("%s drive emulator: injected fault '%s' at t = %.3f s", robot_.c_str(), describe(r).c_str(), now);
  }

  void onTimer(const ros::TimerEvent&)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const ros::Time now = ros::Time::now();
    if (now.isZero())
      return;
    if (!last_time_.isZero() && now + ros::Duration(1.0) < last_time_)
    {
      NODELET_WARN("%s drive emulator: time jumped back -> drives power-cycled", robot_.c_str());
      transport_->close();
      emulator_ = std::make_unique<DriveEmulator>(left_, right_, transport_, drop_, seed_);
    }
    last_time_ = now;
    emulator_->update(now.toSec());
    if (!emulator_->transportOpen())
      NODELET_WARN_THROTTLE(5.0, "%s drive emulator: transport down: %s", robot_.c_str(),
                            emulator_->lastError().c_str());
    sensor_msgs::JointState js;
    js.header.stamp = now;
    for (int w = 0; w < 2; ++w)
    {
      js.name.push_back(joints_[w]);
      js.velocity.push_back(emulator_->drive(w).wheelVelocity());
      js.position.push_back(emulator_->drive(w).wheelPosition());
    }
    cmd_pub_.publish(js);
  }

  std::mutex mutex_;
  std::string robot_;
  std::string joints_[2];
  std::shared_ptr<can::Transport> transport_;
  std::unique_ptr<DriveEmulator> emulator_;
  EmulatedDriveParams left_, right_;
  double drop_{ 0.0 };
  unsigned seed_{ 1 };
  ros::Time last_time_;
  ros::Publisher cmd_pub_;
  ros::Subscriber state_sub_, inject_sub_, inject_fault_sub_;
  ros::Timer timer_;
};

}  // namespace base_driver
}  // namespace trolley

PLUGINLIB_EXPORT_CLASS(trolley::base_driver::DriveEmulatorNodelet, nodelet::Nodelet)
