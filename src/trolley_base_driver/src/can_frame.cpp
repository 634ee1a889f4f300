#include "trolley_base_driver/can_frame.h"

#include <cctype>
#include <cstdio>

namespace trolley
{
namespace can
{

Frame::Frame(uint32_t cob_id, std::initializer_list<uint8_t> bytes) : id(cob_id)
{
  for (uint8_t b : bytes)
  {
    if (dlc >= 8)
      break;
    data[dlc++] = b;
  }
}

bool Frame::valid() const
{
  if (dlc > 8)
    return false;
  if (error)
    return id <= kMaxExtendedId;
  return extended ? id <= kMaxExtendedId : id <= kMaxStandardId;
}

bool Frame::operator==(const Frame& o) const
{
  if (id != o.id || extended != o.extended || rtr != o.rtr || error != o.error || dlc != o.dlc)
    return false;
  if (rtr)
    return true;
  for (std::size_t i = 0; i < dlc && i < 8; ++i)
    if (data[i] != o.data[i])
      return false;
  return true;
}

std::string toCandump(const Frame& f)
{
  char buf[40];
  if (f.error)
    std::snprintf(buf, sizeof(buf), "%08X#", static_cast<unsigned>(f.id | 0x20000000u));
  else if (f.extended)
    std::snprintf(buf, sizeof(buf), "%08X#", static_cast<unsigned>(f.id));
  else
    std::snprintf(buf, sizeof(buf), "%03X#", static_cast<unsigned>(f.id));
  std::string s(buf);
  if (f.rtr)
    return f.dlc ? s + "R" + std::to_string(f.dlc) : s + "R";  // can-utils: "123#R" or "123#R3"
  for (std::size_t i = 0; i < f.dlc && i < 8; ++i)
  {
    std::snprintf(buf, sizeof(buf), "%02X", f.data[i]);
    s += buf;
  }
  return s;
}

namespace
{
int hexValue(char c)
{
  if (c >= '0' && c <= '9')
    return c - '0';
  if (c >= 'a' && c <= 'f')
    return c - 'a' + 10;
  if (c >= 'A' && c <= 'F')
    return c - 'A' + 10;
  return -1;
}

bool fail(std::string* error, const std::string& msg)
{
  if (error)
    *error = msg;
  return false;
}
}  // namespace

bool parseCandump(const std::string& text, Frame& out, std::string* error)
{
  const std::size_t hash = text.find('#');
  if (hash == std::string::npos)
    return fail(error, "candump frame '" + text + "' has no '#'");
  if (hash != 3 && hash != 8)
    return fail(error, "candump frame '" + text + "': identifier must have 3 or 8 hex digits");
  Frame f;
  uint32_t id = 0;
  for (std::size_t i = 0; i < hash; ++i)
  {
    const int v = hexValue(text[i]);
    if (v < 0)
      return fail(error, "candump frame '" + text + "': bad hex digit in identifier");
    id = (id << 4) | static_cast<uint32_t>(v);
  }
  if (hash == 8)
  {
    f.extended = true;
    if (id & 0x20000000u)
    {
      f.error = true;
      f.extended = false;
    }
    id &= kMaxExtendedId;
  }
  else if (id > kMaxStandardId)
    return fail(error, "candump frame '" + text + "': standard identifier exceeds 0x7FF");
  f.id = id;
  const std::string payload = text.substr(hash + 1);
  if (!payload.empty() && (payload[0] == 'R' || payload[0] == 'r'))
  {
    f.rtr = true;
    if (payload.size() == 2 && payload[1] >= '0' && payload[1] <= '8')
      f.dlc = static_cast<uint8_t>(payload[1] - '0');
    else if (payload.size() != 1)
      return fail(error, "candump frame '" + text + "': remote frame length must be one digit 0..8");
    out = f;
    return true;
  }
  if (payload.size() % 2 != 0 || payload.size() > 16)
    return fail(error, "candump frame '" + text + "': payload must be 0..8 bytes as hex pairs");
  for (std::size_t i = 0; i < payload.size(); i += 2)
  {
    const int hi = hexValue(payload[i]), lo = hexValue(payload[i + 1]);
    if (hi < 0 || lo < 0)
      return fail(error, "candump frame '" + text + "': bad hex digit in payload");
    f.data[f.dlc++] = static_cast<uint8_t>((hi << 4) | lo);
  }
  out = f;
  return true;
}

void encodeGatewayFrame(const Frame& f, uint8_t* out13)
{
  out13[0] = static_cast<uint8_t>((f.extended ? 0x80 : 0x00) | (f.rtr ? 0x40 : 0x00) | (f.dlc & 0x0F));
  out13[1] = static_cast<uint8_t>((f.id >> 24) & 0xFF);
  out13[2] = static_cast<uint8_t>((f.id >> 16) & 0xFF);
  out13[3] = static_cast<uint8_t>((f.id >> 8) & 0xFF);
  out13[4] = static_cast<uint8_t>(f.id & 0xFF);
  for (std::size_t i = 0; i < 8; ++i)
    out13[5 + i] = (i < f.dlc && !f.rtr) ? f.data[i] : 0;
}

bool decodeGatewayFrame(const uint8_t* in, std::size_t size, Frame& out, std::string* error)
{
  if (in == nullptr || size != kGatewayFrameSize)
    return fail(error, "gateway frame must be exactly 13 bytes, got " + std::to_string(size));
  const uint8_t info = in[0];
  if (info & 0x30)
    return fail(error, "gateway frame info byte has reserved bits 4..5 set");
  Frame f;
  f.extended = (info & 0x80) != 0;
  f.rtr = (info & 0x40) != 0;
  f.dlc = info & 0x0F;
  if (f.dlc > 8)
    return fail(error, "gateway frame DLC " + std::to_string(f.dlc) + " exceeds 8");
  f.id = (static_cast<uint32_t>(in[1]) << 24) | (static_cast<uint32_t>(in[2]) << 16) |
         (static_cast<uint32_t>(in[3]) << 8) | static_cast<uint32_t>(in[4]);
  if (!f.valid())
    return fail(error, "gateway frame identifier out of range for its format");
  if (!f.rtr)
    for (std::size_t i = 0; i < f.dlc; ++i)
      f.data[i] = in[5 + i];
  out = f;
  return true;
}

bool decodeGatewayDatagram(const uint8_t* in, std::size_t size, std::vector<Frame>& out, std::string* error)
{
  if (size == 0 || size % kGatewayFrameSize != 0)
    return fail(error, "gateway datagram length " + std::to_string(size) + " is not a multiple of 13");
  for (std::size_t off = 0; off < size; off += kGatewayFrameSize)
  {
    Frame f;
    if (!decodeGatewayFrame(in + off, kGatewayFrameSize, f, error))
      return false;
    out.push_back(f);
  }
  return true;
}

}  // namespace can
}  // namespace trolley
