#include "ros_params.h"

#include <stdexcept>

#include "trolley_base_driver/socket_transports.h"
#include "trolley_common/ros_conversions.h"

namespace trolley
{
namespace base_driver
{

namespace
{
void loadDrive(const ros::NodeHandle& pnh, const std::string& side, DriveParams& d)
{
  d.name = side;
  pnh.param(side + "/node_id", d.node_id, d.node_id);
  pnh.param(side + "/polarity", d.polarity, d.polarity);
  int rpdo = static_cast<int>(d.rpdo_cob_id), tpdo1 = static_cast<int>(d.tpdo1_cob_id),
      tpdo2 = static_cast<int>(d.tpdo2_cob_id);
  pnh.param(side + "/rpdo_cob_id", rpdo, rpdo);
  pnh.param(side + "/tpdo1_cob_id", tpdo1, tpdo1);
  pnh.param(side + "/tpdo2_cob_id", tpdo2, tpdo2);
  if (rpdo < 0 || tpdo1 < 0 || tpdo2 < 0)
    throw std::invalid_argument("base_driver parameter '" + side + "/*_cob_id' must be >= 0");
  d.rpdo_cob_id = static_cast<uint32_t>(rpdo);
  d.tpdo1_cob_id = static_cast<uint32_t>(tpdo1);
  d.tpdo2_cob_id = static_cast<uint32_t>(tpdo2);
}
}  // namespace

BaseDriverParams loadDriverParams(const ros::NodeHandle& pnh)
{
  BaseDriverParams p;
  const AssemblyParams a = loadAssembly();
  p.wheel_radius = a.wheel_radius;
  p.wheel_separation = a.wheel_separation;
  loadDrive(pnh, "left", p.left);
  loadDrive(pnh, "right", p.right);
  pnh.param("counts_per_rev", p.counts_per_rev, p.counts_per_rev);
  pnh.param("gear_ratio", p.gear_ratio, p.gear_ratio);
  pnh.param("drive_acceleration", p.drive_acceleration, p.drive_acceleration);
  pnh.param("drive_deceleration", p.drive_deceleration, p.drive_deceleration);
  pnh.param("quick_stop_deceleration", p.quick_stop_deceleration, p.quick_stop_deceleration);
  pnh.param("quick_stop_option_code", p.quick_stop_option_code, p.quick_stop_option_code);
  pnh.param("linear/max_velocity", p.max_linear_velocity, p.max_linear_velocity);
  pnh.param("linear/max_acceleration", p.max_linear_acceleration, p.max_linear_acceleration);
  pnh.param("linear/max_deceleration", p.max_linear_deceleration, p.max_linear_deceleration);
  pnh.param("linear/reject_velocity", p.reject_linear_velocity, p.reject_linear_velocity);
  pnh.param("angular/max_velocity", p.max_angular_velocity, p.max_angular_velocity);
  pnh.param("angular/max_acceleration", p.max_angular_acceleration, p.max_angular_acceleration);
  pnh.param("angular/max_deceleration", p.max_angular_deceleration, p.max_angular_deceleration);
  pnh.param("angular/reject_velocity", p.reject_angular_velocity, p.reject_angular_velocity);
  pnh.param("max_wheel_velocity", p.max_wheel_velocity, p.max_wheel_velocity);
  double rate = 1.0 / p.control_period;
  pnh.param("control_rate", rate, rate);
  if (!std::isfinite(rate) || rate <= 0.0)
    throw std::invalid_argument("base_driver parameter 'control_rate' must be > 0");
  p.control_period = 1.0 / rate;
  pnh.param("cmd_timeout", p.cmd_timeout, p.cmd_timeout);
  pnh.param("heartbeat_period", p.heartbeat_period, p.heartbeat_period);
  pnh.param("heartbeat_timeout", p.heartbeat_timeout, p.heartbeat_timeout);
  pnh.param("feedback_timeout", p.feedback_timeout, p.feedback_timeout);
  pnh.param("sdo_timeout", p.sdo_timeout, p.sdo_timeout);
  pnh.param("sdo_retries", p.sdo_retries, p.sdo_retries);
  pnh.param("state_transition_timeout", p.state_transition_timeout, p.state_transition_timeout);
  pnh.param("fault_reset_backoff", p.fault_reset_backoff, p.fault_reset_backoff);
  pnh.param("fault_reset_backoff_max", p.fault_reset_backoff_max, p.fault_reset_backoff_max);
  pnh.param("reopen_backoff", p.reopen_backoff, p.reopen_backoff);
  pnh.param("reopen_backoff_max", p.reopen_backoff_max, p.reopen_backoff_max);
  pnh.param("config_retry_backoff", p.config_retry_backoff, p.config_retry_backoff);
  pnh.param("use_sync", p.use_sync, p.use_sync);
  pnh.param("tpdo_event_period_ms", p.tpdo_event_period_ms, p.tpdo_event_period_ms);
  p.validate();
  return p;
}

void loadEmulatorParams(const ros::NodeHandle& pnh, EmulatedDriveParams& left, EmulatedDriveParams& right)
{
  BaseDriverParams defaults;
  DriveParams l = defaults.left, r = defaults.right;
  loadDrive(pnh, "left", l);
  loadDrive(pnh, "right", r);
  for (auto* e : { &left, &right })
  {
    const DriveParams& d = e == &left ? l : r;
    e->name = d.name;
    e->node_id = d.node_id;
    e->polarity = d.polarity;
    pnh.param("counts_per_rev", e->counts_per_rev, defaults.counts_per_rev);
    pnh.param("gear_ratio", e->gear_ratio, defaults.gear_ratio);
    pnh.param("wheel_state_timeout", e->wheel_state_timeout, e->wheel_state_timeout);
    if (!canopen::validNodeId(e->node_id))
      throw std::invalid_argument("drive_emulator parameter '" + d.name + "/node_id' must be in 1..127");
    if (e->polarity != 1 && e->polarity != -1)
      throw std::invalid_argument("drive_emulator parameter '" + d.name + "/polarity' must be +1 or -1");
    if (!(e->counts_per_rev > 0.0) || !(e->gear_ratio > 0.0))
      throw std::invalid_argument("drive_emulator parameters 'counts_per_rev' and 'gear_ratio' must be > 0");
  }
  if (left.node_id == right.node_id)
    throw std::invalid_argument("drive_emulator parameters 'left/node_id' and 'right/node_id' must differ");
}

std::shared_ptr<can::Transport> makeTransport(const ros::NodeHandle& pnh, int default_local_port,
                                              int default_remote_port)
{
  std::string kind;
  pnh.param<std::string>("transport", kind, "udp");
  if (kind == "udp")
  {
    std::string local_host, remote_host;
    int local_port = default_local_port, remote_port = default_remote_port;
    pnh.param<std::string>("udp/local_host", local_host, "127.0.0.1");
    pnh.param<std::string>("udp/remote_host", remote_host, "127.0.0.1");
    pnh.param("udp/local_port", local_port, local_port);
    pnh.param("udp/remote_port", remote_port, remote_port);
    if (local_port < 1 || local_port > 65535 || remote_port < 1 || remote_port > 65535)
      throw std::invalid_argument("parameters 'udp/local_port' and 'udp/remote_port' must be in 1..65535");
    return std::make_shared<can::UdpGatewayTransport>(local_host, static_cast<uint16_t>(local_port), remote_host,
                                                      static_cast<uint16_t>(remote_port));
  }
  if (kind == "socketcan")
  {
    std::string iface;
    pnh.param<std::string>("socketcan/interface", iface, "can0");
    return std::make_shared<can::SocketCanTransport>(iface);
  }
  throw std::invalid_argument("parameter 'transport' must be 'udp' or 'socketcan', got '" + kind + "'");
}

}  // namespace base_driver
}  // namespace trolley
