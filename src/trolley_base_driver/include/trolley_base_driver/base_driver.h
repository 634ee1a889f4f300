#ifndef TROLLEY_BASE_DRIVER_BASE_DRIVER_H
#define TROLLEY_BASE_DRIVER_BASE_DRIVER_H

/// @file base_driver.h
/// The chassis driver core (std only): two CiA 402 wheel drives in profile velocity mode on one
/// CAN transport. Call update(now) at the control rate with ROS time [s]; it drains the bus,
/// configures the drives (NMT + SDO), runs the power state machines, sends RPDO target velocities
/// and a SYNC, integrates odometry from TPDO encoder positions, and enforces the safety rules:
///  - cmd watchdog: no command for cmd_timeout -> ramp to zero at the deceleration limits, then
///    quick stop; a fresh command re-enables (transition 16, or 2-3-4 with option code 2);
///  - heartbeat loss or missing TPDO feedback of either drive -> quick stop both, ERROR;
///  - the driver is the bus master and produces its own heartbeat (0x700 + master_node_id); each
///    drive is configured to supervise it (consumer heartbeat 0x1016:1, RPDO deadline 0x1400:5)
///    and to quick-stop on its loss (abort connection option 0x6007 = 3), so the wheels stop by
///    themselves when the driver dies; a drive that stopped on its own holds both for
///    drive_stop_hold, ERROR;
///  - drive fault -> both stop, fault reset with exponential back-off, EMCY text reported;
///  - transport error or bus-off -> close and reopen with back-off (no respawn needed);
///  - e-stop -> quick stop; after release the drives re-enable on the next fresh command only.

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "trolley_base_driver/bus_link.h"
#include "trolley_base_driver/canopen.h"
#include "trolley_base_driver/cia402.h"
#include "trolley_base_driver/kinematics.h"
#include "trolley_base_driver/power_supervisor.h"
#include "trolley_base_driver/transport.h"
#include "trolley_common/param_table.h"

namespace trolley
{
namespace base_driver
{

/// One wheel drive on the bus.
struct DriveParams
{
  std::string name{ "left" };
  int node_id{ 1 };            ///< CANopen node id 1..127
  int polarity{ 1 };           ///< +1: positive motor counts roll the robot forward, -1: mirrored
  uint32_t rpdo_cob_id{ 0 };   ///< RPDO1 (controlword, target velocity); 0 = 0x200 + node id
  uint32_t tpdo1_cob_id{ 0 };  ///< TPDO1 (statusword, velocity actual); 0 = 0x180 + node id
  uint32_t tpdo2_cob_id{ 0 };  ///< TPDO2 (position actual); 0 = 0x280 + node id

