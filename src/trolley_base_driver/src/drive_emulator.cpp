#include "trolley_base_driver/drive_emulator.h"

#include <algorithm>
#include <cmath>

namespace trolley
{
namespace base_driver
{

using canopen::NmtState;
using cia402::Command;
using cia402::State;

namespace
{
constexpr uint32_t kPdoInvalid = 0x80000000u;

double countsPerRadian(const EmulatedDriveParams& p) { return p.counts_per_rev * p.gear_ratio / (2.0 * M_PI); }

uint8_t sizeOfBits(uint32_t mapping) { return static_cast<uint8_t>((mapping & 0xFF) / 8); }

int32_t asSigned(uint32_t v, uint8_t size)
{
  if (size == 1)
    return static_cast<int8_t>(v & 0xFF);
  if (size == 2)
    return static_cast<int16_t>(v & 0xFFFF);
  return static_cast<int32_t>(v);
}
}  // namespace

EmulatedDrive::EmulatedDrive(const EmulatedDriveParams& p) : p_(p), node_(static_cast<uint8_t>(p.node_id))
{
  defaults(false);
}

void EmulatedDrive::defaults(bool communication_only)
{
  auto add = [this](uint16_t index, uint8_t sub, uint8_t size, uint32_t value, bool writable, bool mappable) {
    od_[key(index, sub)] = Entry{ value, size, writable, mappable };
  };
  // communication profile area (reset by NMT reset communication)
  add(0x1000, 0, 4, 0x00020192u, false, false);  // device type: CiA 402, servo drive
  add(0x1001, 0, 1, 0, false, false);            // error register
  add(0x1016, 0, 1, 1, false, false);            // consumer heartbeat time: one entry
  add(0x1016, 1, 4, 0, true, false);             // (node id << 16) | time [ms]; 0 = off
  add(0x1017, 0, 2, 0, true, false);             // heartbeat producer time [ms]
  add(0x1400, 0, 1, 5, false, false);
  add(0x1400, 1, 4, 0x200u + node_, true, false);
  add(0x1400, 2, 1, 255, true, false);
  add(0x1400, 5, 2, 0, true, false);             // RPDO deadline (event timer) [ms]; 0 = off
  add(0x1600, 0, 1, 2, true, false);
  add(0x1600, 1, 4, 0x60400010u, true, false);
  add(0x1600, 2, 4, 0x60FF0020u, true, false);
  add(0x1600, 3, 4, 0, true, false);
  add(0x1600, 4, 4, 0, true, false);
  const uint16_t tpdo_comm[] = { 0x1800, 0x1801 };
  const uint32_t tpdo_cob[] = { 0x180u + node_, 0x280u + node_ };
  for (int i = 0; i < 2; ++i)
  {
    add(tpdo_comm[i], 0, 1, 5, false, false);
    add(tpdo_comm[i], 1, 4, 0x40000000u | tpdo_cob[i], true, false);
    add(tpdo_comm[i], 2, 1, 255, true, false);
    add(tpdo_comm[i], 3, 2, 0, true, false);
    add(tpdo_comm[i], 5, 2, 0, true, false);
    const uint16_t map = static_cast<uint16_t>(tpdo_comm[i] + 0x200);
    add(map, 0, 1, i == 0 ? 2 : 1, true, false);
    add(map, 1, 4, i == 0 ? 0x60410010u : 0x60640020u, true, false);
    add(map, 2, 4, i == 0 ? 0x606C0020u : 0, true, false);
    add(map, 3, 4, 0, true, false);
    add(map, 4, 4, 0, true, false);
  }
  if (communication_only)
    return;
  // device profile area
  add(cia402::kErrorCode, 0, 2, 0, false, false);
  add(cia402::kAbortConnectionOptionCode, 0, 2, static_cast<uint16_t>(cia402::kAbortQuickStop), true, false);
  add(cia402::kControlword, 0, 2, 0, true, true);
  add(cia402::kStatusword, 0, 2, 0, false, true);
  add(cia402::kQuickStopOptionCode, 0, 2, 2, true, false);
  add(cia402::kModesOfOperation, 0, 1, 0, true, true);
  add(cia402::kModesOfOperationDisplay, 0, 1, 0, false, true);
  add(cia402::kPositionActual, 0, 4, 0, false, true);
  add(cia402::kVelocityActual, 0, 4, 0, false, true);
  add(cia402::kProfileAcceleration, 0, 4, 10000, true, false);
  add(cia402::kProfileDeceleration, 0, 4, 10000, true, false);
  add(cia402::kQuickStopDeceleration, 0, 4, 20000, true, false);
  add(cia402::kTargetVelocity, 0, 4, 0, true, true);
}

uint32_t EmulatedDrive::od(uint16_t index, uint8_t sub) const
{
  auto it = od_.find(key(index, sub));
  return it == od_.end() ? 0u : it->second.value;
}

void EmulatedDrive::setOd(uint16_t index, uint8_t sub, uint32_t v)
{
  auto it = od_.find(key(index, sub));
  if (it != od_.end())
    it->second.value = v;
}

bool EmulatedDrive::read(uint16_t index, uint8_t sub, uint32_t& value) const
{
  auto it = od_.find(key(index, sub));
  if (it == od_.end())
    return false;
  value = it->second.value;
  return true;
}

int32_t EmulatedDrive::targetVelocity() const { return static_cast<int32_t>(od(cia402::kTargetVelocity)); }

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
    handleSdo(f, tx);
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

uint32_t EmulatedDrive::sdoWriteCheck(uint16_t index, uint8_t sub, uint8_t size, uint32_t value) const
{
  auto it = od_.find(key(index, sub));
  if (it == od_.end())
  {
    const bool index_exists = od_.lower_bound(key(index, 0)) != od_.end() &&
                              (od_.lower_bound(key(index, 0))->first >> 8) == index;
    return index_exists ? canopen::kAbortNoSubindex : canopen::kAbortNoObject;
  }
  const Entry& e = it->second;
  if (!e.writable)
    return canopen::kAbortReadOnly;
  if (size != 0 && size != e.size)
    return canopen::kAbortTypeLength;
  const bool rpdo_map = index == 0x1600;
  const bool tpdo_map = index == 0x1A00 || index == 0x1A01;
  if (rpdo_map || tpdo_map)
  {
    const uint16_t comm = static_cast<uint16_t>(index - 0x200);
    if (!(od(comm, 1) & kPdoInvalid))
      return canopen::kAbortDeviceState;  // mapping only while the PDO is disabled
    if (sub == 0)
    {
      if (value > 4)
        return canopen::kAbortValueRange;
      unsigned bits = 0;
      for (uint8_t s = 1; s <= value; ++s)
        bits += od(index, s) & 0xFF;
      if (bits > 64)
        return canopen::kAbortPdoLength;
    }
    else
    {
      if (od(index, 0) != 0)
        return canopen::kAbortDeviceState;  // CiA 301: clear sub 0 before changing entries
      if (value != 0)
      {
        auto m = od_.find(key(static_cast<uint16_t>(value >> 16), static_cast<uint8_t>((value >> 8) & 0xFF)));
        if (m == od_.end())
          return canopen::kAbortNoObject;
        if (!m->second.mappable || sizeOfBits(value) != m->second.size || (value & 0x7) != 0)
          return canopen::kAbortNotMappable;
      }
    }
  }
  if (index == cia402::kModesOfOperation && asSigned(value, 1) != cia402::kModeProfileVelocity &&
      asSigned(value, 1) != 0)
    return canopen::kAbortValueRange;  // this drive supports profile velocity only
  if (index == cia402::kQuickStopOptionCode && (asSigned(value, 2) < 0 || asSigned(value, 2) > 8))
    return canopen::kAbortValueRange;
  if (index == cia402::kAbortConnectionOptionCode && (asSigned(value, 2) < 0 || asSigned(value, 2) > 3))
    return canopen::kAbortValueRange;  // manufacturer-specific (negative) actions not supported
  if (index == 0x1016 && sub == 1 && ((value >> 24) != 0 || ((value >> 16) & 0xFF) > 127))
    return canopen::kAbortValueRange;  // reserved bits set or node id beyond 127
  return 0;
}

void EmulatedDrive::handleSdo(const can::Frame& f, std::vector<can::Frame>& tx)
{
  const canopen::SdoMessage m = canopen::decodeSdo(f, false);
  switch (m.kind)
  {
    case canopen::SdoMessage::Kind::kDownloadRequest:
    {
      const uint32_t abort = sdoWriteCheck(m.index, m.subindex, m.size, m.value);
      if (abort)
      {
        tx.push_back(canopen::encodeSdoAbort(node_, m.index, m.subindex, abort, true));
        return;
      }
      setOd(m.index, m.subindex, m.value);
      if (m.index == cia402::kModesOfOperation)
        setOd(cia402::kModesOfOperationDisplay, 0, m.value);
      if (m.index == 0x1016)
      {
        master_hb_armed_ = false;  // new consumer entry: armed by the next heartbeat
        comm_errors_ = static_cast<uint8_t>(comm_errors_ & ~kCommHeartbeat);
      }
      if (m.index == 0x1400 && m.subindex == 5)
      {
        rpdo_deadline_armed_ = false;  // armed by the next RPDO
        comm_errors_ = static_cast<uint8_t>(comm_errors_ & ~kCommRpdo);
      }
      if ((m.index == 0x1016 || m.index == 0x1400) && comm_errors_ == 0)
        setOd(0x1001, 0, od(0x1001) & ~0x10u);  // reconfigured by a (new) master: no communication error left
      tx.push_back(canopen::encodeSdoDownloadResponse(node_, m.index, m.subindex));
      return;
    }
    case canopen::SdoMessage::Kind::kUploadRequest:
    {
      auto it = od_.find(key(m.index, m.subindex));
      if (it == od_.end())
      {
        tx.push_back(canopen::encodeSdoAbort(node_, m.index, m.subindex, canopen::kAbortNoObject, true));
        return;
      }
      tx.push_back(canopen::encodeSdoUploadResponse(node_, m.index, m.subindex, it->second.size, it->second.value));
      return;
    }
    case canopen::SdoMessage::Kind::kAbort:
      return;  // client gave up: nothing outstanding on an expedited server
    default:
      tx.push_back(canopen::encodeSdoAbort(node_, m.index, m.subindex, canopen::kAbortCommand, true));
      return;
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
      return;  // powered off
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
  setOd(cia402::kStatusword, 0, cia402::statusword(state_) |
                                    (state_ == State::kOperationEnabled &&
                                             std::fabs(velocity_ - targetVelocity()) < 1.0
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
    setOd(cia402::kVelocityActual, 0, static_cast<uint32_t>(static_cast<int32_t>(std::lround(p_.polarity * ext_velocity_ * cpr))));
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

// =============================================================================================
DriveEmulator::DriveEmulator(const EmulatedDriveParams& left, const EmulatedDriveParams& right,
                             std::shared_ptr<can::Transport> transport, double drop_probability, unsigned seed)
  : transport_(std::move(transport)), drop_probability_(std::clamp(drop_probability, 0.0, 1.0)), rng_(seed)
{
  drives_.push_back(std::make_unique<EmulatedDrive>(left));
  drives_.push_back(std::make_unique<EmulatedDrive>(right));
}

void DriveEmulator::update(double now)
{
  std::vector<can::Frame> tx;
  tx.swap(pending_);
  if (!transport_->isOpen())
  {
    if (now < reopen_at_)
      return;
    std::string err;
    if (!transport_->open(err))
    {
      error_ = err;
      reopen_at_ = now + 0.5;
      return;
    }
  }
  if (!powered_)
  {
    powered_ = true;
    last_ = now;
    for (auto& d : drives_)
      d->powerOn(now, tx);
  }
  for (int n = 0; n < 4096; ++n)
  {
    can::Frame f;
    std::string err;
    const can::RxStatus st = transport_->receive(f, err);
    if (st == can::RxStatus::kEmpty)
      break;
    if (st == can::RxStatus::kError)
    {
      error_ = err;
      transport_->close();
      rx_hold_.clear();
      tx_hold_.clear();
      reopen_at_ = now + 0.5;
      return;
    }
    if (lose(now, false))
    {
      ++dropped_;
      continue;
    }
    hold(rx_hold_, f, now);
  }
  while (!rx_hold_.empty() && rx_hold_.front().release <= now)
  {
    const can::Frame f = rx_hold_.front().frame;
    rx_hold_.pop_front();
    for (auto& d : drives_)
      d->handle(f, now, tx);
  }
  const double dt = now - last_;
  last_ = now;
  for (auto& d : drives_)
    d->step(now, dt, tx);
  for (const auto& f : tx)
  {
    if (lose(now, true))
    {
      ++dropped_;
      continue;
    }
    hold(tx_hold_, f, now);
  }
  while (!tx_hold_.empty() && tx_hold_.front().release <= now)
  {
    std::string err;
    if (!transport_->send(tx_hold_.front().frame, err))
    {
      error_ = err;
      transport_->close();
      rx_hold_.clear();
      tx_hold_.clear();
      reopen_at_ = now + 0.5;
      return;
    }
    tx_hold_.pop_front();
  }
}

bool DriveEmulator::lose(double now, bool transmitted)
{
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (now < loss_until_ && u(rng_) < loss_fraction_)
    return true;
  return transmitted && drop_probability_ > 0.0 && u(rng_) < drop_probability_;
}

void DriveEmulator::hold(std::deque<Timed>& q, const can::Frame& f, double now)
{
  const double extra = now < delay_until_ ? delay_ : 0.0;
  double release = now + extra;
  if (!q.empty())
    release = std::max(release, q.back().release);  // a gateway does not reorder
  if (release > now)
    ++delayed_;
  q.push_back(Timed{ release, f });
}

void DriveEmulator::inject(const FaultRequest& r, double now)
{
  std::vector<EmulatedDrive*> targets;
  if (r.drive < 0)
    targets = { drives_[0].get(), drives_[1].get() };
  else
    targets = { drives_[static_cast<std::size_t>(std::min(r.drive, 1))].get() };
  switch (r.kind)
  {
    case FaultRequest::Kind::kCanLoss:
      loss_fraction_ = std::clamp(r.fraction, 0.0, 1.0);
      loss_until_ = now + r.duration;
      break;
    case FaultRequest::Kind::kLatency:
      delay_ = std::max(0.0, r.delay);
      delay_until_ = now + r.duration;
      break;
    case FaultRequest::Kind::kEmcy:
      for (EmulatedDrive* d : targets)
      {
        if (d->silent(now))
          continue;  // off or cut off: its EMCY would not reach the bus
        d->injectFault(r.code, now, pending_, r.duration > 0.0);
        if (r.duration > 0.0)
          d->unlatchAt(now + r.duration);
      }
      break;
    case FaultRequest::Kind::kHeartbeatLoss:
      for (EmulatedDrive* d : targets)
        d->muteHeartbeat(now, r.duration);
      break;
    case FaultRequest::Kind::kDropout:
    case FaultRequest::Kind::kPowerLoss:
      for (EmulatedDrive* d : targets)
        d->dropout(now, r.duration, r.kind == FaultRequest::Kind::kPowerLoss);
      break;
  }
}

}  // namespace base_driver
}  // namespace trolley
