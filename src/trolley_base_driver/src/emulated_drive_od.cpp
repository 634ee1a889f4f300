/// @file emulated_drive_od.cpp
/// The emulated drive's object dictionary (defaults, access) and expedited SDO server.

#include "emulated_drive_detail.h"

#include <cstdint>
#include <map>

namespace trolley
{
namespace base_driver
{

using detail::asSigned;
using detail::kPdoInvalid;
using detail::sizeOfBits;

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
  add(0x1400, 5, 2, 0, true, false);  // RPDO deadline (event timer) [ms]; 0 = off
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

int32_t EmulatedDrive::targetVelocity() const
{
  return static_cast<int32_t>(od(cia402::kTargetVelocity));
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
      if (m.index == cia402::kControlword)
        controlword_written_ = true;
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

}  // namespace base_driver
}  // namespace trolley