  uint32_t rpdo() const { return rpdo_cob_id ? rpdo_cob_id : 0x200u + static_cast<uint32_t>(node_id); }
  uint32_t tpdo1() const { return tpdo1_cob_id ? tpdo1_cob_id : 0x180u + static_cast<uint32_t>(node_id); }
  uint32_t tpdo2() const { return tpdo2_cob_id ? tpdo2_cob_id : 0x280u + static_cast<uint32_t>(node_id); }
};

/// Every parameter of the driver; defaults match config/base_driver.yaml.
struct BaseDriverParams
{
  // geometry: from /trolley/assembly (robot/wheel_radius, robot/wheel_separation)
  double wheel_radius{ 0.085 };     ///< [m]
  double wheel_separation{ 0.42 };  ///< [m]
  // drives
  DriveParams left{ "left", 1, 1, 0, 0, 0 };
  DriveParams right{ "right", 2, -1, 0, 0, 0 };
  double counts_per_rev{ 4096.0 };         ///< encoder increments per motor revolution [-]
  double gear_ratio{ 1.0 };                ///< motor revolutions per wheel revolution [-]
  double drive_acceleration{ 30.0 };       ///< drive profile acceleration 0x6083 [rad/s^2 of the wheel]
  double drive_deceleration{ 30.0 };       ///< drive profile deceleration 0x6084 [rad/s^2]
  double quick_stop_deceleration{ 60.0 };  ///< 0x6085 [rad/s^2]
  int quick_stop_option_code{ 6 };         ///< 0x605A: 2 = ramp then switch on disabled, 6 = ramp then stay
  // command limits (diff_drive_controller style)
  double max_linear_velocity{ 1.0 };       ///< [m/s]
  double max_linear_acceleration{ 1.0 };   ///< [m/s^2]
  double max_linear_deceleration{ 1.5 };   ///< [m/s^2] (also the watchdog ramp)
  double max_angular_velocity{ 2.0 };      ///< [rad/s]
  double max_angular_acceleration{ 3.0 };  ///< [rad/s^2]
  double max_angular_deceleration{ 4.0 };  ///< [rad/s^2]
  double max_wheel_velocity{ 15.0 };       ///< per-wheel bound, curvature kept [rad/s]
  double reject_linear_velocity{ 3.0 };    ///< |v| above this is rejected, not clamped [m/s]
  double reject_angular_velocity{ 6.0 };   ///< [rad/s]
  // timing [s]
  double control_period{ 0.02 };     ///< update() period, used for ramps [s]
  double cmd_timeout{ 0.25 };        ///< watchdog
  double heartbeat_period{ 0.1 };    ///< drive heartbeat producer time written to 0x1017
  double heartbeat_timeout{ 0.35 };  ///< consumer: lost after this long without one
  double feedback_timeout{ 0.2 };    ///< TPDO silence tolerated while operational
  double sdo_timeout{ 0.1 };
  int sdo_retries{ 2 };
  double state_transition_timeout{ 0.5 };  ///< each CiA 402 hop must complete within this
  double fault_reset_backoff{ 0.5 };       ///< first fault reset after this, doubling
  double fault_reset_backoff_max{ 8.0 };
  double reopen_backoff{ 0.5 };  ///< first transport reopen after this, doubling
  double reopen_backoff_max{ 5.0 };
  double config_retry_backoff{ 1.0 };  ///< retry a failed SDO configuration after this
  bool use_sync{ true };               ///< send SYNC each cycle; TPDOs synchronous (type 1)
  int tpdo_event_period_ms{ 20 };      ///< TPDO event timer when use_sync is false [ms]
  // the drives' supervision of this master (CiA 301 heartbeat consumer and RPDO deadline, CiA 402
  // abort connection option): the wheels stop by themselves when the driver goes silent
  int master_node_id{ 127 };                ///< our node id: heartbeat COB-ID 0x700 + id, 1..127
  double master_heartbeat_period{ 0.05 };   ///< heartbeat we produce [s] (>= control_period)
  double master_heartbeat_timeout{ 0.25 };  ///< drives' consumer heartbeat time 0x1016:1 [s]
  double rpdo_deadline{ 0.2 };              ///< RPDO1 deadline, event timer 0x1400:5 [s]
  int abort_connection_option_code{ 3 };    ///< 0x6007: 1 fault, 2 disable voltage, 3 quick stop
  double drive_stop_hold{ 0.5 };            ///< a drive stopped on its own: both held this long [s]
  double log_throttle{ 1.0 };               ///< one event of a kind per this period at most [s]

  /// Throws std::invalid_argument naming the first bad parameter.
  void validate() const;
  /// Wheel [rad/s] -> drive velocity [increments/s] (sign per polarity not applied).
  double countsPerRadian() const;
};

/// The table of every BaseDriverParams key of config/base_driver.yaml (trolley_common/param_table.h):
/// read by both nodelets (the emulator takes node ids, polarity and encoder resolution from it).
/// wheel_radius / wheel_separation come from /trolley/assembly, control_period from control_rate.
const trolley::ParamTable<BaseDriverParams>& baseDriverParamTable();

/// Health of the driver for /diagnostics.
struct DriverStatus
{
  enum Level
  {
    kOk = 0,
    kWarn = 1,
    kError = 2
  };
  Level level{ kOk };
  std::string message;
  std::vector<std::pair<std::string, std::string>> values;
};

/// Something the adapter must log (one line each; already throttled per kind on ROS time).
struct DriverEvent
{
  DriverStatus::Level level{ DriverStatus::kOk };  ///< kOk = info
  std::string text;
};

/// What happened to a command.
enum class CommandResult
{
  kAccepted,
  kClamped,  ///< beyond the velocity limits: clamped
  kRejectedNonFinite,
  kRejectedRange,  ///< beyond reject_* limits: ignored
  kIgnoredEStop,   ///< e-stop engaged: ignored
};
const char* toString(CommandResult r);

/// One drive's link state as seen by the driver.
class DriveChannel
{
public:
  enum class Phase
  {
    kOffline,       ///< transport closed
    kConfiguring,   ///< NMT pre-operational + SDO configuration running
    kConfigFailed,  ///< waiting to retry the configuration
    kRunning,       ///< NMT started, PDOs flowing
  };

