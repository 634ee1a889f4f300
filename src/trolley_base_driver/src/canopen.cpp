#include "trolley_base_driver/canopen.h"

#include <cstdio>

namespace trolley
{
namespace canopen
{

const char* toString(NmtState s)
{
  switch (s)
  {
    case NmtState::kBootUp:
      return "boot-up";
    case NmtState::kStopped:
      return "stopped";
    case NmtState::kOperational:
      return "operational";
    case NmtState::kPreOperational:
      return "pre-operational";
    case NmtState::kUnknown:
      break;
  }
  return "unknown";
}

const char* toString(NmtCommand c)
{
  switch (c)
  {
    case NmtCommand::kStart:
      return "start";
    case NmtCommand::kStop:
      return "stop";
    case NmtCommand::kPreOperational:
      return "enter pre-operational";
    case NmtCommand::kResetNode:
      return "reset node";
    case NmtCommand::kResetCommunication:
      return "reset communication";
  }
  return "?";
}

can::Frame makeNmt(NmtCommand cmd, uint8_t node)
{
  return can::Frame(kCobNmt, { static_cast<uint8_t>(cmd), node });
}

can::Frame makeSync()
{
  return can::Frame(kCobSync, {});
}

can::Frame makeHeartbeat(uint8_t node, NmtState state)
{
  return can::Frame(kCobHeartbeat + node, { static_cast<uint8_t>(state) });
}

namespace
{
std::string hex32(uint32_t v)
{
  char buf[16];
  std::snprintf(buf, sizeof(buf), "0x%08X", static_cast<unsigned>(v));
  return buf;
}
std::string hex16(uint32_t v)
{
  char buf[16];
  std::snprintf(buf, sizeof(buf), "0x%04X", static_cast<unsigned>(v & 0xFFFF));
  return buf;
}
}  // namespace

std::string describeSdoAbort(uint32_t code)
{
  const char* text = "unknown abort code";
  switch (code)
  {
    case kAbortToggle:
      text = "toggle bit not alternated";
      break;
    case kAbortTimeout:
      text = "SDO protocol timed out";
      break;
    case kAbortCommand:
      text = "command specifier not valid or unknown";
      break;
    case kAbortUnsupportedAccess:
      text = "unsupported access to an object";
      break;
    case kAbortWriteOnly:
      text = "attempt to read a write-only object";
      break;
    case kAbortReadOnly:
      text = "attempt to write a read-only object";
      break;
    case kAbortNoObject:
      text = "object does not exist in the object dictionary";
      break;
    case kAbortNotMappable:
      text = "object cannot be mapped to the PDO";
      break;
    case kAbortPdoLength:
      text = "number and length of mapped objects exceed PDO length";
      break;
    case kAbortHardware:
      text = "access failed due to a hardware error";
      break;
    case kAbortTypeLength:
      text = "data type does not match, length of service parameter does not match";
      break;
    case kAbortNoSubindex:
      text = "sub-index does not exist";
      break;
    case kAbortValueRange:
      text = "invalid value for parameter (value range exceeded)";
      break;
    case kAbortGeneral:
      text = "general error";
      break;
    case kAbortDeviceState:
      text = "data cannot be transferred because of the present device state";
      break;
    default:
      break;
  }
  return hex32(code) + " " + text;
}

can::Frame encodeSdoRequest(uint8_t node, const SdoRequest& r)
{
  can::Frame f(kCobSdoRx + node, { 0, 0, 0, 0, 0, 0, 0, 0 });
  if (r.write)
  {
    const uint8_t n = static_cast<uint8_t>(4 - (r.size >= 1 && r.size <= 4 ? r.size : 4));
    f.data[0] = static_cast<uint8_t>(0x23 | (n << 2));
    can::putU32(&f.data[4], r.value);
    for (int i = 4 - n; i < 4; ++i)
      f.data[4 + i] = 0;
  }
  else
  {
    f.data[0] = 0x40;
  }
  can::putU16(&f.data[1], r.index);
  f.data[3] = r.subindex;
  return f;
}

SdoMessage decodeSdo(const can::Frame& f, bool from_server)
{
  SdoMessage m;
  if (f.rtr || f.error || f.dlc != 8)
    return m;
  const uint8_t cs = f.data[0] >> 5;
  m.index = can::getU16(&f.data[1]);
  m.subindex = f.data[3];
  if (cs == 4)
  {
    m.kind = SdoMessage::Kind::kAbort;
    m.value = can::getU32(&f.data[4]);
    return m;
  }
  const bool expedited = (f.data[0] & 0x02) != 0;
  const bool size_indicated = (f.data[0] & 0x01) != 0;
  const uint8_t n = (f.data[0] >> 2) & 0x03;
  auto value = [&]() {
    m.size = size_indicated ? static_cast<uint8_t>(4 - n) : 4;
    uint32_t v = can::getU32(&f.data[4]);
    if (m.size < 4)
      v &= (1u << (8 * m.size)) - 1u;
    m.value = v;
  };
  if (from_server)
  {
    if (cs == 3)
      m.kind = SdoMessage::Kind::kDownloadResponse;
    else if (cs == 2 && expedited)
    {
      m.kind = SdoMessage::Kind::kUploadResponse;
      value();
    }
  }
  else
  {
    if (cs == 1 && expedited)
    {
      m.kind = SdoMessage::Kind::kDownloadRequest;
      value();
    }
    else if (cs == 2)
      m.kind = SdoMessage::Kind::kUploadRequest;
  }
  return m;
}

can::Frame encodeSdoDownloadResponse(uint8_t node, uint16_t index, uint8_t sub)
{
  can::Frame f(kCobSdoTx + node, { 0x60, 0, 0, sub, 0, 0, 0, 0 });
  can::putU16(&f.data[1], index);
  return f;
}

can::Frame encodeSdoUploadResponse(uint8_t node, uint16_t index, uint8_t sub, uint8_t size, uint32_t value)
{
  const uint8_t n = static_cast<uint8_t>(4 - (size >= 1 && size <= 4 ? size : 4));
  can::Frame f(kCobSdoTx + node, { static_cast<uint8_t>(0x43 | (n << 2)), 0, 0, sub, 0, 0, 0, 0 });
  can::putU16(&f.data[1], index);
  can::putU32(&f.data[4], value);
  for (int i = 4 - n; i < 4; ++i)
    f.data[4 + i] = 0;
  return f;
}

can::Frame encodeSdoAbort(uint8_t node, uint16_t index, uint8_t sub, uint32_t code, bool from_server)
{
  can::Frame f((from_server ? kCobSdoTx : kCobSdoRx) + node, { 0x80, 0, 0, sub, 0, 0, 0, 0 });
  can::putU16(&f.data[1], index);
  can::putU32(&f.data[4], code);
  return f;
}

// ---------------------------------------------------------------------------------------------
void SdoClient::start(const std::vector<SdoRequest>& requests)
{
  reset();
  queue_.assign(requests.begin(), requests.end());
}

void SdoClient::reset()
{
  queue_.clear();
  outstanding_ = false;
  failed_ = false;
  attempts_ = 0;
  error_.clear();
}

SdoClient::Status SdoClient::status() const
{
  if (failed_)
    return Status::kFailed;
  return queue_.empty() ? Status::kIdle : Status::kBusy;
}

void SdoClient::update(double now, std::vector<can::Frame>& tx)
{
  if (failed_ || queue_.empty())
    return;
  const SdoRequest& r = queue_.front();
  if (outstanding_ && now - sent_at_ < timeout_)
    return;
  if (outstanding_)
  {
    // timed out
    if (attempts_ > retries_)
    {
      failed_ = true;
      outstanding_ = false;
      char buf[96];
      std::snprintf(buf, sizeof(buf), "SDO %s 0x%04X:%02X (%s) to node %u timed out after %d attempts",
                    r.write ? "write" : "read", r.index, r.subindex, r.label.c_str(), node_, attempts_);
      error_ = buf;
      // tell the server to drop the transfer
      tx.push_back(encodeSdoAbort(node_, r.index, r.subindex, kAbortTimeout, false));
      return;
    }
  }
  else
  {
    attempts_ = 0;
  }
  tx.push_back(encodeSdoRequest(node_, r));
  outstanding_ = true;
  sent_at_ = now;
  ++attempts_;
}

bool SdoClient::handle(const can::Frame& f)
{
  if (f.error || f.extended || f.id != kCobSdoTx + node_)
    return false;
  if (!outstanding_ || queue_.empty())
    return true;  // stray response: ours, but nothing to match
  const SdoRequest r = queue_.front();
  const SdoMessage m = decodeSdo(f, true);
  if (m.kind == SdoMessage::Kind::kUnsupported || m.index != r.index || m.subindex != r.subindex)
    return true;  // not the answer to the outstanding request
  if (m.kind == SdoMessage::Kind::kAbort)
  {
    failed_ = true;
    outstanding_ = false;
    char buf[64];
    std::snprintf(buf, sizeof(buf), "SDO %s 0x%04X:%02X (", r.write ? "write" : "read", r.index, r.subindex);
    error_ = std::string(buf) + r.label + ") to node " + std::to_string(node_) +
             " aborted: " + describeSdoAbort(m.value);
    return true;
  }
  const bool ok = r.write ? m.kind == SdoMessage::Kind::kDownloadResponse : m.kind == SdoMessage::Kind::kUploadResponse;
  if (!ok)
    return true;
  if (!r.write)
  {
    last_upload_ = m.value;
    if ((m.value & r.expect_mask) != (r.expected & r.expect_mask))
    {
      failed_ = true;
      outstanding_ = false;
      char buf[160];
      std::snprintf(buf, sizeof(buf),
                    "SDO read 0x%04X:%02X (%s) from node %u returned 0x%08X, expected 0x%08X (mask 0x%08X)", r.index,
                    r.subindex, r.label.c_str(), node_, static_cast<unsigned>(m.value),
                    static_cast<unsigned>(r.expected), static_cast<unsigned>(r.expect_mask));
      error_ = buf;
      return true;
    }
  }
  outstanding_ = false;
  queue_.pop_front();
  return true;
}

// ---------------------------------------------------------------------------------------------
std::string describeEmcyCode(uint16_t code)
{
  struct Entry
  {
    uint16_t code;
    uint16_t mask;
    const char* text;
  };
  // Most specific first; masks select a code family (CiA 301 table 21, CiA 402 drive codes).
  static const Entry kTable[] = {
    { 0x0000, 0xFFFF, "error reset / no error" },
    { 0x2310, 0xFFFF, "continuous over-current (motor side)" },
    { 0x2320, 0xFFFF, "short circuit (motor side)" },
    { 0x3210, 0xFFFF, "DC link over-voltage" },
    { 0x3220, 0xFFFF, "DC link under-voltage" },
    { 0x4210, 0xFFFF, "excess temperature (device)" },
    { 0x4310, 0xFFFF, "excess temperature (drive)" },
    { 0x5530, 0xFFFF, "EEPROM / data storage error" },
    { 0x7121, 0xFFFF, "motor blocked" },
    { 0x7305, 0xFFFF, "incremental sensor 1 (encoder) fault" },
    { 0x8110, 0xFFFF, "CAN overrun (objects lost)" },
    { 0x8120, 0xFFFF, "CAN in error passive mode" },
    { 0x8130, 0xFFFF, "life guard or heartbeat error" },
    { 0x8140, 0xFFFF, "recovered from bus off" },
    { 0x8210, 0xFFFF, "PDO not processed due to length error" },
    { 0x8250, 0xFFFF, "RPDO timeout (deadline 0x1400:5 missed)" },
    { 0x8611, 0xFFFF, "following error (velocity/position deviation)" },
    { 0x1000, 0xFF00, "generic error" },
    { 0x2000, 0xF000, "current error" },
    { 0x3000, 0xF000, "voltage error" },
    { 0x4000, 0xF000, "temperature error" },
    { 0x5000, 0xF000, "device hardware error" },
    { 0x6000, 0xF000, "device software error" },
    { 0x7000, 0xF000, "additional modules error" },
    { 0x8000, 0xF000, "monitoring / communication error" },
    { 0x9000, 0xFF00, "external error" },
    { 0xF000, 0xFF00, "additional functions error" },
    { 0xFF00, 0xFF00, "device specific error" },
  };
  const char* text = "unknown error code";
  for (const auto& e : kTable)
    if ((code & e.mask) == e.code)
    {
      text = e.text;
      break;
    }
  return hex16(code) + " " + text;
}

std::string Emcy::describe() const
{
  char buf[24];
  std::snprintf(buf, sizeof(buf), "; register 0x%02X", register_);
  return describeEmcyCode(code) + buf;
}

bool decodeEmcy(const can::Frame& f, uint8_t& node, Emcy& out)
{
  if (f.error || f.extended || f.rtr || f.id <= kCobEmcy || f.id > kCobEmcy + 127 || f.dlc != 8)
    return false;
  node = static_cast<uint8_t>(f.id - kCobEmcy);
  out.code = can::getU16(&f.data[0]);
  out.register_ = f.data[2];
  for (int i = 0; i < 5; ++i)
    out.manufacturer[i] = f.data[3 + i];
  return true;
}

can::Frame encodeEmcy(uint8_t node, const Emcy& e)
{
  can::Frame f(kCobEmcy + node, { 0, 0, e.register_, 0, 0, 0, 0, 0 });
  can::putU16(&f.data[0], e.code);
  for (int i = 0; i < 5; ++i)
    f.data[3 + i] = e.manufacturer[i];
  return f;
}

// ---------------------------------------------------------------------------------------------
bool HeartbeatConsumer::handle(const can::Frame& f, double now)
{
  if (f.error || f.extended || f.rtr || f.id != kCobHeartbeat + node_ || f.dlc < 1)
    return false;
  const uint8_t s = f.data[0] & 0x7F;
  switch (s)
  {
    case 0x00:
      state_ = NmtState::kBootUp;
      bootup_ = true;
      break;
    case 0x04:
      state_ = NmtState::kStopped;
      break;
    case 0x05:
      state_ = NmtState::kOperational;
      break;
    case 0x7F:
      state_ = NmtState::kPreOperational;
      break;
    default:
      return true;  // ours but malformed: do not refresh
  }
  heard_ = true;
  last_ = now;
  return true;
}

}  // namespace canopen
}  // namespace trolley
