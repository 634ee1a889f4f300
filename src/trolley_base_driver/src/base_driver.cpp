#include "trolley_base_driver/base_driver.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace trolley
{
namespace base_driver
{

using canopen::SdoRequest;
using cia402::Command;
using cia402::State;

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

std::string hex(uint32_t v, int digits)
{
  char buf[16];
  std::snprintf(buf, sizeof(buf), "0x%0*X", digits, static_cast<unsigned>(v));
  return buf;
}

const char* phaseText(DriveChannel::Phase p)
{
  switch (p)
  {
    case DriveChannel::Phase::kOffline:
      return "offline";
    case DriveChannel::Phase::kConfiguring:
      return "configuring";
    case DriveChannel::Phase::kConfigFailed:
      return "configuration failed";
    case DriveChannel::Phase::kRunning:
      return "running";
  }
  return "?";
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

// =============================================================================================
DriveChannel::DriveChannel(const DriveParams& p, const BaseDriverParams& bp)
  : p_(p)
  , bp_(bp)
  , sdo_(static_cast<uint8_t>(p.node_id), bp.sdo_timeout, bp.sdo_retries)
  , hb_(static_cast<uint8_t>(p.node_id), bp.heartbeat_timeout)
{
  fault_backoff = bp.fault_reset_backoff;
}

std::vector<SdoRequest> DriveChannel::configuration() const
{
  std::vector<SdoRequest> q;
  auto w = [&q](uint16_t index, uint8_t sub, uint8_t size, uint32_t value, const std::string& label) {
    SdoRequest r;
    r.write = true;
    r.index = index;
    r.subindex = sub;
    r.size = size;
    r.value = value;
    r.label = label;
    q.push_back(r);
  };
  SdoRequest type;
  type.write = false;
  type.index = 0x1000;
  type.label = "device type (CiA 402 drive)";
  type.expect_mask = 0xFFFF;
  type.expected = 402;
  q.push_back(type);

  const auto ms = [](double s) { return static_cast<uint32_t>(std::lround(s * 1000.0)); };
  w(0x1017, 0, 2, ms(bp_.heartbeat_period), "heartbeat producer time");
  // the drive supervises us: no heartbeat of the master within this time -> EMCY 0x8130 and the
  // abort connection action (0x6007)
  w(0x1016, 1, 4,
    canopen::heartbeatConsumerEntry(static_cast<uint8_t>(bp_.master_node_id),
                                    static_cast<uint16_t>(ms(bp_.master_heartbeat_timeout))),
    "consumer heartbeat time (master node " + std::to_string(bp_.master_node_id) + ")");
  // RPDO1: controlword + target velocity; with SYNC both drives apply it at the same SYNC (type 1),
  // otherwise on reception (type 255)
  const uint32_t rpdo = p_.rpdo();
  w(0x1400, 1, 4, 0x80000000u | rpdo, "RPDO1 disable");
  w(0x1600, 0, 1, 0, "RPDO1 mapping clear");
  w(0x1600, 1, 4, 0x60400010u, "RPDO1 map controlword");
  w(0x1600, 2, 4, 0x60FF0020u, "RPDO1 map target velocity");
  w(0x1600, 0, 1, 2, "RPDO1 mapping count");
  w(0x1400, 2, 1, bp_.use_sync ? 1u : 255u, "RPDO1 transmission type");
  w(0x1400, 5, 2, ms(bp_.rpdo_deadline), "RPDO1 deadline (event timer)");  // -> EMCY 0x8250 + 0x6007 action
  w(0x1400, 1, 4, rpdo, "RPDO1 enable");
  // TPDO1: statusword + velocity actual; TPDO2: position actual
  const uint8_t type_tx = bp_.use_sync ? 1 : 255;
  const uint32_t event = bp_.use_sync ? 0u : static_cast<uint32_t>(bp_.tpdo_event_period_ms);
  struct Tpdo
  {
    uint16_t comm;
    uint32_t cob;
    std::vector<uint32_t> map;
    const char* name;
  };
  const Tpdo tpdos[] = { { 0x1800, p_.tpdo1(), { 0x60410010u, 0x606C0020u }, "TPDO1" },
                         { 0x1801, p_.tpdo2(), { 0x60640020u }, "TPDO2" } };
  for (const auto& t : tpdos)
  {
    const std::string n = t.name;
    const uint16_t map = static_cast<uint16_t>(t.comm + 0x200);
    w(t.comm, 1, 4, 0xC0000000u | t.cob, n + " disable");
    w(map, 0, 1, 0, n + " mapping clear");
    for (std::size_t i = 0; i < t.map.size(); ++i)
      w(map, static_cast<uint8_t>(i + 1), 4, t.map[i], n + " map entry " + std::to_string(i + 1));
    w(map, 0, 1, static_cast<uint32_t>(t.map.size()), n + " mapping count");
    w(t.comm, 2, 1, type_tx, n + " transmission type");
    w(t.comm, 5, 2, event, n + " event timer");
    w(t.comm, 1, 4, 0x40000000u | t.cob, n + " enable");
  }
  const double cpr = bp_.countsPerRadian();
  auto accel = [cpr](double rad_s2) { return static_cast<uint32_t>(std::lround(rad_s2 * cpr)); };
  w(cia402::kModesOfOperation, 0, 1, static_cast<uint8_t>(cia402::kModeProfileVelocity), "mode of operation = profile velocity");
  w(cia402::kProfileAcceleration, 0, 4, accel(bp_.drive_acceleration), "profile acceleration");
  w(cia402::kProfileDeceleration, 0, 4, accel(bp_.drive_deceleration), "profile deceleration");
  w(cia402::kQuickStopDeceleration, 0, 4, accel(bp_.quick_stop_deceleration), "quick stop deceleration");
  w(cia402::kQuickStopOptionCode, 0, 2, static_cast<uint16_t>(bp_.quick_stop_option_code), "quick stop option code");
  w(cia402::kAbortConnectionOptionCode, 0, 2, static_cast<uint16_t>(bp_.abort_connection_option_code),
    "abort connection option code");
  w(cia402::kTargetVelocity, 0, 4, 0, "target velocity = 0");
  SdoRequest mode;
  mode.write = false;
  mode.index = cia402::kModesOfOperationDisplay;
  mode.label = "mode of operation display";
  mode.expect_mask = 0xFF;
  mode.expected = static_cast<uint32_t>(cia402::kModeProfileVelocity);
  q.push_back(mode);
  return q;
}

void DriveChannel::beginConfiguration(double now, std::vector<can::Frame>& tx)
{
  phase_ = Phase::kConfiguring;
  ++config_attempts_;
  state_ = State::kUnknown;
  position_new_ = false;
  hop_started = -1.0;
  enabled_since = -1.0;
  enabled_by_us = false;
  hb_.takeBootUp();
  tx.push_back(canopen::makeNmt(canopen::NmtCommand::kPreOperational, static_cast<uint8_t>(p_.node_id)));
  sdo_.start(configuration());
  sdo_.update(now, tx);
}

void DriveChannel::goOffline()
{
  phase_ = Phase::kOffline;
  sdo_.reset();
  hb_.reset();
  state_ = State::kUnknown;
  position_new_ = false;
  enabled_by_us = false;
}

bool DriveChannel::heartbeatLost(double now) const { return phase_ != Phase::kOffline && hb_.lost(now); }

bool DriveChannel::feedbackLost(double now) const
{
  if (phase_ != Phase::kRunning || hb_.state() != canopen::NmtState::kOperational)
    return false;
  const double since_start = now - started_at_;
  if (since_start < bp_.feedback_timeout + bp_.heartbeat_period)
    return false;  // grace period after NMT start
  return now - last_tpdo1_ > bp_.feedback_timeout || now - last_tpdo2_ > bp_.feedback_timeout;
}

bool DriveChannel::takePosition(int32_t& counts)
{
  if (!position_new_)
    return false;
  position_new_ = false;
  counts = position_;
  return true;
}

bool DriveChannel::handle(const can::Frame& f, double now)
{
  if (f.error || f.extended)
    return false;
  if (sdo_.handle(f))
    return true;
  if (hb_.handle(f, now))
    return true;
  if (f.id == canopen::kCobEmcy + static_cast<uint32_t>(p_.node_id))
  {
    uint8_t node = 0;
    canopen::Emcy e;
    if (canopen::decodeEmcy(f, node, e))
    {
      last_emcy_ = e.describe();
      emcy_active_ = e.code != 0;
      emcy_rx_.push_back(e);
    }
    return true;
  }
  if (phase_ != Phase::kRunning || f.rtr)
    return false;
  if (f.id == p_.tpdo1() && f.dlc >= 6)
  {
    statusword_ = can::getU16(&f.data[0]);
    state_ = cia402::decodeStatusword(statusword_);
    velocity_actual_ = static_cast<int32_t>(can::getU32(&f.data[2]));
    last_tpdo1_ = now;
    return true;
  }
  if (f.id == p_.tpdo2() && f.dlc >= 4)
  {
    position_ = static_cast<int32_t>(can::getU32(&f.data[0]));
    position_new_ = true;
    last_tpdo2_ = now;
    return true;
  }
  return false;
}

void DriveChannel::update(double now, std::vector<can::Frame>& tx)
{
  const uint8_t node = static_cast<uint8_t>(p_.node_id);
  switch (phase_)
  {
    case Phase::kOffline:
      return;
    case Phase::kConfiguring:
      if (hb_.takeBootUp())
      {
        // rebooted while we configured it: its dictionary is back to defaults, start over
        --config_attempts_;
        beginConfiguration(now, tx);
        return;
      }
      sdo_.update(now, tx);
      if (sdo_.status() == canopen::SdoClient::Status::kIdle)
      {
        tx.push_back(canopen::makeNmt(canopen::NmtCommand::kStart, node));
        phase_ = Phase::kRunning;
        started_at_ = now;
        last_tpdo1_ = last_tpdo2_ = now;
        error_.clear();
      }
      else if (sdo_.status() == canopen::SdoClient::Status::kFailed)
      {
        error_ = sdo_.error();
        phase_ = Phase::kConfigFailed;
        retry_at_ = now + bp_.config_retry_backoff;
      }
      return;
    case Phase::kConfigFailed:
      if (now >= retry_at_)
        beginConfiguration(now, tx);
      return;
    case Phase::kRunning:
      if (hb_.takeBootUp())
      {
        error_ = "drive rebooted (boot-up message): reconfiguring";
        beginConfiguration(now, tx);
        return;
      }
      if ((hb_.state() == canopen::NmtState::kPreOperational || hb_.state() == canopen::NmtState::kStopped) &&
          now - started_at_ > bp_.heartbeat_timeout)
      {
        // someone else (or a drive-side reset) left it out of operational: start it again
        tx.push_back(canopen::makeNmt(canopen::NmtCommand::kStart, node));
        started_at_ = now;
      }
      return;
  }
}

// =============================================================================================
BaseDriver::BaseDriver(const BaseDriverParams& params, std::shared_ptr<can::Transport> transport)
  : p_(params), transport_(std::move(transport))
{
  p_.validate();
  if (!transport_)
    throw std::invalid_argument("base_driver: transport must not be null");
  kin_ = DiffDriveKinematics(p_.wheel_radius, p_.wheel_separation);
  lim_v_ = SpeedLimiter(p_.max_linear_velocity, p_.max_linear_acceleration, p_.max_linear_deceleration);
  lim_w_ = SpeedLimiter(p_.max_angular_velocity, p_.max_angular_acceleration, p_.max_angular_deceleration);
  odom_.setKinematics(kin_);
  drives_[0] = std::make_unique<DriveChannel>(p_.left, p_);
  drives_[1] = std::make_unique<DriveChannel>(p_.right, p_);
  reopen_backoff_ = p_.reopen_backoff;
  malformed_seen_ = malformed_reported_ = transport_->malformedCount();
}

void BaseDriver::emit(DriverStatus::Level level, const std::string& key, const std::string& text, double now)
{
  Throttle& t = throttle_[key];
  if (now - t.last < p_.log_throttle)
  {
    ++t.suppressed;
    return;
  }
  DriverEvent e;
  e.level = level;
  e.text = text;
  if (t.suppressed > 0)
    e.text += " (" + std::to_string(t.suppressed) + " more like it in the last " +
              std::to_string(static_cast<int>(std::ceil(now - t.last))) + " s)";
  t.last = now;
  t.suppressed = 0;
  events_.push_back(std::move(e));
}

void BaseDriver::recordFault(DriveChannel& d, const std::string& text)
{
  constexpr std::size_t kMaxLatched = 8;
  ++d.faults_total;
  ++d.faults_unreported;
  d.unreported_faults.push_back(text);
  if (d.unreported_faults.size() > kMaxLatched)
    d.unreported_faults.erase(d.unreported_faults.begin());
}

void BaseDriver::superviseFaults(double now)
{
  for (auto& dp : drives_)
  {
    DriveChannel& d = *dp;
    const std::string n = d.params().name + " drive (node " + std::to_string(d.params().node_id) + ")";
    for (const canopen::Emcy& e : d.takeEmcy())
    {
      if (e.code != canopen::kEmcyNoError)
      {
        recordFault(d, "EMCY " + e.describe());
        d.fault_episode = true;
        emit(DriverStatus::kError, n + " EMCY " + hex(e.code, 4), n + " EMCY " + e.describe(), now);
      }
      else
      {
        emit(DriverStatus::kOk, n + " EMCY reset", n + " EMCY " + e.describe() + ": the drive cleared its errors", now);
      }
    }
    const bool in_fault = d.state() == State::kFault || d.state() == State::kFaultReactionActive;
    if (in_fault && !d.fault_episode)
    {
      const std::string text = std::string("fault state (") + cia402::toString(d.state()) + ", statusword " +
                               hex(d.statusword(), 4) + ") without EMCY";
      recordFault(d, text);
      d.fault_episode = true;
      emit(DriverStatus::kError, n + " fault state", n + " " + text, now);
    }
    if (!in_fault && !d.emcyActive())
      d.fault_episode = false;
  }
  const std::size_t m = transport_->malformedCount();
  if (m > malformed_seen_)
  {
    emit(DriverStatus::kWarn, "malformed",
         std::to_string(m - malformed_seen_) + " malformed datagram(s) from " + transport_->describe() +
             " dropped (" + std::to_string(m) + " in total); last: " + transport_->lastMalformed(),
         now);
    malformed_seen_ = m;
  }
}

void BaseDriver::acknowledgeReport()
{
  for (auto& d : drives_)
  {
    d->faults_unreported = 0;
    d->unreported_faults.clear();
  }
  malformed_reported_ = transport_->malformedCount();
}

CommandResult BaseDriver::setCommand(double v, double omega, double now)
{
  if (!std::isfinite(v) || !std::isfinite(omega))
    return CommandResult::kRejectedNonFinite;
  if (std::fabs(v) > p_.reject_linear_velocity || std::fabs(omega) > p_.reject_angular_velocity)
    return CommandResult::kRejectedRange;
  if (estop_)
    return CommandResult::kIgnoredEStop;
  CommandResult r = CommandResult::kAccepted;
  if (std::fabs(v) > p_.max_linear_velocity || std::fabs(omega) > p_.max_angular_velocity)
    r = CommandResult::kClamped;
  cmd_v_ = std::clamp(v, -p_.max_linear_velocity, p_.max_linear_velocity);
  cmd_w_ = std::clamp(omega, -p_.max_angular_velocity, p_.max_angular_velocity);
  last_cmd_ = now;
  have_cmd_ = true;
  watchdog_fired_ = false;
  ramped_to_zero_ = false;
  return r;
}

void BaseDriver::setEStop(bool engaged, double /*now*/)
{
  if (engaged && !estop_)
  {
    have_cmd_ = false;  // a command from before the e-stop never resumes motion
    cmd_v_ = cmd_w_ = 0.0;
    v_out_ = w_out_ = 0.0;
    ramped_to_zero_ = true;
    watchdog_fired_ = false;
  }
  estop_ = engaged;
}

bool BaseDriver::takeOdometry(double& stamp)
{
  if (!odom_new_)
    return false;
  odom_new_ = false;
  stamp = odom_stamp_;
  return true;
}

void BaseDriver::tryOpen(double now)
{
  if (now < reopen_at_)
    return;
  std::string err;
  // an already open transport (the adapter opened it at start-up to fail early on a port
  // conflict) is adopted; otherwise opened here
  if (transport_->isOpen() || transport_->open(err))
  {
    link_up_ = true;
    ++opens_;
    bus_error_.clear();
    next_master_hb_ = now;
    std::vector<can::Frame> tx;
    for (auto& d : drives_)
      d->beginConfiguration(now, tx);
    send(tx, now);
  }
  else
  {
    bus_error_ = "cannot open " + transport_->describe() + ": " + err;
    emit(DriverStatus::kError, "open failed", bus_error_ + "; retrying in " + std::to_string(reopen_backoff_) + " s", now);
    reopen_at_ = now + reopen_backoff_;
    reopen_backoff_ = std::min(2.0 * reopen_backoff_, p_.reopen_backoff_max);
  }
}

void BaseDriver::busFailure(const std::string& why, double now)
{
  transport_->close();
  link_up_ = false;
  bus_error_ = transport_->describe() + ": " + why;
  ++bus_failures_;
  emit(DriverStatus::kError, "bus failure", "transport failed, both drives stop on their own (master silent): " +
                                                bus_error_ + "; reopening in " + std::to_string(reopen_backoff_) + " s",
       now);
  for (auto& d : drives_)
    d->goOffline();
  reopen_at_ = now + reopen_backoff_;
  reopen_backoff_ = std::min(2.0 * reopen_backoff_, p_.reopen_backoff_max);
  motion_allowed_ = false;
  v_out_ = w_out_ = 0.0;
  wheel_cmd_ = WheelSpeeds();
  odom_ref_ = false;
  got_counts_ = { { false, false } };
  hold_reason_ = "transport down: " + bus_error_;
}

void BaseDriver::send(std::vector<can::Frame>& tx, double now)
{
  for (const auto& f : tx)
  {
    std::string err;
    if (!transport_->send(f, err))
    {
      busFailure("send failed: " + err, now);
      break;
    }
  }
  tx.clear();
}

void BaseDriver::dispatch(const can::Frame& f, double now)
{
  for (auto& d : drives_)
    if (d->handle(f, now))
      return;
}

uint16_t BaseDriver::powerCommand(DriveChannel& d, bool want_enabled, double now)
{
  const State s = d.state();
  if (s == State::kFault || s == State::kFaultReactionActive)
  {
    d.enabled_since = -1.0;
    d.hop_started = -1.0;
    if (!d.fault_seen)
    {
      d.fault_seen = true;
      d.fault_next_reset = now + d.fault_backoff;
    }
    if (s == State::kFault && now >= d.fault_next_reset)
    {
      d.fault_backoff = std::min(2.0 * d.fault_backoff, p_.fault_reset_backoff_max);
      d.fault_next_reset = now + d.fault_backoff;
      ++d.fault_resets;
      return cia402::controlword(Command::kFaultReset);  // transition 15 on the rising edge of bit 7
    }
    return cia402::controlword(Command::kDisableVoltage);  // bit 7 low: the next reset is an edge
  }
  d.fault_seen = false;
  if (s == State::kOperationEnabled)
  {
    if (d.enabled_since < 0.0)
      d.enabled_since = now;
    if (now - d.enabled_since > p_.fault_reset_backoff_max)
      d.fault_backoff = p_.fault_reset_backoff;  // stable again: forget earlier faults
  }
  else
  {
    d.enabled_since = -1.0;
  }
  if (!want_enabled)
  {
    d.hop_started = -1.0;
    // Operation enabled -> quick stop active (11); elsewhere quick stop keeps the drive disabled.
    return cia402::controlword(Command::kQuickStop);
  }
  if (s == State::kOperationEnabled)
  {
    d.hop_started = -1.0;
    return cia402::controlword(Command::kEnableOperation);
  }
  const cia402::Transition* t = cia402::planNext(s, State::kOperationEnabled);
  if (t == nullptr)
    return cia402::controlword(Command::kDisableVoltage);  // not ready / unknown: wait
  if (d.hop_started < 0.0 || d.hop_from != s)
  {
    d.hop_from = s;
    d.hop_started = now;
  }
  else if (now - d.hop_started > p_.state_transition_timeout)
  {
    d.hop_error = "transition " + std::to_string(t->number) + " (" + cia402::toString(t->from) + " -> " +
                  cia402::toString(t->to) + ") did not complete within " +
                  std::to_string(p_.state_transition_timeout) + " s";
    d.hop_started = now;
    return cia402::controlword(Command::kDisableVoltage);  // restart the sequence from a defined state
  }
  return cia402::controlword(t->command);
}

void BaseDriver::update(double now)
{
  odom_new_ = false;
  if (!link_up_ || !transport_->isOpen())
  {
    link_up_ = false;
    tryOpen(now);
    if (!link_up_)
    {
      motion_allowed_ = false;
      v_out_ = w_out_ = 0.0;
      wheel_cmd_ = WheelSpeeds();
      hold_reason_ = "transport down: " + bus_error_;
      return;
    }
  }

  // 1. drain the bus
  for (int n = 0; n < 4096; ++n)
  {
    can::Frame f;
    std::string err;
    const can::RxStatus st = transport_->receive(f, err);
    if (st == can::RxStatus::kEmpty)
      break;
    if (st == can::RxStatus::kError)
    {
      busFailure("receive failed: " + err, now);
      return;
    }
    if (f.error)
    {
      ++error_frames_;
      if (f.isBusOff())
      {
        busFailure("bus-off reported by the CAN controller", now);
        return;
      }
      continue;
    }
    dispatch(f, now);
  }
  superviseFaults(now);

  // 2. link management per drive
  std::vector<can::Frame> tx;
  bool all_running = true;
  for (auto& d : drives_)
  {
    d->update(now, tx);
    all_running = all_running && d->phase() == DriveChannel::Phase::kRunning;
  }
  if (all_running)
    reopen_backoff_ = p_.reopen_backoff;

  // 3. odometry from synchronous encoder samples of both wheels
  if (!all_running)
  {
    odom_ref_ = false;
    got_counts_ = { { false, false } };
  }
  for (std::size_t i = 0; i < 2; ++i)
  {
    int32_t c = 0;
    if (drives_[i]->takePosition(c))
    {
      new_counts_[i] = c;
      got_counts_[i] = true;
    }
  }
  if (all_running && got_counts_[0] && got_counts_[1])
  {
    const double t = p_.use_sync ? sync_time_ : now;
    if (odom_ref_)
    {
      const double k = 1.0 / p_.countsPerRadian();
      const auto delta = [](int32_t a, int32_t b) {  // wrap-safe a - b
        return static_cast<int32_t>(static_cast<uint32_t>(a) - static_cast<uint32_t>(b));
      };
      const double dl = p_.left.polarity * k * delta(new_counts_[0], last_counts_[0]);
      const double dr = p_.right.polarity * k * delta(new_counts_[1], last_counts_[1]);
      odom_.update(dl, dr, t - last_sample_time_);
      odom_.setTwistFromWheels({ p_.left.polarity * k * drives_[0]->velocityActual(),
                                 p_.right.polarity * k * drives_[1]->velocityActual() });
      odom_new_ = true;
      odom_stamp_ = t;
    }
    odom_ref_ = true;
    last_counts_ = new_counts_;
    last_sample_time_ = t;
    got_counts_ = { { false, false } };
  }

  // 4. safety: why must the robot stand still? (`hard_error`: a failure, logged as ERROR)
  std::string hard;
  bool hard_error = false;
  for (auto& d : drives_)
  {
    const std::string n = d->params().name + " drive (node " + std::to_string(d->params().node_id) + ")";
    hard_error = true;
    if (d->phase() != DriveChannel::Phase::kRunning)
    {
      hard = n + " " + phaseText(d->phase());
      hard_error = d->phase() == DriveChannel::Phase::kConfigFailed;
      if (hard_error)
        hard += ": " + d->error();
    }
    else if (d->heartbeatLost(now))
      hard = n + " heartbeat lost";
    else if (d->feedbackLost(now))
      hard = n + " PDO feedback lost";
    else if (d->state() == State::kFault || d->state() == State::kFaultReactionActive)
      hard = n + " in fault: " + (d->lastEmcy().empty() ? std::string("no EMCY received") : d->lastEmcy());
    if (!hard.empty())
      break;
    hard_error = false;
  }
  // A drive that left Operation enabled although we told it to stay there stopped on its own:
  // it lost us (consumer heartbeat 0x1016 or RPDO deadline 0x1400:5 -> 0x6007 action). Hold both,
  // so the robot does not turn on one wheel, then re-enable on a fresh command.
  for (auto& d : drives_)
  {
    const State st = d->state();
    if (d->enabled_by_us && d->phase() == DriveChannel::Phase::kRunning && st != State::kOperationEnabled &&
        st != State::kFault && st != State::kFaultReactionActive && st != State::kUnknown)
    {
      const std::string n = d->params().name + " drive (node " + std::to_string(d->params().node_id) + ")";
      drive_stop_until_ = now + p_.drive_stop_hold;
      drive_stop_reason_ = n + " stopped on its own (" + cia402::toString(st) + ", last EMCY " +
                           (d->lastEmcy().empty() ? std::string("none") : d->lastEmcy()) +
                           "): it lost the master (heartbeat or RPDO deadline)";
    }
  }
  if (hard.empty() && now < drive_stop_until_)
  {
    hard = drive_stop_reason_;
    hard_error = true;
  }
  if (estop_)
  {
    hard = "e-stop engaged";
    hard_error = false;
  }
  if (hard_error && hard != last_hard_)
    emit(DriverStatus::kError, "hold " + hard, "holding both drives (quick stop): " + hard, now);
  else if (hard.empty() && !last_hard_.empty())
    emit(DriverStatus::kOk, "recovered", "drives available again after: " + last_hard_, now);
  last_hard_ = hard_error ? hard : std::string();
  const bool cmd_fresh = have_cmd_ && now - last_cmd_ <= p_.cmd_timeout;
  if (have_cmd_ && !cmd_fresh && !watchdog_fired_)
  {
    watchdog_fired_ = true;
    watchdog_fired_at_ = now;
  }
  const bool want_enabled = hard.empty() && (cmd_fresh || !ramped_to_zero_);

  uint16_t cw[2];
  bool both_enabled = true;
  for (std::size_t i = 0; i < 2; ++i)
  {
    cw[i] = powerCommand(*drives_[i], want_enabled, now);
    both_enabled = both_enabled && drives_[i]->state() == State::kOperationEnabled;
    drives_[i]->enabled_by_us = drives_[i]->state() == State::kOperationEnabled &&
                                cw[i] == cia402::controlword(Command::kEnableOperation);
  }
  const bool was_allowed = motion_allowed_;
  motion_allowed_ = want_enabled && both_enabled;

  if (motion_allowed_)
  {
    double tv = cmd_fresh ? cmd_v_ : 0.0, tw = cmd_fresh ? cmd_w_ : 0.0;
    const WheelSpeeds tws = kin_.inverse(tv, tw);
    const double peak = std::max(std::fabs(tws.left), std::fabs(tws.right));
    if (peak > p_.max_wheel_velocity)
    {
      const double s = p_.max_wheel_velocity / peak;  // keep the curvature
      tv *= s;
      tw *= s;
    }
    v_out_ = lim_v_.limit(tv, v_out_, p_.control_period);
    w_out_ = lim_w_.limit(tw, w_out_, p_.control_period);
    hold_reason_.clear();
  }
  else
  {
    v_out_ = w_out_ = 0.0;
    if (!hard.empty())
      hold_reason_ = hard;
    else if (!have_cmd_)
      hold_reason_ = "waiting for cmd_vel";
    else if (!cmd_fresh)
      hold_reason_ = "watchdog: no cmd_vel for more than " + std::to_string(p_.cmd_timeout) + " s";
    else
      hold_reason_ = "enabling drives";
  }
  if (was_allowed && !motion_allowed_ && !hard_error && !hold_reason_.empty())
    emit(DriverStatus::kWarn, "holding", "holding: " + hold_reason_, now);
  if (!cmd_fresh && v_out_ == 0.0 && w_out_ == 0.0)
    ramped_to_zero_ = true;  // the watchdog ramp is done: quick stop from the next cycle
  wheel_cmd_ = motion_allowed_ ? kin_.inverse(v_out_, w_out_) : WheelSpeeds();

  // 5. RPDOs and SYNC
  bool any_running = false;
  const double cpr = p_.countsPerRadian();
  for (std::size_t i = 0; i < 2; ++i)
  {
    const DriveChannel& d = *drives_[i];
    if (d.phase() != DriveChannel::Phase::kRunning)
      continue;
    any_running = true;
    const double wheel = i == 0 ? wheel_cmd_.left : wheel_cmd_.right;
    const double counts = std::clamp(std::round(wheel * cpr * d.params().polarity), -2147483647.0, 2147483647.0);
    can::Frame f(d.params().rpdo(), { 0, 0, 0, 0, 0, 0 });
    can::putU16(&f.data[0], cw[i]);
    can::putU32(&f.data[2], static_cast<uint32_t>(static_cast<int32_t>(counts)));
    tx.push_back(f);
  }
  if (p_.use_sync && any_running)
  {
    tx.push_back(canopen::makeSync());
    sync_time_ = now;
  }
  // 6. our heartbeat (NMT master, operational): the drives' consumers (0x1016) watch it
  if (now >= next_master_hb_)
  {
    tx.push_back(canopen::makeHeartbeat(static_cast<uint8_t>(p_.master_node_id), canopen::NmtState::kOperational));
    ++master_heartbeats_;
    next_master_hb_ += p_.master_heartbeat_period;
    if (next_master_hb_ <= now)
      next_master_hb_ = now + p_.master_heartbeat_period;
  }
  send(tx, now);
}

DriverStatus BaseDriver::status(double now) const
{
  DriverStatus s;
  auto raise = [&s](DriverStatus::Level l, const std::string& msg) {
    if (l > s.level || (l == s.level && s.message.empty()))
    {
      s.level = l;
      s.message = msg;
    }
  };
  if (!transport_->isOpen())
    raise(DriverStatus::kError, "transport down: " + bus_error_);
  for (const auto& d : drives_)
  {
    const std::string n = d->params().name + " drive";
    const std::string pre = d->params().name + " ";
    switch (d->phase())
    {
      case DriveChannel::Phase::kConfigFailed:
        raise(DriverStatus::kError, n + " configuration failed: " + d->error());
        break;
      case DriveChannel::Phase::kConfiguring:
        raise(DriverStatus::kWarn, n + " configuring");
        break;
      default:
        break;
    }
    if (d->heartbeatLost(now))
      raise(DriverStatus::kError, n + " heartbeat lost");
    if (d->feedbackLost(now))
      raise(DriverStatus::kError, n + " PDO feedback lost");
    if (d->state() == State::kFault || d->state() == State::kFaultReactionActive)
      raise(DriverStatus::kError, n + " fault: " + d->lastEmcy());
    if (d->faults_unreported > 0)
      raise(DriverStatus::kError, n + " fault since the last report: " + d->unreported_faults.back() +
                                      (d->faults_unreported > 1
                                           ? " (and " + std::to_string(d->faults_unreported - 1) + " more)"
                                           : std::string()));
    if (!d->hop_error.empty())
      raise(DriverStatus::kWarn, n + ": " + d->hop_error);
    s.values.emplace_back(pre + "node id", std::to_string(d->params().node_id));
    s.values.emplace_back(pre + "link", phaseText(d->phase()));
    s.values.emplace_back(pre + "NMT state", canopen::toString(d->nmtState()));
    s.values.emplace_back(pre + "CiA 402 state", cia402::toString(d->state()));
    s.values.emplace_back(pre + "statusword", hex(d->statusword(), 4));
    s.values.emplace_back(pre + "last EMCY", d->lastEmcy().empty() ? "none" : d->lastEmcy());
    s.values.emplace_back(pre + "fault resets", std::to_string(d->fault_resets));
    s.values.emplace_back(pre + "faults (total)", std::to_string(d->faults_total));
    s.values.emplace_back(pre + "faults since last report", std::to_string(d->faults_unreported));
    if (!d->unreported_faults.empty())
    {
      std::string list;
      for (auto it = d->unreported_faults.rbegin(); it != d->unreported_faults.rend(); ++it)
        list += (list.empty() ? "" : " | ") + *it;
      s.values.emplace_back(pre + "faults since last report (latest first)", list);
    }
    s.values.emplace_back(pre + "configurations", std::to_string(d->configAttempts()));
    if (!d->error().empty())
      s.values.emplace_back(pre + "last error", d->error());
  }
  if (now < drive_stop_until_)
    raise(DriverStatus::kError, drive_stop_reason_);
  const std::size_t malformed = transport_->malformedCount();
  if (malformed > malformed_reported_)
    raise(DriverStatus::kWarn, std::to_string(malformed - malformed_reported_) +
                                   " malformed datagram(s) dropped since the last report; last: " +
                                   transport_->lastMalformed());
  if (estop_)
    raise(DriverStatus::kWarn, "e-stop engaged");
  if (s.message.empty())
    s.message = motion_allowed_ ? "running" : "idle: " + hold_reason_;
  s.values.emplace_back("transport", transport_->describe());
  s.values.emplace_back("transport opens", std::to_string(opens_));
  s.values.emplace_back("bus failures", std::to_string(bus_failures_));
  s.values.emplace_back("error frames", std::to_string(error_frames_));
  s.values.emplace_back("malformed datagrams", std::to_string(malformed));
  if (malformed > 0)
    s.values.emplace_back("last malformed", transport_->lastMalformed());
  s.values.emplace_back("master node id", std::to_string(p_.master_node_id));
  s.values.emplace_back("master heartbeats sent", std::to_string(master_heartbeats_));
  s.values.emplace_back("drive supervision", "consumer heartbeat " + std::to_string(std::lround(p_.master_heartbeat_timeout * 1000.0)) +
                                                 " ms, RPDO deadline " + std::to_string(std::lround(p_.rpdo_deadline * 1000.0)) +
                                                 " ms, abort connection option " +
                                                 std::to_string(p_.abort_connection_option_code));
  if (!bus_error_.empty())
    s.values.emplace_back("last bus error", bus_error_);
  s.values.emplace_back("hold reason", hold_reason_.empty() ? "none" : hold_reason_);
  s.values.emplace_back("watchdog fired", watchdog_fired_ ? "yes" : "no");
  s.values.emplace_back("command v [m/s]", std::to_string(cmd_v_));
  s.values.emplace_back("command omega [rad/s]", std::to_string(cmd_w_));
  s.values.emplace_back("output v [m/s]", std::to_string(v_out_));
  s.values.emplace_back("output omega [rad/s]", std::to_string(w_out_));
  return s;
}

}  // namespace base_driver
}  // namespace trolley