  DriveChannel(const DriveParams& p, const BaseDriverParams& bp);
  /// Starts (re)configuration at time `now`; frames appended to tx.
  void beginConfiguration(double now, std::vector<can::Frame>& tx);
  void goOffline();
  /// Feeds one frame; returns true if it belonged to this drive.
  bool handle(const can::Frame& f, double now);
  /// SDO progress, NMT start after configuration, retries.
  void update(double now, std::vector<can::Frame>& tx);

  Phase phase() const { return phase_; }
  const DriveParams& params() const { return p_; }
  cia402::State state() const { return state_; }
  uint16_t statusword() const { return statusword_; }
  bool heartbeatLost(double now) const;
  bool feedbackLost(double now) const;
  canopen::NmtState nmtState() const { return hb_.state(); }
  /// New position since the last takePosition(): increments and sample time.
  bool takePosition(int32_t& counts);
  int32_t velocityActual() const { return velocity_actual_; }
  const std::string& lastEmcy() const { return last_emcy_; }
  bool emcyActive() const { return emcy_active_; }
  /// EMCY messages received since the last call, in order.
  std::vector<canopen::Emcy> takeEmcy()
  {
    std::vector<canopen::Emcy> e;
    e.swap(emcy_rx_);
    return e;
  }
  const std::string& error() const { return error_; }
  int configAttempts() const { return config_attempts_; }

  // power supervision used by BaseDriver (power_supervisor.h) and what it did
  int fault_resets{ 0 };  ///< fault resets (transition 15) sent
  std::string hop_error;  ///< last CiA 402 transition that missed its deadline
  // fault latch for /diagnostics: every fault since the last report is reported once as ERROR
  std::size_t faults_total{ 0 };               ///< faults seen (EMCY != 0, or fault state without EMCY)
  std::size_t faults_unreported{ 0 };          ///< of them since acknowledgeReport()
  std::vector<std::string> unreported_faults;  ///< their texts (the latest kMaxLatched)
  bool fault_episode{ false };                 ///< a fault is active (EMCY or state) and recorded
  bool enabled_by_us{ false };                 ///< last cycle: Operation enabled under our enable command

private:
  std::vector<canopen::SdoRequest> configuration() const;
  DriveParams p_;
  const BaseDriverParams& bp_;
  Phase phase_{ Phase::kOffline };
  canopen::SdoClient sdo_;
  canopen::HeartbeatConsumer hb_;
  cia402::State state_{ cia402::State::kUnknown };
  uint16_t statusword_{ 0 };
  int32_t velocity_actual_{ 0 };
  int32_t position_{ 0 };
  bool position_new_{ false };
  double last_tpdo1_{ 0.0 };
  double last_tpdo2_{ 0.0 };
  double started_at_{ 0.0 };
  double retry_at_{ 0.0 };
  int config_attempts_{ 0 };
  std::string last_emcy_;
  bool emcy_active_{ false };
  std::vector<canopen::Emcy> emcy_rx_;
  std::string error_;

public:
  PowerSupervisor power;  ///< the drive's power supervisor (stepped by BaseDriver every cycle)
};

/// The driver. Not thread-safe: call everything from one thread (the nodelet's timer).
class BaseDriver
{
public:
  /// Throws std::invalid_argument (from validate()) on bad parameters.
  BaseDriver(const BaseDriverParams& params, std::shared_ptr<can::Transport> transport);

  /// New velocity command (v [m/s], omega [rad/s]) received at `now` [s].
  CommandResult setCommand(double v, double omega, double now);
  /// Engages (true) or releases (false) the emergency stop.
  void setEStop(bool engaged, double now);
  /// One control cycle at time `now` [s] (monotonic ROS time).
  void update(double now);

