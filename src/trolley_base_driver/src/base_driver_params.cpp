#include "trolley_base_driver/base_driver.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace trolley
{
namespace base_driver
{

namespace
{
void requirePositive(double v, const char* name)
{
  if (!std::isfinite(v) || v <= 0.0)
    throw std::invalid_argument(std::string("base_driver parameter '") + name + "' must be finite and > 0, got " +
                                std::to_string(v));
}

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
  requirePositive(wheel_radius, "wheel_radius");
  requirePositive(wheel_separation, "wheel_separation");
  checkDrive(left);
  checkDrive(right);
  if (left.node_id == right.node_id)
    throw std::invalid_argument("base_driver parameters 'left/node_id' and 'right/node_id' must differ");
  requirePositive(counts_per_rev, "counts_per_rev");
  requirePositive(gear_ratio, "gear_ratio");
  requirePositive(drive_acceleration, "drive_acceleration");
  requirePositive(drive_deceleration, "drive_deceleration");
  requirePositive(quick_stop_deceleration, "quick_stop_deceleration");
  if (quick_stop_option_code < 0 || quick_stop_option_code > 8)
    throw std::invalid_argument("base_driver parameter 'quick_stop_option_code' must be in 0..8");
  requirePositive(max_linear_velocity, "linear/max_velocity");
  requirePositive(max_linear_acceleration, "linear/max_acceleration");
  requirePositive(max_linear_deceleration, "linear/max_deceleration");
  requirePositive(max_angular_velocity, "angular/max_velocity");
  requirePositive(max_angular_acceleration, "angular/max_acceleration");
  requirePositive(max_angular_deceleration, "angular/max_deceleration");
  requirePositive(max_wheel_velocity, "max_wheel_velocity");
  requirePositive(reject_linear_velocity, "linear/reject_velocity");
  requirePositive(reject_angular_velocity, "angular/reject_velocity");
  if (reject_linear_velocity < max_linear_velocity)
    throw std::invalid_argument("base_driver parameter 'linear/reject_velocity' must be >= linear/max_velocity");
  if (reject_angular_velocity < max_angular_velocity)
    throw std::invalid_argument("base_driver parameter 'angular/reject_velocity' must be >= angular/max_velocity");
  requirePositive(control_period, "control_period");
  requirePositive(cmd_timeout, "cmd_timeout");
  requirePositive(heartbeat_period, "heartbeat_period");
  if (heartbeat_period > 65.535)
    throw std::invalid_argument("base_driver parameter 'heartbeat_period' must be <= 65.535 s (0x1017 is in ms)");
  requirePositive(heartbeat_timeout, "heartbeat_timeout");
  if (heartbeat_timeout <= heartbeat_period)
    throw std::invalid_argument("base_driver parameter 'heartbeat_timeout' must exceed 'heartbeat_period'");
  requirePositive(feedback_timeout, "feedback_timeout");
  if (feedback_timeout < 2.0 * control_period)
    throw std::invalid_argument("base_driver parameter 'feedback_timeout' must be >= 2 control periods");
  requirePositive(sdo_timeout, "sdo_timeout");
  if (sdo_retries < 0)
    throw std::invalid_argument("base_driver parameter 'sdo_retries' must be >= 0");
  requirePositive(state_transition_timeout, "state_transition_timeout");
  requirePositive(fault_reset_backoff, "fault_reset_backoff");
  if (!(fault_reset_backoff_max >= fault_reset_backoff))
    throw std::invalid_argument("base_driver parameter 'fault_reset_backoff_max' must be >= fault_reset_backoff");
  requirePositive(reopen_backoff, "reopen_backoff");
  if (!(reopen_backoff_max >= reopen_backoff))
    throw std::invalid_argument("base_driver parameter 'reopen_backoff_max' must be >= reopen_backoff");
  requirePositive(config_retry_backoff, "config_retry_backoff");
  if (!use_sync && (tpdo_event_period_ms < 1 || tpdo_event_period_ms > 65535))
    throw std::invalid_argument("base_driver parameter 'tpdo_event_period_ms' must be in 1..65535");
  if (!canopen::validNodeId(master_node_id))
    throw std::invalid_argument("base_driver parameter 'master_node_id' must be in 1..127, got " +
                                std::to_string(master_node_id));
  if (master_node_id == left.node_id || master_node_id == right.node_id)
    throw std::invalid_argument("base_driver parameter 'master_node_id' must differ from the drives' node ids");
  requirePositive(master_heartbeat_period, "master_heartbeat_period");
  if (master_heartbeat_period < control_period - 1e-9)
    throw std::invalid_argument("base_driver parameter 'master_heartbeat_period' must be >= 1 / control_rate "
                                "(the heartbeat is sent from the control cycle)");
  requirePositive(master_heartbeat_timeout, "master_heartbeat_timeout");
  if (master_heartbeat_timeout > 65.535)
    throw std::invalid_argument("base_driver parameter 'master_heartbeat_timeout' must be <= 65.535 s (0x1016 is in ms)");
  if (master_heartbeat_timeout < master_heartbeat_period + 2.0 * control_period)
    throw std::invalid_argument("base_driver parameter 'master_heartbeat_timeout' must be >= "
                                "master_heartbeat_period + 2 control periods");
  requirePositive(rpdo_deadline, "rpdo_deadline");
  if (rpdo_deadline > 65.535)
    throw std::invalid_argument("base_driver parameter 'rpdo_deadline' must be <= 65.535 s (0x1400:5 is in ms)");
  if (rpdo_deadline < 3.0 * control_period)
    throw std::invalid_argument("base_driver parameter 'rpdo_deadline' must be >= 3 control periods");
  if (abort_connection_option_code < cia402::kAbortFaultSignal || abort_connection_option_code > cia402::kAbortQuickStop)
    throw std::invalid_argument("base_driver parameter 'abort_connection_option_code' must be 1 (fault), "
                                "2 (disable voltage) or 3 (quick stop); 0 would leave the wheels driving "
                                "when the driver dies, got " + std::to_string(abort_connection_option_code));
  if (!std::isfinite(drive_stop_hold) || drive_stop_hold < 0.0)
    throw std::invalid_argument("base_driver parameter 'drive_stop_hold' must be finite and >= 0");
  if (!std::isfinite(log_throttle) || log_throttle < 0.0)
    throw std::invalid_argument("base_driver parameter 'log_throttle' must be finite and >= 0");
}

double BaseDriverParams::countsPerRadian() const { return counts_per_rev * gear_ratio / (2.0 * M_PI); }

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
