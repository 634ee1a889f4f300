#include "trolley_base_driver/base_driver.h"

#include <cmath>
#include <string>

namespace trolley
{
namespace base_driver
{

using canopen::SdoRequest;
using cia402::State;

DriveChannel::DriveChannel(const DriveParams& p, const BaseDriverParams& bp)
  : p_(p)
  , bp_(bp)
  , sdo_(static_cast<uint8_t>(p.node_id), bp.sdo_timeout, bp.sdo_retries)
  , hb_(static_cast<uint8_t>(p.node_id), bp.heartbeat_timeout)
  , power(PowerSupervisor::Timing{ bp.fault_reset_backoff, bp.fault_reset_backoff_max, bp.state_transition_timeout })
{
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

  // First of all, before the drive hears this master's heartbeat configuration: a master that
  // restarts (its process or computer died) finds the drive as the last one left it -- its target
  // velocity and an "enable operation" controlword. Zero the target and command quick stop (valid in
  // every state: Operation enabled ramps down, the others go to Switch on disabled), so nothing the
  // dead master left can move the wheels; the power supervisor enables the drive again later.
  w(cia402::kTargetVelocity, 0, 4, 0, "target velocity = 0 (not the last master's)");
  w(cia402::kControlword, 0, 2, 0x0002, "controlword = quick stop");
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
  w(cia402::kModesOfOperation, 0, 1, static_cast<uint8_t>(cia402::kModeProfileVelocity),
    "mode of operation = profile velocity");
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
  power.restart();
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

bool DriveChannel::heartbeatLost(double now) const
{
  return phase_ != Phase::kOffline && hb_.lost(now);
}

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

}  // namespace base_driver
}  // namespace trolley