  // --- outputs
  const Odometry& odometry() const { return odom_; }
  /// True when update() produced a new odometry sample; `stamp` = sample time [s].
  bool takeOdometry(double& stamp);
  /// Wheel speeds last sent to the drives [rad/s].
  WheelSpeeds commandedWheels() const { return wheel_cmd_; }
  /// (v, omega) after limits, as sent [m/s, rad/s].
  double commandedLinear() const { return v_out_; }
  double commandedAngular() const { return w_out_; }
  bool estopEngaged() const { return estop_; }
  bool watchdogFired() const { return watchdog_fired_; }
  /// Time the watchdog fired [s] (last time), -1 if never.
  double watchdogFiredAt() const { return watchdog_fired_at_; }
  bool motionAllowed() const { return motion_allowed_; }
  /// Why the robot is held at zero ("" when moving or allowed to move).
  const std::string& holdReason() const { return hold_reason_; }
  /// Health for /diagnostics, including faults latched since the last acknowledgeReport().
  DriverStatus status(double now) const;
  /// The status was published: clears the fault latch and the malformed-datagram mark.
  void acknowledgeReport();
  /// Log lines produced since the last call (EMCY of any drive whatever the motion state,
  /// safety holds, malformed datagrams, transport failures).
  std::vector<DriverEvent> takeEvents()
  {
    std::vector<DriverEvent> e;
    e.swap(events_);
    return e;
  }
  /// Master heartbeats sent so far.
  std::size_t masterHeartbeats() const { return master_heartbeats_; }
  const DriveChannel& drive(int i) const { return *drives_[static_cast<std::size_t>(i)]; }
  bool transportOpen() const { return transport_->isOpen(); }
  int transportOpens() const { return link_->opens(); }
  const BaseDriverParams& params() const { return p_; }

private:
  /// A link session started (transport opened or adopted): configure both drives.
  void startSession(double now);
  void busFailure(const std::string& why, double now);
  void dispatch(const can::Frame& f, double now);
  uint16_t powerCommand(DriveChannel& d, bool want_enabled, double now);
  void send(std::vector<can::Frame>& tx, double now);
  /// Queues an event unless one with the same `key` was queued less than log_throttle ago.
  void emit(DriverStatus::Level level, const std::string& key, const std::string& text, double now);
  void recordFault(DriveChannel& d, const std::string& text);
  void superviseFaults(double now);

  BaseDriverParams p_;
  std::shared_ptr<can::Transport> transport_;
  DiffDriveKinematics kin_;
  SpeedLimiter lim_v_;
  SpeedLimiter lim_w_;
  Odometry odom_;
  std::array<std::unique_ptr<DriveChannel>, 2> drives_;

  // transport
  std::unique_ptr<BusLink> link_;  ///< open / drain / send / reopen with back-off (bus_link.h)
  std::string bus_error_;
  double next_master_hb_{ 0.0 };
  std::size_t master_heartbeats_{ 0 };
  std::size_t malformed_seen_{ 0 };      ///< transport's malformed count at the last update
  std::size_t malformed_reported_{ 0 };  ///< ... at the last acknowledgeReport()

  // events and their throttle (key -> last time queued, occurrences suppressed since)
  struct Throttle
  {
    double last{ -1e9 };
    std::size_t suppressed{ 0 };
  };
  std::vector<DriverEvent> events_;
  std::map<std::string, Throttle> throttle_;
  std::string last_hard_;            ///< hold reason of the previous cycle (error holds only)
  double drive_stop_until_{ -1.0 };  ///< a drive stopped on its own: hold both until then
  std::string drive_stop_reason_;

  // command & safety
  double cmd_v_{ 0.0 };
  double cmd_w_{ 0.0 };
  double last_cmd_{ -1e9 };
  bool have_cmd_{ false };
  bool estop_{ false };
  bool watchdog_fired_{ false };
  double watchdog_fired_at_{ -1.0 };
  bool ramped_to_zero_{ true };
  bool motion_allowed_{ false };
  std::string hold_reason_;
  double v_out_{ 0.0 };
  double w_out_{ 0.0 };
  WheelSpeeds wheel_cmd_;

  // odometry
  bool odom_ref_{ false };
  std::array<int32_t, 2> last_counts_{ { 0, 0 } };
  std::array<bool, 2> got_counts_{ { false, false } };
  std::array<int32_t, 2> new_counts_{ { 0, 0 } };
  double last_sample_time_{ 0.0 };
  double sync_time_{ 0.0 };
  bool odom_new_{ false };
  double odom_stamp_{ 0.0 };
};

}  // namespace base_driver
}  // namespace trolley

#endif  // TROLLEY_BASE_DRIVER_BASE_DRIVER_H
