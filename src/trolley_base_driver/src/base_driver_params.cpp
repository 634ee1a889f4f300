#include "trolley_base_driver/base_driver.h"

#include "trolley_common/validation.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace trolley
{
namespace base_driver
{

namespace
{
using trolley::requirePositive;

void checkDrive(const DriveParams& d)
{
  const std::string n = d.name;
  if (!canopen::validNodeId(d.node_id))
    throw std::invalid_argument("base_driver parameter '" + n + "/node_id' must be in 1..127, got " +
                                std::to_string(d.node_id));
  if (d.polarity != 1 && d.polarity != -1)
    throw std::invalid_argument("base_driver parameter '" + n + "/polarity' must be +1 or -1, got " +
                                std::to_string(d.polarity));
  for (uint32_t id : { d.rpdo_cob_id, d.tpdo1_cob_id, d.tpdo2_cob_id })
    if (id != 0 && (id < 0x181 || id > 0x57F))
      throw std::invalid_argument("base_driver parameter '" + n +
                                  "/*_cob_id' must be 0 (predefined set) or a PDO COB-ID in 0x181..0x57F");
}
}  // namespace

void BaseDriverParams::validate() const
{
  baseDriverParamTable().check(*this);  // every key's bounds (positive, non-negative)
  requirePositive(wheel_radius, "wheel_radius");
  requirePositive(wheel_separation, "wheel_separation");
  checkDrive(left);
  checkDrive(right);
  if (left.node_id == right.node_id)
    throw std::invalid_argument("base_driver parameters 'left/node_id' and 'right/node_id' must differ");
  if (quick_stop_option_code < 0 || quick_stop_option_code > 8)
    throw std::invalid_argument("base_driver parameter 'quick_stop_option_code' must be in 0..8");
  if (reject_linear_velocity < max_linear_velocity)
    throw std::invalid_argument("base_driver parameter 'linear/reject_velocity' must be >= linear/max_velocity");
  if (reject_angular_velocity < max_angular_velocity)
    throw std::invalid_argument("base_driver parameter 'angular/reject_velocity' must be >= angular/max_velocity");
  requirePositive(control_period, "control_period");
  if (heartbeat_period > 65.535)
    throw std::invalid_argument("base_driver parameter 'heartbeat_period' must be <= 65.535 s (0x1017 is in ms)");
  if (heartbeat_timeout <= heartbeat_period)
    throw std::invalid_argument("base_driver parameter 'heartbeat_timeout' must exceed 'heartbeat_period'");
  if (feedback_timeout < 2.0 * control_period)
    throw std::invalid_argument("base_driver parameter 'feedback_timeout' must be >= 2 control periods");
  if (sdo_retries < 0)
    throw std::invalid_argument("base_driver parameter 'sdo_retries' must be >= 0");
  if (!(fault_reset_backoff_max >= fault_reset_backoff))
    throw std::invalid_argument("base_driver parameter 'fault_reset_backoff_max' must be >= fault_reset_backoff");
  if (!(reopen_backoff_max >= reopen_backoff))
    throw std::invalid_argument("base_driver parameter 'reopen_backoff_max' must be >= reopen_backoff");
  if (!use_sync && (tpdo_event_period_ms < 1 || tpdo_event_period_ms > 65535))
    throw std::invalid_argument("base_driver parameter 'tpdo_event_period_ms' must be in 1..65535");
  if (!canopen::validNodeId(master_node_id))
    throw std::invalid_argument("base_driver parameter 'master_node_id' must be in 1..127, got " +
                                std::to_string(master_node_id));
  if (master_node_id == left.node_id || master_node_id == right.node_id)
    throw std::invalid_argument("base_driver parameter 'master_node_id' must differ from the drives' node ids");
  if (master_heartbeat_period < control_period - 1e-9)
    throw std::invalid_argument("base_driver parameter 'master_heartbeat_period' must be >= 1 / control_rate "
                                "(the heartbeat is sent from the control cycle)");
  if (master_heartbeat_timeout > 65.535)
    throw std::invalid_argument(
        "base_driver parameter 'master_heartbeat_timeout' must be <= 65.535 s (0x1016 is in ms)");
  if (master_heartbeat_timeout < master_heartbeat_period + 2.0 * control_period)
    throw std::invalid_argument("base_driver parameter 'master_heartbeat_timeout' must be >= "
                                "master_heartbeat_period + 2 control periods");
  if (rpdo_deadline > 65.535)
    throw std::invalid_argument("base_driver parameter 'rpdo_deadline' must be <= 65.535 s (0x1400:5 is in ms)");
  if (rpdo_deadline < 3.0 * control_period)
    throw std::invalid_argument("base_driver parameter 'rpdo_deadline' must be >= 3 control periods");
  if (abort_connection_option_code < cia402::kAbortFaultSignal ||
      abort_connection_option_code > cia402::kAbortQuickStop)
    throw std::invalid_argument("base_driver parameter 'abort_connection_option_code' must be 1 (fault), "
                                "2 (disable voltage) or 3 (quick stop); 0 would leave the wheels driving "
                                "when the driver dies, got " +
                                std::to_string(abort_connection_option_code));
}

const trolley::ParamTable<BaseDriverParams>& baseDriverParamTable()
{
  using P = BaseDriverParams;
  using D = DriveParams;
  using trolley::Bounds;
  // Ranges that depend on other keys (and the node id / option code ranges) are validate()'s.
  static const auto t =
      trolley::ParamTable<P>()
          .add("left/node_id", &P::left, &D::node_id, "-", "left drive's CANopen node id (1..127)")
          .add("left/polarity", &P::left, &D::polarity, "-", "+1: positive counts roll forward, -1: mirrored")
          .add("right/node_id", &P::right, &D::node_id, "-", "right drive's CANopen node id (1..127)")
          .add("right/polarity", &P::right, &D::polarity, "-", "+1: positive counts roll forward, -1: mirrored")
          .add("counts_per_rev", &P::counts_per_rev, "-", "encoder increments per motor revolution", Bounds::positive())
          .add("gear_ratio", &P::gear_ratio, "-", "motor revolutions per wheel revolution", Bounds::positive())
          .add("drive_acceleration", &P::drive_acceleration, "rad/s^2", "profile acceleration 0x6083",
               Bounds::positive())
          .add("drive_deceleration", &P::drive_deceleration, "rad/s^2", "profile deceleration 0x6084",
               Bounds::positive())
          .add("quick_stop_deceleration", &P::quick_stop_deceleration, "rad/s^2", "quick stop deceleration 0x6085",
               Bounds::positive())
          .add("quick_stop_option_code", &P::quick_stop_option_code, "-",
               "0x605A: 2 ramp then disabled, 6 ramp and stay")
          .add("linear/max_velocity", &P::max_linear_velocity, "m/s", "commands beyond are clamped", Bounds::positive())
          .add("linear/max_acceleration", &P::max_linear_acceleration, "m/s^2", "ramp up", Bounds::positive())
          .add("linear/max_deceleration", &P::max_linear_deceleration, "m/s^2", "ramp down, also the watchdog's",
               Bounds::positive())
          .add("linear/reject_velocity", &P::reject_linear_velocity, "m/s", "commands beyond are ignored",
               Bounds::positive())
          .add("angular/max_velocity", &P::max_angular_velocity, "rad/s", "commands beyond are clamped",
               Bounds::positive())
          .add("angular/max_acceleration", &P::max_angular_acceleration, "rad/s^2", "ramp up", Bounds::positive())
          .add("angular/max_deceleration", &P::max_angular_deceleration, "rad/s^2", "ramp down", Bounds::positive())
          .add("angular/reject_velocity", &P::reject_angular_velocity, "rad/s", "commands beyond are ignored",
               Bounds::positive())
          .add("max_wheel_velocity", &P::max_wheel_velocity, "rad/s", "per-wheel bound, curvature kept",
               Bounds::positive())
          .add("cmd_timeout", &P::cmd_timeout, "s", "watchdog: ramp to zero, then quick stop", Bounds::positive())
          .add("heartbeat_period", &P::heartbeat_period, "s", "drive heartbeat producer time 0x1017",
               Bounds::positive())
          .add("heartbeat_timeout", &P::heartbeat_timeout, "s", "a drive is lost after this", Bounds::positive())
          .add("feedback_timeout", &P::feedback_timeout, "s", "TPDO silence tolerated", Bounds::positive())
          .add("sdo_timeout", &P::sdo_timeout, "s", "per expedited SDO transfer", Bounds::positive())
          .add("sdo_retries", &P::sdo_retries, "-", "retries before the configuration fails")
          .add("state_transition_timeout", &P::state_transition_timeout, "s", "each CiA 402 hop's deadline",
               Bounds::positive())
          .add("fault_reset_backoff", &P::fault_reset_backoff, "s", "first fault reset after this, doubling",
               Bounds::positive())
          .add("fault_reset_backoff_max", &P::fault_reset_backoff_max, "s", "bound of the doubling")
          .add("reopen_backoff", &P::reopen_backoff, "s", "first transport reopen after this, doubling",
               Bounds::positive())
          .add("reopen_backoff_max", &P::reopen_backoff_max, "s", "bound of the doubling")
          .add("config_retry_backoff", &P::config_retry_backoff, "s", "retry a failed SDO configuration after this",
               Bounds::positive())
          .add("use_sync", &P::use_sync, "SYNC each cycle, synchronous TPDOs")
          .add("tpdo_event_period_ms", &P::tpdo_event_period_ms, "ms", "TPDO event timer without SYNC")
          .add("master_node_id", &P::master_node_id, "-", "our node id: heartbeat 0x700 + id")
          .add("master_heartbeat_period", &P::master_heartbeat_period, "s", "heartbeat we produce", Bounds::positive())
          .add("master_heartbeat_timeout", &P::master_heartbeat_timeout, "s",
               "drives' consumer heartbeat time 0x1016:1", Bounds::positive())
          .add("rpdo_deadline", &P::rpdo_deadline, "s", "RPDO1 deadline 0x1400:5", Bounds::positive())
          .add("abort_connection_option_code", &P::abort_connection_option_code, "-",
               "0x6007: 1 fault, 2 disable voltage, 3 quick stop")
          .add("drive_stop_hold", &P::drive_stop_hold, "s", "a drive stopped on its own holds both this long",
               Bounds::nonNegative())
          .add("log_throttle", &P::log_throttle, "s", "one log line of a kind per this period", Bounds::nonNegative());
  return t;
}

double BaseDriverParams::countsPerRadian() const
{
  return counts_per_rev * gear_ratio / (2.0 * M_PI);
}

const char* toString(CommandResult r)
{
  switch (r)
  {
    case CommandResult::kAccepted:
      return "accepted";
    case CommandResult::kClamped:
      return "clamped to the velocity limits";
    case CommandResult::kRejectedNonFinite:
      return "rejected: non-finite value";
    case CommandResult::kRejectedRange:
      return "rejected: out of range";
    case CommandResult::kIgnoredEStop:
      return "ignored: e-stop engaged";
  }
  return "?";
}

}  // namespace base_driver
}  // namespace trolley
