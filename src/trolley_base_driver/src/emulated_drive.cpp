/// @file emulated_drive.cpp
/// The emulated drive: NMT slave, master supervision, PDOs, power state machine, motion and encoder.

#include <algorithm>
#include <cmath>

#include "emulated_drive_detail.h"
#include "trolley_base_driver/drive_emulator.h"

namespace trolley
{
namespace base_driver
{

using canopen::NmtState;
using cia402::Command;
using cia402::State;
using detail::asSigned;
using detail::countsPerRadian;
using detail::kPdoInvalid;
using detail::sizeOfBits;

EmulatedDrive::EmulatedDrive(const EmulatedDriveParams& p) : p_(p), node_(static_cast<uint8_t>(p.node_id))
{
  defaults(false);
}

void EmulatedDrive::emcy(uint16_t code, std::vector<can::Frame>& tx)
{
  canopen::Emcy e;
  e.code = code;
  e.register_ = static_cast<uint8_t>(od(0x1001));
  tx.push_back(canopen::encodeEmcy(node_, e));
  emcy_log_.push_back(code);
}

void EmulatedDrive::commError(uint8_t bit, uint16_t code, std::vector<can::Frame>& tx)
{
  comm_errors_ |= bit;
  setOd(0x1001, 0, od(0x1001) | 0x10u);  // error register bit 4: communication error
  emcy(code, tx);
  abortConnection(code);
}

void EmulatedDrive::commRestored(uint8_t bit, std::vector<can::Frame>& tx)
{
  if (!(comm_errors_ & bit))
    return;
  comm_errors_ = static_cast<uint8_t>(comm_errors_ & ~bit);
  if (comm_errors_ != 0)
    return;
  setOd(0x1001, 0, od(0x1001) & ~0x10u);
  if (od(0x1001) == 0)
    emcy(canopen::kEmcyNoError, tx);  // no error left
}

void EmulatedDrive::abortConnection(uint16_t code)
{
  if (state_ != State::kOperationEnabled)
    return;  // the abort connection option acts in Operation enabled only
  ++aborts_;
  switch (asSigned(od(cia402::kAbortConnectionOptionCode), 2))
  {
    case cia402::kAbortFaultSignal:
      state_ = State::kFaultReactionActive;  // transition 13
      setOd(cia402::kErrorCode, 0, code);
      setOd(0x1001, 0, od(0x1001) | 0x01u);
      break;
    case cia402::kAbortDisableVoltage:
      state_ = State::kSwitchOnDisabled;  // transition 9: power stage off
      break;
    case cia402::kAbortQuickStop:
      state_ = State::kQuickStopActive;  // transition 11
      break;
    default:
      break;  // 0 = no action (the wheels keep their last target)
  }
  setOd(cia402::kStatusword, 0, cia402::statusword(state_));
}

void EmulatedDrive::bootUp(double now, std::vector<can::Frame>& tx)
{
  nmt_ = NmtState::kPreOperational;
  state_ = State::kSwitchOnDisabled;  // transitions 0 and 1 (self-test passes at once)
  last_cw_ = 0;
  velocity_ = 0.0;
  position_ = 0.0;
  ext_offset_set_ = false;
  next_event_.clear();
  sync_count_.clear();
  rpdo_pending_ = false;
  rpdo_deadline_armed_ = false;
  master_hb_armed_ = false;
  comm_errors_ = 0;
  setOd(cia402::kStatusword, 0, cia402::statusword(state_));
  tx.push_back(canopen::makeHeartbeat(node_, NmtState::kBootUp));
  next_heartbeat_ = now;
}

void EmulatedDrive::powerOn(double now, std::vector<can::Frame>& tx)
{
  defaults(false);
  latched_ = false;
  unlatch_at_ = -1.0;
  bootUp(now, tx);
}

void EmulatedDrive::dropout(double now, double duration, bool reboot)
{
  silent_until_ = now + std::max(0.0, duration);
  reboot_after_silence_ = reboot;
  pending_reboot_ = true;
  if (reboot)
  {
    nmt_ = NmtState::kUnknown;  // powered off
    state_ = State::kNotReadyToSwitchOn;
    velocity_ = 0.0;
  }
}

void EmulatedDrive::setWheelState(double position, double velocity, double now)
{
  if (!std::isfinite(position) || !std::isfinite(velocity))
    return;
  ext_position_ = position;
  ext_velocity_ = velocity;
  ext_time_ = now;
  ext_valid_ = true;
}

void EmulatedDrive::injectFault(uint16_t code, double /*now*/, std::vector<can::Frame>& tx, bool latched)
{
  latched_ = latched;
  unlatch_at_ = -1.0;
  state_ = State::kFaultReactionActive;  // transition 13
  setOd(cia402::kErrorCode, 0, code);
  setOd(0x1001, 0, od(0x1001) | 0x01u);
  setOd(cia402::kStatusword, 0, cia402::statusword(state_));
  emcy(code, tx);
}

double EmulatedDrive::wheelVelocity() const
{
  const double w = p_.polarity * velocity_ / countsPerRadian(p_);
  return w == 0.0 ? 0.0 : w;  // no "-0" in the published JointState
}

double EmulatedDrive::wheelPosition() const
{
  return p_.polarity * static_cast<int32_t>(od(cia402::kPositionActual)) / countsPerRadian(p_);
}

void EmulatedDrive::handle(const can::Frame& f, double now, std::vector<can::Frame>& tx)
{
  if (f.error || f.extended || f.rtr || silent(now) || nmt_ == NmtState::kUnknown)
    return;
  if (f.id == canopen::kCobNmt)
  {
    handleNmt(f, now, tx);
    return;
  }
  const uint32_t consumer = od(0x1016, 1);
  const uint32_t master = (consumer >> 16) & 0xFF;
  if (master != 0 && f.id == canopen::kCobHeartbeat + master)
  {
    if (f.dlc >= 1)
    {
      master_hb_last_ = now;
      master_hb_armed_ = true;  // consumer heartbeat monitoring starts with the first heartbeat
      commRestored(kCommHeartbeat, tx);
    }
    return;
  }
  if (nmt_ == NmtState::kStopped)
    return;
  if (f.id == canopen::kCobSdoRx + node_)
  {
    // The state machine acts on a received controlword only (an SDO to 0x6040 or an RPDO), as a
    // drive does: re-evaluating the stored one on every SDO let a restarted master's first
    // configuration writes re-enable the drive on the dead master's controlword and target velocity.
    controlword_written_ = false;
    handleSdo(f, tx);
    if (controlword_written_)
      applyControlword(now, tx);
    return;
  }
  if (nmt_ != NmtState::kOperational)
    return;
  if (f.id == canopen::kCobSync && f.dlc <= 1)
  {
    if (rpdo_pending_)
    {
      rpdo_pending_ = false;  // synchronous RPDO: actuate at the SYNC, then sample the TPDOs
      handleRpdo(rpdo_frame_, tx);
      applyControlword(now, tx);
    }
    for (uint16_t comm : { uint16_t(0x1800), uint16_t(0x1801) })
    {
      const uint32_t type = od(comm, 2);
      if ((od(comm, 1) & kPdoInvalid) || type == 0 || type > 240)
        continue;
      if (++sync_count_[comm] >= static_cast<int>(type))
      {
        sync_count_[comm] = 0;
        sendTpdo(comm, tx);
      }
    }
    return;
  }
  const uint32_t rpdo = od(0x1400, 1);
  if (!(rpdo & kPdoInvalid) && f.id == (rpdo & 0x7FF))
  {
    last_rpdo_ = now;
    rpdo_deadline_armed_ = true;  // deadline monitoring starts with the first RPDO
    commRestored(kCommRpdo, tx);
    const uint32_t type = od(0x1400, 2);
    if (type <= 240)
    {
      rpdo_frame_ = f;  // the latest one before the SYNC wins
      rpdo_pending_ = true;
      return;
    }
    handleRpdo(f, tx);
    applyControlword(now, tx);
  }
}

void EmulatedDrive::handleNmt(const can::Frame& f, double now, std::vector<can::Frame>& tx)
{
  if (f.dlc != 2 || (f.data[1] != 0 && f.data[1] != node_))
    return;
  const auto leaveOperational = [this](NmtState next) {
    if (nmt_ == NmtState::kOperational)
      abortConnection(0x8100);  // communication abort: the 0x6007 action
    nmt_ = next;
  };
  switch (static_cast<canopen::NmtCommand>(f.data[0]))
  {
    case canopen::NmtCommand::kStart:
      if (nmt_ != NmtState::kOperational)
        last_rpdo_ = now;
      nmt_ = NmtState::kOperational;
      break;
    case canopen::NmtCommand::kStop:
      leaveOperational(NmtState::kStopped);
      break;
    case canopen::NmtCommand::kPreOperational:
      leaveOperational(NmtState::kPreOperational);
      break;
    case canopen::NmtCommand::kResetNode:
      powerOn(now, tx);
      break;
    case canopen::NmtCommand::kResetCommunication:
      defaults(true);
      nmt_ = NmtState::kPreOperational;
      tx.push_back(canopen::makeHeartbeat(node_, NmtState::kBootUp));
      break;
    default:
      break;
  }
}

void EmulatedDrive::handleRpdo(const can::Frame& f, std::vector<can::Frame>& tx)
{
  const uint32_t count = od(0x1600, 0);
  std::size_t byte = 0;
  for (uint8_t s = 1; s <= count; ++s)
    byte += sizeOfBits(od(0x1600, s));
  if (f.dlc < byte)
  {
    emcy(0x8210, tx);  // PDO not processed due to length error
    return;
  }
  byte = 0;
  for (uint8_t s = 1; s <= count; ++s)
  {
    const uint32_t m = od(0x1600, s);
    const uint8_t n = sizeOfBits(m);
    uint32_t v = 0;
    for (uint8_t b = 0; b < n; ++b)
      v |= static_cast<uint32_t>(f.data[byte + b]) << (8 * b);
    byte += n;
    setOd(static_cast<uint16_t>(m >> 16), static_cast<uint8_t>((m >> 8) & 0xFF), v);
  }
  ++rpdo_count_;
}

bool EmulatedDrive::sendTpdo(uint16_t comm, std::vector<can::Frame>& tx)
{
  const uint32_t cob = od(comm, 1);
  if (cob & kPdoInvalid)
    return false;
  const uint16_t map = static_cast<uint16_t>(comm + 0x200);
  can::Frame f(cob & 0x7FF, {});
  const uint32_t count = od(map, 0);
  for (uint8_t s = 1; s <= count; ++s)
  {
    const uint32_t m = od(map, s);
    const uint8_t n = sizeOfBits(m);
    const uint32_t v = od(static_cast<uint16_t>(m >> 16), static_cast<uint8_t>((m >> 8) & 0xFF));
    for (uint8_t b = 0; b < n && f.dlc < 8; ++b)
      f.data[f.dlc++] = static_cast<uint8_t>((v >> (8 * b)) & 0xFF);
  }
  tx.push_back(f);
  return true;
}

void EmulatedDrive::applyControlword(double /*now*/, std::vector<can::Frame>& tx)
{
  const uint16_t cw = static_cast<uint16_t>(od(cia402::kControlword));
  const bool reset_edge = (cw & 0x80) && !(last_cw_ & 0x80);
  last_cw_ = cw;
  if (state_ == State::kFault)
  {
    if (reset_edge && !latched_)
    {
      state_ = State::kSwitchOnDisabled;  // transition 15
      setOd(cia402::kErrorCode, 0, 0);
      setOd(0x1001, 0, 0);
      emcy(0x0000, tx);  // error reset
    }
  }
  else if (state_ != State::kFaultReactionActive && state_ != State::kNotReadyToSwitchOn)
  {
    Command c = cia402::decodeControlword(cw);
    if (c == Command::kFaultReset)
      c = cia402::decodeControlword(static_cast<uint16_t>(cw & ~0x80));
    const cia402::Transition* t = cia402::findTransition(state_, c);
    // "switch on + enable operation" from ready to switch on runs 3 now and 4 on the next command
    if (t == nullptr && c == Command::kEnableOperation && state_ == State::kReadyToSwitchOn)
      t = cia402::findTransition(state_, Command::kSwitchOn);
    // while the master is lost (comm error active) nothing re-enables the power stage, not even
    // a stale "enable operation" still arriving in RPDOs after the heartbeat stopped
    if (t != nullptr && t->to == State::kOperationEnabled && comm_errors_ != 0)
      t = nullptr;
    if (t != nullptr)
    {
      const int option = asSigned(od(cia402::kQuickStopOptionCode), 2);
      // transition 16 only exists with quick stop option codes 5..8
      if (!(t->number == 16 && (option < 5 || option > 8)))
        state_ = t->to;
    }
  }
  setOd(cia402::kStatusword, 0, cia402::statusword(state_));
}

void EmulatedDrive::step(double now, double dt, std::vector<can::Frame>& tx)
{
  if (silent(now))
  {
    if (nmt_ == NmtState::kUnknown)
      return;                      // powered off
    std::vector<can::Frame> lost;  // cable glitch: the drive runs on, nothing reaches the bus
    stepAlive(now, dt, lost);
    return;
  }
  if (pending_reboot_)
  {
    pending_reboot_ = false;
    if (reboot_after_silence_)
      powerOn(now, tx);
  }
  if (nmt_ == NmtState::kUnknown)
    return;
  stepAlive(now, dt, tx);
}

void EmulatedDrive::stepAlive(double now, double dt, std::vector<can::Frame>& tx)
{
  dt = std::clamp(dt, 0.0, 0.1);
  if (latched_ && unlatch_at_ >= 0.0 && now >= unlatch_at_)
  {
    latched_ = false;
    unlatch_at_ = -1.0;
  }
  // supervision of the master (CiA 301 consumer heartbeat, RPDO deadline) -> EMCY + 0x6007 action
  const uint32_t consumer = od(0x1016, 1);
  const double consumer_time = (consumer & 0xFFFF) / 1000.0;
  if (master_hb_armed_ && consumer_time > 0.0 && ((consumer >> 16) & 0xFF) != 0 &&
      now - master_hb_last_ > consumer_time)
  {
    master_hb_armed_ = false;  // one event per loss; re-armed by the next heartbeat
    commError(kCommHeartbeat, canopen::kEmcyHeartbeat, tx);
  }
  const double deadline = od(0x1400, 5) / 1000.0;
  if (rpdo_deadline_armed_ && deadline > 0.0 && nmt_ == NmtState::kOperational && now - last_rpdo_ > deadline)
  {
    rpdo_deadline_armed_ = false;  // re-armed by the next RPDO
    commError(kCommRpdo, canopen::kEmcyRpdoTimeout, tx);
  }
  const auto ramp = [&](double target, double accel, double decel) {
    const bool up = std::fabs(target) > std::fabs(velocity_) && target * velocity_ >= 0.0;
    const double step = (up ? accel : decel) * dt;
    velocity_ += std::clamp(target - velocity_, -step, step);
  };
  const double qs_decel = static_cast<double>(od(cia402::kQuickStopDeceleration));
  switch (state_)
  {
    case State::kOperationEnabled:
    {
      const bool halt = (od(cia402::kControlword) & 0x100) != 0;
      const bool pv_mode = asSigned(od(cia402::kModesOfOperationDisplay), 1) == cia402::kModeProfileVelocity;
      const double target = (halt || !pv_mode) ? 0.0 : static_cast<double>(targetVelocity());
      ramp(target, static_cast<double>(od(cia402::kProfileAcceleration)),
           static_cast<double>(od(cia402::kProfileDeceleration)));
      break;
    }
    case State::kQuickStopActive:
    {
      ramp(0.0, qs_decel, qs_decel);
      const int option = asSigned(od(cia402::kQuickStopOptionCode), 2);
      if (velocity_ == 0.0 && option >= 0 && option <= 4)
        state_ = State::kSwitchOnDisabled;  // transition 12 after the stop
      break;
    }
    case State::kFaultReactionActive:
      ramp(0.0, qs_decel, qs_decel);
      if (velocity_ == 0.0)
        state_ = State::kFault;  // transition 14
      break;
    default:
      velocity_ = 0.0;  // power stage off
      break;
  }
  setOd(cia402::kStatusword, 0,
        cia402::statusword(state_) |
            (state_ == State::kOperationEnabled && std::fabs(velocity_ - targetVelocity()) < 1.0
                 ? cia402::kSwTargetReached
                 : 0));

  // encoder: the simulator's wheel when fresh, else our own integration
  const double cpr = countsPerRadian(p_);
  if (ext_valid_ && now - ext_time_ <= p_.wheel_state_timeout)
  {
    const double counts = p_.polarity * ext_position_ * cpr;
    if (!ext_offset_set_)
    {
      ext_offset_ = counts - position_;  // continue from the current count (0 after boot)
      ext_offset_set_ = true;
    }
    position_ = counts - ext_offset_;
    setOd(cia402::kVelocityActual, 0,
          static_cast<uint32_t>(static_cast<int32_t>(std::lround(p_.polarity * ext_velocity_ * cpr))));
  }
  else
  {
    ext_offset_set_ = false;
    position_ += velocity_ * dt;
    setOd(cia402::kVelocityActual, 0, static_cast<uint32_t>(static_cast<int32_t>(std::lround(velocity_))));
  }
  const double wrapped = std::remainder(std::round(position_), 4294967296.0);
  setOd(cia402::kPositionActual, 0, static_cast<uint32_t>(static_cast<int64_t>(wrapped)));

  // heartbeat producer
  const double hb = od(0x1017) / 1000.0;
  if (hb > 0.0 && now >= next_heartbeat_)
  {
    if (now >= hb_mute_until_)  // heartbeat_loss fault: muted, everything else goes on
      tx.push_back(canopen::makeHeartbeat(node_, nmt_));
    next_heartbeat_ = std::max(next_heartbeat_ + hb, now - hb + 1e-9);
    if (next_heartbeat_ <= now)
      next_heartbeat_ = now + hb;
  }
  // event-timer TPDOs (transmission types 254/255)
  if (nmt_ == NmtState::kOperational)
    for (uint16_t comm : { uint16_t(0x1800), uint16_t(0x1801) })
    {
      const uint32_t type = od(comm, 2);
      const double period = od(comm, 5) / 1000.0;
      if (type < 254 || period <= 0.0)
        continue;
      double& next = next_event_[comm];
      if (now >= next)
      {
        sendTpdo(comm, tx);
        next = now + period;
      }
    }
}

}  // namespace base_driver
}  // namespace trolley
