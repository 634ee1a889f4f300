#include "ros_params.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "trolley_base_driver/socket_transports.h"
#include "trolley_common/ros_conversions.h"
#include "trolley_common/ros_param_table.h"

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

namespace
{
/// Reads `key` through `convert(value, resolved name)`; false (out unchanged) when absent.
template <typename T, typename Convert>
bool readAs(const ros::NodeHandle& pnh, const std::string& key, T& out, Convert convert)
{
  XmlRpcValue v;
  std::string name;
  if (!fetch(pnh, key, v, name))
    return false;
  out = convert(v, name);
  return true;
}
}  // namespace

bool readNumber(const ros::NodeHandle& pnh, const std::string& key, double& out)
{
  return readAs(pnh, key, out, toNumber);
}
bool readInteger(const ros::NodeHandle& pnh, const std::string& key, int& out)
{
  return readAs(pnh, key, out, toInteger);
}
bool readBool(const ros::NodeHandle& pnh, const std::string& key, bool& out)
{
  return readAs(pnh, key, out, toBool);
}
bool readText(const ros::NodeHandle& pnh, const std::string& key, std::string& out)
{
  return readAs(pnh, key, out, toText);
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
/// The PDO COB-IDs of one drive (unsigned: not table entries); 0 = the predefined connection set.
void loadCobIds(const ros::NodeHandle& pnh, const std::string& side, DriveParams& d)
{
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
  trolley::loadParams(pnh, baseDriverParamTable(), p);
  loadCobIds(pnh, "left", p.left);
  loadCobIds(pnh, "right", p.right);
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
  // the driver's keys (config/base_driver.yaml): node ids, polarity and encoder resolution agree
  const BaseDriverParams p = trolley::loadParams(pnh, baseDriverParamTable());
  double state_timeout = left.wheel_state_timeout;
  readNumber(pnh, "wheel_state_timeout", state_timeout);
  if (!(state_timeout > 0.0))
    throw std::invalid_argument("drive_emulator parameter 'wheel_state_timeout' must be > 0");
  for (auto* e : { &left, &right })
  {
    const DriveParams& d = e == &left ? p.left : p.right;
    e->name = d.name;
    e->node_id = d.node_id;
    e->polarity = d.polarity;
    e->counts_per_rev = p.counts_per_rev;
    e->gear_ratio = p.gear_ratio;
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
    for (const auto& port :
         { std::make_pair("udp/local_port", local_port), std::make_pair("udp/remote_port", remote_port) })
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
