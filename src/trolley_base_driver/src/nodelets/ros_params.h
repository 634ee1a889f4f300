#ifndef TROLLEY_BASE_DRIVER_ROS_PARAMS_H
#define TROLLEY_BASE_DRIVER_ROS_PARAMS_H

/// @file ros_params.h
/// Parameter loading and transport construction shared by the two nodelets (ROS side only).
/// Every read is typed: a key that is present with the wrong type ("abc" for a number, 1.5 for
/// an integer), or a NaN/inf number, throws std::invalid_argument naming the key -- where
/// `pnh.param()` would silently keep the default. Absent keys keep the struct defaults.

#include <ros/ros.h>
#include <xmlrpcpp/XmlRpcValue.h>

#include <array>
#include <memory>
#include <string>

#include "trolley_base_driver/base_driver.h"
#include "trolley_base_driver/drive_emulator.h"
#include "trolley_base_driver/transport.h"

namespace trolley
{
namespace base_driver
{

// --- typed conversions of one parameter value (no master needed: unit-tested directly)
/// A finite number (int or double). Throws naming `key` otherwise.
double toNumber(const XmlRpc::XmlRpcValue& v, const std::string& key);
/// An integer (a double is refused, even 1.0: it is a typo or a unit mix-up).
int toInteger(const XmlRpc::XmlRpcValue& v, const std::string& key);
bool toBool(const XmlRpc::XmlRpcValue& v, const std::string& key);
std::string toText(const XmlRpc::XmlRpcValue& v, const std::string& key);
/// "'abc' (a string)", "1.5 (a double)", "a list of 3" -- for error messages.
std::string describeValue(const XmlRpc::XmlRpcValue& v);

// --- reads from the private handle; false when the key is absent (out unchanged)
bool readNumber(const ros::NodeHandle& pnh, const std::string& key, double& out);
bool readInteger(const ros::NodeHandle& pnh, const std::string& key, int& out);
bool readBool(const ros::NodeHandle& pnh, const std::string& key, bool& out);
bool readText(const ros::NodeHandle& pnh, const std::string& key, std::string& out);
/// A list of exactly 6 finite numbers >= 0 (a covariance diagonal).
bool readDiagonal(const ros::NodeHandle& pnh, const std::string& key, std::array<double, 6>& out);

/// Reads BaseDriverParams from the private handle (config/base_driver.yaml) and the wheel
/// geometry from /trolley/assembly; validates (throws std::invalid_argument naming the key).
BaseDriverParams loadDriverParams(const ros::NodeHandle& pnh);

/// Emulated drive parameters (node ids, polarity, counts, gear) from the same keys.
void loadEmulatorParams(const ros::NodeHandle& pnh, EmulatedDriveParams& left, EmulatedDriveParams& right);

/// Transport from `transport` ("udp" | "socketcan") and its sub-namespace parameters:
/// udp/local_host, udp/local_port, udp/remote_host, udp/remote_port; socketcan/interface.
/// Throws std::invalid_argument on an unknown transport or bad ports.
std::shared_ptr<can::Transport> makeTransport(const ros::NodeHandle& pnh, int default_local_port,
                                              int default_remote_port);

/// Opens a UDP transport at start-up so that a port conflict (a second instance) fails the
/// nodelet at once: throws std::runtime_error with the bind error (naming address and port).
/// Other transports are left to the core, which retries with back-off (CAN may come up later).
void openUdpOrThrow(const ros::NodeHandle& pnh, can::Transport& transport);

}  // namespace base_driver
}  // namespace trolley

#endif  // TROLLEY_BASE_DRIVER_ROS_PARAMS_H
