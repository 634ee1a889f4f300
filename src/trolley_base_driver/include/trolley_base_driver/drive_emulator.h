#ifndef TROLLEY_BASE_DRIVER_DRIVE_EMULATOR_H
#define TROLLEY_BASE_DRIVER_DRIVE_EMULATOR_H

/// @file drive_emulator.h
/// Emulated CiA 402 wheel drives (std only) so the real driver runs against every simulated
/// transport: an object dictionary with expedited SDO server, NMT slave, heartbeat producer,
/// mappable RPDO/TPDO (synchronous or event-timer), the power state machine of cia402.h,
/// profile-velocity following with the configured acceleration/deceleration ramps, encoder
/// counts (from the simulator's wheel state, or integrated), EMCY on injected faults, and
/// injected faults (fault_injection.h: frame loss bursts, latency, EMCY, heartbeat loss,
/// dropouts, power loss).
///
/// Supervision of the master as CiA 301/402 define it, configured by the master (all off after
/// power-on, as on a real drive):
///  - consumer heartbeat 0x1016:1 = (master node id << 16) | time [ms]: armed by the first
///    heartbeat of that node; none within the time -> EMCY 0x8130 and the 0x6007 action;
///  - RPDO deadline 0x1400:5 [ms]: armed by the first RPDO; none within it -> EMCY 0x8250 and
///    the 0x6007 action;
///  - NMT leaving operational while enabled -> the 0x6007 action;
///  - abort connection option 0x6007 (in Operation enabled): 1 fault (13), 2 disable voltage (9),
///    3 quick stop (11: ramp to 0 with 0x6085, then Quick stop active); default 3.
/// While such a communication error is active no command re-enables the drive; when the master
/// is heard again (heartbeat, RPDO) the error is cleared (EMCY 0x0000) and the drive stays
/// stopped until the master enables it again.

#include <algorithm>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "trolley_base_driver/bus_link.h"
#include "trolley_base_driver/canopen.h"
#include "trolley_base_driver/cia402.h"
#include "trolley_base_driver/fault_injection.h"
#include "trolley_base_driver/transport.h"

namespace trolley
{
namespace base_driver
{

/// One emulated drive.
struct EmulatedDriveParams
{
  std::string name{ "left" };
  int node_id{ 1 };
  int polarity{ 1 };                  ///< must match the mounting the driver is configured for
  double counts_per_rev{ 4096.0 };    ///< [-]
  double gear_ratio{ 1.0 };           ///< [-]
  double wheel_state_timeout{ 0.5 };  ///< external wheel state older than this is ignored [s]
};

class EmulatedDrive
{
public:
  explicit EmulatedDrive(const EmulatedDriveParams& p);
  /// Power-on: dictionary defaults, NMT pre-operational, boot-up message.
  void powerOn(double now, std::vector<can::Frame>& tx);
  /// Processes one received frame.
  void handle(const can::Frame& f, double now, std::vector<can::Frame>& tx);
  /// Advances the drive by dt [s]: motion ramps, encoder, heartbeat, event TPDOs.
  void step(double now, double dt, std::vector<can::Frame>& tx);

  /// Simulated wheel (including slip) at `now`: angle [rad] and speed [rad/s], forward positive.
  void setWheelState(double position, double velocity, double now);
  /// Injects a drive fault: transition 13, EMCY with `code`. If `latched`, fault resets fail
  /// until clearLatch().
  void injectFault(uint16_t code, double now, std::vector<can::Frame>& tx, bool latched = false);
  void clearLatch() { latched_ = false; }
  /// Silences the drive (no reception, no transmission) until `until` [s]; reboot at the end
  /// if `reboot` (power loss) else resume (cable glitch).
  void dropout(double now, double duration, bool reboot);
  bool silent(double now) const { return now < silent_until_; }
  /// Stops producing the heartbeat (everything else continues) until `now + duration` [s].
  void muteHeartbeat(double now, double duration) { hb_mute_until_ = now + std::max(0.0, duration); }
  /// Latched faults (injectFault(..., true)) can be reset from `until` [s] on.
  void unlatchAt(double until) { unlatch_at_ = until; }

