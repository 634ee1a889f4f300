/// @file joint_state_bridge.cpp
/// joint_state_bridge: feeds robot_state_publisher the joint states of one robot, so that every
/// non-fixed joint of urdf/<robot>.urdf has a transform (Debian has no joint_state_publisher):
/// - <robot>/left_wheel_joint, <robot>/right_wheel_joint: positions from `wheels/state`
///   (sensor_msgs/JointState of the simulator or the drive emulator), 0 until one arrives;
/// - <robot>/gripper_joint: the passive joint's angle = stack heading - robot heading = -phi^<robot>
///   from `/trolley/state` (trolley_msgs/AssemblyState) while it is valid, otherwise the last value.
/// Publishes `joint_states` at ~rate [Hz] (ROS time, so it follows /clock in simulation).
/// Parameters: ~robot ("leader" | "follower", required), ~rate (10.0).

#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <trolley_msgs/AssemblyState.h>

#include "trolley_common/ros_param_table.h"
#include "trolley_description/bridge_settings.h"

#include <cmath>
#include <string>

namespace
{

class JointStateBridge
{
public:
  JointStateBridge(ros::NodeHandle& nh, ros::NodeHandle& pnh, const std::string& robot, double rate)
    : robot_(robot)
    , leader_(robot == "leader")
  {
    names_ = { robot + "/left_wheel_joint", robot + "/right_wheel_joint", robot + "/gripper_joint" };
    pub_ = nh.advertise<sensor_msgs::JointState>("joint_states", 10);
    wheels_sub_ = nh.subscribe("wheels/state", 10, &JointStateBridge::wheelsCallback, this);
    state_sub_ = nh.subscribe("/trolley/state", 10, &JointStateBridge::stateCallback, this);
    timer_ = pnh.createTimer(ros::Duration(1.0 / rate), &JointStateBridge::publish, this);
  }

private:
  void wheelsCallback(const sensor_msgs::JointState::ConstPtr& msg)
  {
    if (msg->position.size() != msg->name.size())
    {
      ROS_WARN_THROTTLE(5.0, "joint_state_bridge: %s/wheels/state has %zu names but %zu positions; ignored",
                        robot_.c_str(), msg->name.size(), msg->position.size());
      return;
    }
    for (std::size_t i = 0; i < msg->name.size(); ++i)
      for (std::size_t k = 0; k < 2; ++k)
        if (msg->name[i] == names_[k])
        {
          if (std::isfinite(msg->position[i]))
            position_[k] = msg->position[i];
          else
            ROS_WARN_THROTTLE(5.0, "joint_state_bridge: non-finite position for %s ignored", names_[k].c_str());
        }
  }

  void stateCallback(const trolley_msgs::AssemblyState::ConstPtr& msg)
  {
    if (!msg->valid)
      return;
    const double phi = leader_ ? msg->phi_leader : msg->phi_follower;
    if (!std::isfinite(phi))
    {
      ROS_WARN_THROTTLE(5.0, "joint_state_bridge: non-finite bearing in /trolley/state ignored");
      return;
    }
    position_[2] = -phi;
  }

  void publish(const ros::TimerEvent& /*event*/)
  {
    sensor_msgs::JointState js;
    js.header.stamp = ros::Time::now();
    js.name = names_;
    js.position.assign(position_, position_ + 3);
    pub_.publish(js);
  }

  std::string robot_;
  bool leader_;
  std::vector<std::string> names_;
  double position_[3]{ 0.0, 0.0, 0.0 };  ///< left wheel, right wheel [rad], gripper [rad]
  ros::Publisher pub_;
  ros::Subscriber wheels_sub_;
  ros::Subscriber state_sub_;
  ros::Timer timer_;
};

}  // namespace

int main(int argc, char** argv)
{
  ros::init(argc, argv, "joint_state_bridge");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  trolley_description::BridgeSettings settings;
  try
  {
    // strict: `rate: abc`, `.nan` or `robot: middle` is an error naming the key, not the default without a word
    settings = trolley::loadParams(pnh, trolley_description::bridgeSettingsTable());
  }
  catch (const trolley::ParamError& e)
  {
    ROS_FATAL("joint_state_bridge: %s", e.what());
    return 1;
  }
  JointStateBridge bridge(nh, pnh, settings.robot, settings.rate);
  ros::spin();
  return 0;
}
