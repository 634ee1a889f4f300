#include "ros_params.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "trolley_base_driver/socket_transports.h"
#include "trolley_common/ros_conversions.h"

namespace trolley
{
namespace base_driver
{

using XmlRpc::XmlRpcValue;

std::string describeValue(const XmlRpcValue& v)
{
  XmlRpcValue c = v;  // the XmlRpcValue conversions are not const
  std::ostringstream o;
  switch (c.getType())
  {
    case XmlRpcValue::TypeString:
      o << "'" << static_cast<std::string>(c) << "' (a string)";
      break;
    case XmlRpcValue::TypeBoolean:
      o << (static_cast<bool>(c) ? "true" : "false") << " (a boolean)";
      break;
    case XmlRpcValue::TypeInt:
      o << static_cast<int>(c) << " (an integer)";
      break;
    case XmlRpcValue::TypeDouble:
      o << static_cast<double>(c) << " (a double)";
      break;
    case XmlRpcValue::TypeArray:
      o << "a list of " << c.size();
      break;
    case XmlRpcValue::TypeStruct:
      o << "a dictionary";
      break;
    default:
      o << "a value of XmlRpc type " << static_cast<int>(c.getType());
      break;
  }
  return o.str();
}

namespace
{
[[noreturn]] void badType(const XmlRpcValue& v, const std::string& key, const std::string& want)
{
  throw std::invalid_argument("parameter '" + key + "' must be " + want + ", got " + describeValue(v));
}
}  // namespace

double toNumber(const XmlRpcValue& v, const std::string& key)
{
  XmlRpcValue c = v;
  double d = 0.0;
  if (c.getType() == XmlRpcValue::TypeDouble)
    d = static_cast<double>(c);
  else if (c.getType() == XmlRpcValue::TypeInt)
    d = static_cast<int>(c);
  else
    badType(v, key, "a number");
  if (!std::isfinite(d))
    badType(v, key, "a finite number");
  return d;
}

int toInteger(const XmlRpcValue& v, const std::string& key)
{
  XmlRpcValue c = v;
  if (c.getType() != XmlRpcValue::TypeInt)
    badType(v, key, "an integer");
  return static_cast<int>(c);
}

bool toBool(const XmlRpcValue& v, const std::string& key)
{
  XmlRpcValue c = v;
  if (c.getType() != XmlRpcValue::TypeBoolean)
    badType(v, key, "true or false");
  return static_cast<bool>(c);
}

std::string toText(const XmlRpcValue& v, const std::string& key)
{
  XmlRpcValue c = v;
  if (c.getType() != XmlRpcValue::TypeString)
    badType(v, key, "a string");
  return static_cast<std::string>(c);
}

namespace
{
/// Fetches `key` (resolved name in errors); false if absent.
bool fetch(const ros::NodeHandle& pnh, const std::string& key, XmlRpcValue& v, std::string& name)
{
  name = pnh.resolveName(key);
  return pnh.getParam(key, v);
}
}  // namespace

bool readNumber(const ros::NodeHandle& pnh, const std::string& key, double& out)
{
  XmlRpcValue v;
  std::string name;
  if (!fetch(pnh, key, v, name))
    return false;
  out = toNumber(v, name);
  return true;
}

bool readInteger(const ros::NodeHandle& pnh, const std::string& key, int& out)
{
  XmlRpcValue v;
  std::string name;
  if (!fetch(pnh, key, v, name))
    return false;
  out = toInteger(v, name);
  return true;
}

bool readBool(const ros::NodeHandle& pnh, const std::string& key, bool& out)
{
  XmlRpcValue v;
  std::string name;
  if (!fetch(pnh, key, v, name))
    return false;
  out = toBool(v, name);
  return true;
}

bool readText(const ros::NodeHandle& pnh, const std::string& key, std::string& out)
{
  XmlRpcValue v;
  std::string name;
  if (!fetch(pnh, key, v, name))
    return false;
  out = toText(v, name);
  return true;
}

bool readDiagonal(const ros::NodeHandle& pnh, const std::string& key, std::array<double, 6>& out)
{
  XmlRpcValue v;
  std::string name;
  if (!fetch(pnh, key, v, name))
    return false;
  if (v.getType() != XmlRpcValue::TypeArray || v.size() != 6)
    badType(v, name, "a list of 6 numbers");
  std::array<double, 6> d{};
  for (int i = 0; i < 6; ++i)
  {
    d[static_cast<std::size_t>(i)] = toNumber(v[i], name + "[" + std::to_string(i) + "]");
    if (d[static_cast<std::size_t>(i)] < 0.0)
      throw std::invalid_argument("parameter '" + name + "[" + std::to_string(i) + "]' must be >= 0");
  }
  out = d;
  return true;
}

namespace
{
// The driver's parameters as tables: YAML key -> field (one place, no per-field param() list).
struct NumberKey
{
  const char* key;
  double BaseDriverParams::*field;
};
struct IntegerKey
{
  const char* key;
  int BaseDriverParams::*field;
};

const NumberKey kNumbers[] = {
  { "counts_per_rev", &BaseDriverParams::counts_per_rev },
  { "gear_ratio", &BaseDriverParams::gear_ratio },
  { "drive_acceleration", &BaseDriverParams::drive_acceleration },
  { "drive_deceleration", &BaseDriverParams::drive_deceleration },
  { "quick_stop_deceleration", &BaseDriverParams::quick_stop_deceleration },
  { "linear/max_velocity", &BaseDriverParams::max_linear_velocity },
  { "linear/max_acceleration", &BaseDriverParams::max_linear_acceleration },
  { "linear/max_deceleration", &BaseDriverParams::max_linear_deceleration },
  { "linear/reject_velocity", &BaseDriverParams::reject_linear_velocity },
  { "angular/max_velocity", &BaseDriverParams::max_angular_velocity },
  { "angular/max_acceleration", &BaseDriverParams::max_angular_acceleration },
  { "angular/max_deceleration", &BaseDriverParams::max_angular_deceleration },
  { "angular/reject_velocity", &BaseDriverParams::reject_angular_velocity },
  { "max_wheel_velocity", &BaseDriverParams::max_wheel_velocity },
  { "cmd_timeout", &BaseDriverParams::cmd_timeout },
  { "heartbeat_period", &BaseDriverParams::heartbeat_period },
  { "heartbeat_timeout", &BaseDriverParams::heartbeat_timeout },
  { "feedback_timeout", &BaseDriverParams::feedback_timeout },
  { "sdo_timeout", &BaseDriverParams::sdo_timeout },
  { "state_transition_timeout", &BaseDriverParams::state_transition_timeout },
  { "fault_reset_backoff", &BaseDriverParams::fault_reset_backoff },
  { "fault_reset_backoff_max", &BaseDriverParams::fault_reset_backoff_max },
  { "reopen_backoff", &BaseDriverParams::reopen_backoff },
  { "reopen_backoff_max", &BaseDriverParams::reopen_backoff_max },
  { "config_retry_backoff", &BaseDriverParams::config_retry_backoff },
  { "master_heartbeat_period", &BaseDriverParams::master_heartbeat_period },
  { "master_heartbeat_timeout", &BaseDriverParams::master_heartbeat_timeout },
  { "rpdo_deadline", &BaseDriverParams::rpdo_deadline },
  { "drive_stop_hold", &BaseDriverParams::drive_stop_hold },
  { "log_throttle", &BaseDriverParams::log_throttle },
};
const IntegerKey kIntegers[] = {
  { "quick_stop_option_code", &BaseDriverParams::quick_stop_option_code },
  { "sdo_retries", &BaseDriverParams::sdo_retries },
  { "tpdo_event_period_ms", &BaseDriverParams::tpdo_event_period_ms },
  { "master_node_id", &BaseDriverParams::master_node_id },
  { "abort_connection_option_code", &BaseDriverParams::abort_connection_option_code },
};

void loadDrive(const ros::NodeHandle& pnh, const std::string& side, DriveParams& d)
{
  d.name = side;
  readInteger(pnh, side + "/node_id", d.node_id);
  readInteger(pnh, side + "/polarity", d.polarity);
  const std::pair<const char*, uint32_t DriveParams::*> cobs[] = { { "/rpdo_cob_id", &DriveParams::rpdo_cob_id },
                                                                     { "/tpdo1_cob_id", &DriveParams::tpdo1_cob_id },
                                                                     { "/tpdo2_cob_id", &DriveParams::tpdo2_cob_id } };
  for (const auto& c : cobs)
  {
    int id = static_cast<int>(d.*c.second);
    readInteger(pnh, side + c.first, id);
    if (id < 0)
      throw std::invalid_argument("parameter '" + pnh.resolveName(side + c.first) + "' must be >= 0");
    d.*c.second = static_cast<uint32_t>(id);
  }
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
  for (const auto& k : kNumbers)
    readNumber(pnh, k.key, p.*k.field);
  for (const auto& k : kIntegers)
    readInteger(pnh, k.key, p.*k.field);
  readBool(pnh, "use_sync", p.use_sync);
  double rate = 1.0 / p.control_period;
  readNumber(pnh, "control_rate", rate);
  if (rate <= 0.0)
    throw std::invalid_argument("parameter '" + pnh.resolveName("control_rate") + "' must be > 0");
  p.control_period = 1.0 / rate;
  p.validate();
  return p;
}

void loadEmulatorParams(const ros::NodeHandle& pnh, EmulatedDriveParams& left, EmulatedDriveParams& right)
{
  BaseDriverParams defaults;
  DriveParams l = defaults.left, r = defaults.right;
  loadDrive(pnh, "left", l);
  loadDrive(pnh, "right", r);
  double counts = defaults.counts_per_rev, gear = defaults.gear_ratio, state_timeout = left.wheel_state_timeout;
  readNumber(pnh, "counts_per_rev", counts);
  readNumber(pnh, "gear_ratio", gear);
  readNumber(pnh, "wheel_state_timeout", state_timeout);
  if (!(counts > 0.0) || !(gear > 0.0))
    throw std::invalid_argument("drive_emulator parameters 'counts_per_rev' and 'gear_ratio' must be > 0");
  if (!(state_timeout > 0.0))
    throw std::invalid_argument("drive_emulator parameter 'wheel_state_timeout' must be > 0");
  for (auto* e : { &left, &right })
  {
    const DriveParams& d = e == &left ? l : r;
    e->name = d.name;
    e->node_id = d.node_id;
    e->polarity = d.polarity;
    e->counts_per_rev = counts;
    e->gear_ratio = gear;
    e->wheel_state_timeout = state_timeout;
    if (!canopen::validNodeId(e->node_id))
      throw std::invalid_argument("drive_emulator parameter '" + d.name + "/node_id' must be in 1..127");
    if (e->polarity != 1 && e->polarity != -1)
      throw std::invalid_argument("drive_emulator parameter '" + d.name + "/polarity' must be +1 or -1");
  }
  if (left.node_id == right.node_id)
    throw std::invalid_argument("drive_emulator parameters 'left/node_id' and 'right/node_id' must differ");
}

std::shared_ptr<can::Transport> makeTransport(const ros::NodeHandle& pnh, int default_local_port,
                                              int default_remote_port)
{
  std::string kind = "udp";
  readText(pnh, "transport", kind);
  if (kind == "udp")
  {
    std::string local_host = "127.0.0.1", remote_host = "127.0.0.1";
    int local_port = default_local_port, remote_port = default_remote_port;
    readText(pnh, "udp/local_host", local_host);
    readText(pnh, "udp/remote_host", remote_host);
    readInteger(pnh, "udp/local_port", local_port);
    readInteger(pnh, "udp/remote_port", remote_port);
    for (const auto& port : { std::make_pair("udp/local_port", local_port), std::make_pair("udp/remote_port", remote_port) })
      if (port.second < 1 || port.second > 65535)
        throw std::invalid_argument("parameter '" + pnh.resolveName(port.first) + "' must be in 1..65535, got " +
                                    std::to_string(port.second));
    return std::make_shared<can::UdpGatewayTransport>(local_host, static_cast<uint16_t>(local_port), remote_host,
                                                      static_cast<uint16_t>(remote_port));
  }
  if (kind == "socketcan")
  {
    std::string iface = "can0";
    readText(pnh, "socketcan/interface", iface);
    return std::make_shared<can::SocketCanTransport>(iface);
  }
  throw std::invalid_argument("parameter '" + pnh.resolveName("transport") + "' must be 'udp' or 'socketcan', got '" +
                              kind + "'");
}

void openUdpOrThrow(const ros::NodeHandle& pnh, can::Transport& transport)
{
  if (dynamic_cast<can::UdpGatewayTransport*>(&transport) == nullptr)
    return;
  std::string err;
  if (!transport.open(err))
    throw std::runtime_error("cannot open " + transport.describe() + " (parameters " + pnh.resolveName("udp") +
                             "/*): " + err);
}

}  // namespace base_driver
}  // namespace trolley