  /// Commanded wheel speed after the drive's ramps [rad/s], forward positive.
  double wheelVelocity() const;
  /// Encoder-derived wheel angle [rad] (what the driver sees), forward positive.
  double wheelPosition() const;
  cia402::State state() const { return state_; }
  canopen::NmtState nmt() const { return nmt_; }
  int32_t targetVelocity() const;
  /// Dictionary read (for tests); false if the entry does not exist.
  bool read(uint16_t index, uint8_t sub, uint32_t& value) const;
  const EmulatedDriveParams& params() const { return p_; }
  /// Count of RPDOs applied (for tests).
  std::size_t rpdoCount() const { return rpdo_count_; }
  /// EMCY codes sent so far, in order (for tests).
  const std::vector<uint16_t>& emcyLog() const { return emcy_log_; }
  /// Times the abort connection action (0x6007) was taken (for tests).
  std::size_t connectionAborts() const { return aborts_; }

private:
  struct Entry
  {
    uint32_t value{ 0 };
    uint8_t size{ 4 };  ///< bytes
    bool writable{ true };
    bool mappable{ false };
  };
  static uint32_t key(uint16_t index, uint8_t sub) { return (static_cast<uint32_t>(index) << 8) | sub; }
  void defaults(bool communication_only);
  void bootUp(double now, std::vector<can::Frame>& tx);
  void handleNmt(const can::Frame& f, double now, std::vector<can::Frame>& tx);
  void handleSdo(const can::Frame& f, std::vector<can::Frame>& tx);
  void handleRpdo(const can::Frame& f, std::vector<can::Frame>& tx);
  bool sendTpdo(uint16_t comm, std::vector<can::Frame>& tx);
  uint32_t sdoWriteCheck(uint16_t index, uint8_t sub, uint8_t size, uint32_t value) const;
  void applyControlword(double now, std::vector<can::Frame>& tx);
  uint32_t od(uint16_t index, uint8_t sub = 0) const;
  void setOd(uint16_t index, uint8_t sub, uint32_t v);
  void emcy(uint16_t code, std::vector<can::Frame>& tx);
  /// The master was lost (`bit`: kCommHeartbeat | kCommRpdo): EMCY `code`, 0x6007 action.
  void commError(uint8_t bit, uint16_t code, std::vector<can::Frame>& tx);
  /// The master was heard again: clears `bit`, EMCY 0x0000 when no error is left.
  void commRestored(uint8_t bit, std::vector<can::Frame>& tx);
  /// The abort connection action of 0x6007, taken in Operation enabled only (`code` goes to
  /// 0x603F when the action is a fault).
  void abortConnection(uint16_t code);
  /// Motion, encoder, supervision, heartbeat and event TPDOs (frames appended to tx).
  void stepAlive(double now, double dt, std::vector<can::Frame>& tx);
  static constexpr uint8_t kCommHeartbeat = 0x01;
  static constexpr uint8_t kCommRpdo = 0x02;

