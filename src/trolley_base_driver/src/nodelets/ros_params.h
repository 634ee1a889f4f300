#ifndef TROLLEY_BASE_DRIVER_ROS_PARAMS_H
#define TROLLEY_BASE_DRIVER_ROS_PARAMS_H

/// @file ros_params.h
/// Parameter loading and transport construction shared by the two nodelets (ROS side only).

#include <ros/ros.h>

#include <memory>
#include <string>

#include "trolley_base_driver/base_driver.h"
#include "trolley_base_driver/drive_emulator.h"
#include "trolley_base_driver/transport.h"

namespace trolley
{
namespace base_driver
{

/// Reads BaseDriverParams from the private handle (config/base_driver.yaml) and the wheel
/// geometry from /trolley/assembly; validates (throws std::invalid_argument naming the parameter).
BaseDriverParams loadDriverParams(const ros::NodeHandle& pnh);

/// Emulated drive parameters (node ids, polarity, counts, gear) from the same keys.
void loadEmulatorParams(const ros::NodeHandle& pnh, EmulatedDriveParams& left, EmulatedDriveParams& right);

/// Transport from `transport` ("udp" | "socketcan") and its sub-namespace parameters:
/// udp/local_host, udp/local_port, udp/remote_host, udp/remote_port; socketcan/interface.
/// Throws std::invalid_argument on an unknown transport or bad ports.
std::shared_ptr<can::Transport> makeTransport(const ros::NodeHandle& pnh, int default_local_port,
                                              int default_remote_port);

}  // namespace base_driver
}  // namespace trolley

#endif  // TROLLEY_BASE_DRIVER_ROS_PARAMS_H