  EmulatedDriveParams p_;
  uint8_t node_;
  std::map<uint32_t, Entry> od_;
  canopen::NmtState nmt_{ canopen::NmtState::kUnknown };
  cia402::State state_{ cia402::State::kNotReadyToSwitchOn };
  uint16_t last_cw_{ 0 };
  bool controlword_written_{ false };  ///< the SDO being handled wrote 0x6040
  double velocity_{ 0.0 };             ///< motor velocity after ramps [increments/s]
  double position_{ 0.0 };             ///< motor position [increments]
  double ext_offset_{ 0.0 };           ///< increments at power-on (encoders count from 0 after boot)
  bool ext_valid_{ false };
  bool ext_offset_set_{ false };
  double ext_position_{ 0.0 };
  double ext_velocity_{ 0.0 };
  double ext_time_{ -1e9 };
  double next_heartbeat_{ 0.0 };
  std::map<uint16_t, double> next_event_;
  std::map<uint16_t, int> sync_count_;
  double silent_until_{ -1e9 };
  bool reboot_after_silence_{ false };
  bool pending_reboot_{ false };
  bool latched_{ false };
  std::size_t rpdo_count_{ 0 };
  double last_rpdo_{ -1e9 };
  bool rpdo_deadline_armed_{ false };  ///< an RPDO arrived since 0x1400:5 was set / the last expiry
  double master_hb_last_{ -1e9 };
  bool master_hb_armed_{ false };  ///< a heartbeat of the 0x1016:1 node arrived since set / expiry
  uint8_t comm_errors_{ 0 };       ///< kCommHeartbeat | kCommRpdo
  double hb_mute_until_{ -1e9 };
  double unlatch_at_{ -1.0 };
  std::vector<uint16_t> emcy_log_;
  std::size_t aborts_{ 0 };
  bool rpdo_pending_{ false };  ///< synchronous RPDO received, applied at the next SYNC
  can::Frame rpdo_frame_;
};

/// Two drives behind one transport, as on the robot's bus.
class DriveEmulator
{
public:
  DriveEmulator(const EmulatedDriveParams& left, const EmulatedDriveParams& right,
                std::shared_ptr<can::Transport> transport, double drop_probability = 0.0, unsigned seed = 1);
  /// Drains the transport, steps the drives to `now` [s] and sends their frames. Opens (and
  /// after an error reopens, every 0.5 s) the transport as needed.
  void update(double now);
  EmulatedDrive& drive(int i) { return *drives_[static_cast<std::size_t>(i)]; }
  const EmulatedDrive& drive(int i) const { return *drives_[static_cast<std::size_t>(i)]; }
  /// Frames injected by tests (faults) are sent at the next update().
  std::vector<can::Frame>& pending() { return pending_; }
  const std::string& lastError() const { return error_; }
  bool transportOpen() const { return transport_->isOpen(); }
  /// Frames lost to drop_probability and can_loss bursts (both directions).
  std::size_t framesDropped() const { return dropped_; }
  /// Frames that went through a latency spike.
  std::size_t framesDelayed() const { return delayed_; }

  /// Applies a fault request at `now` [s] (fault_injection.h); its effects run on the same clock
  /// as update().
  void inject(const FaultRequest& r, double now);
  bool canLossActive(double now) const { return now < loss_until_; }
  bool latencyActive(double now) const { return now < delay_until_; }

private:
  struct Timed
  {
    double release;  ///< [s]
    can::Frame frame;
  };
  /// Frame loss of the current can_loss burst, plus drop_probability for `transmitted` frames.
  bool lose(double now, bool transmitted);
  /// Queues `f` behind the frames already held, released after the current extra delay.
  void hold(std::deque<Timed>& q, const can::Frame& f, double now);
  /// The link failed (closed, reopen scheduled): frames held in either direction are lost.
  void linkFailed();

  /// A closed or failed transport is reopened after this [s] (no back-off growth).
  static constexpr double kReopenPeriod = 0.5;

  std::vector<std::unique_ptr<EmulatedDrive>> drives_;
  std::shared_ptr<can::Transport> transport_;
  BusLink link_;  ///< open / drain / send / reopen, shared with the driver (bus_link.h)
  double drop_probability_;
  std::mt19937 rng_;
  bool powered_{ false };
  double last_{ 0.0 };
  std::vector<can::Frame> pending_;
  std::string error_;
  std::size_t dropped_{ 0 };
  std::size_t delayed_{ 0 };
  double loss_fraction_{ 0.0 };
  double loss_until_{ -1e9 };
  double delay_{ 0.0 };
  double delay_until_{ -1e9 };
  std::deque<Timed> rx_hold_;
  std::deque<Timed> tx_hold_;
};

}  // namespace base_driver
}  // namespace trolley

#endif  // TROLLEY_BASE_DRIVER_DRIVE_EMULATOR_H
