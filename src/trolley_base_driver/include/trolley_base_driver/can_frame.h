#ifndef TROLLEY_BASE_DRIVER_CAN_FRAME_H
#define TROLLEY_BASE_DRIVER_CAN_FRAME_H

/// @file can_frame.h
/// Classic CAN 2.0 frame (std only) with two wire formats: candump's compact text ("601#2F606000")
/// used by the scripted-bus tests, and the 13-byte frame of common UDP Ethernet-CAN gateways.

#include <array>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <string>
#include <vector>

namespace trolley
{
namespace can
{

constexpr uint32_t kMaxStandardId = 0x7FF;       ///< 11-bit identifier
constexpr uint32_t kMaxExtendedId = 0x1FFFFFFF;  ///< 29-bit identifier
constexpr std::size_t kGatewayFrameSize = 13;    ///< bytes per gateway frame

/// Classes of a SocketCAN error frame (the bits of its identifier, linux/can/error.h).
enum ErrorClass : uint32_t
{
  kErrTxTimeout = 0x001,
  kErrLostArbitration = 0x002,
  kErrController = 0x004,
  kErrProtocol = 0x008,
  kErrTransceiver = 0x010,
  kErrNoAck = 0x020,
  kErrBusOff = 0x040,
  kErrBusError = 0x080,
  kErrRestarted = 0x100,
};

/// One CAN frame. `error` marks a controller error frame (SocketCAN CAN_ERR_FLAG): its id holds
/// ErrorClass bits and it never goes on the bus.
struct Frame
{
  uint32_t id{ 0 };
  bool extended{ false };
  bool rtr{ false };
  bool error{ false };
  uint8_t dlc{ 0 };  ///< 0..8
  std::array<uint8_t, 8> data{};

  Frame() = default;
  /// Standard data frame with the given payload (at most 8 bytes are used).
  Frame(uint32_t cob_id, std::initializer_list<uint8_t> bytes);

  /// True when id, flags and dlc are consistent (id fits 11/29 bits, dlc <= 8).
  bool valid() const;
  /// True for an error frame that reports bus-off.
  bool isBusOff() const { return error && (id & kErrBusOff) != 0; }
  bool operator==(const Frame& o) const;
  bool operator!=(const Frame& o) const { return !(*this == o); }
};

/// candump compact format: "123#DEADBEEF", "12345678#00" (8 hex digits = extended), "123#R" or
/// "123#R3" (remote frame with DLC 3). Error frames print as "20000040#..." like candump.
std::string toCandump(const Frame& f);

/// Parses the candump compact format. Returns false (and fills `error`) on malformed text.
bool parseCandump(const std::string& text, Frame& out, std::string* error = nullptr);

/// Encodes one frame as the gateway's 13 bytes: byte 0 = (extended << 7) | (rtr << 6) | dlc,
/// bytes 1..4 = identifier big-endian, bytes 5..12 = data (zero padded).
void encodeGatewayFrame(const Frame& f, uint8_t* out13);

/// Decodes one 13-byte gateway frame. Returns false (and fills `error`) when the flags, DLC or
/// identifier are invalid.
bool decodeGatewayFrame(const uint8_t* in, std::size_t size, Frame& out, std::string* error = nullptr);

/// Decodes a UDP datagram holding one or more 13-byte frames (gateways pack several).
/// Valid frames are appended to `out`; returns false when the datagram length is not a multiple
/// of 13 or any frame is invalid (valid frames before it are still appended).
bool decodeGatewayDatagram(const uint8_t* in, std::size_t size, std::vector<Frame>& out, std::string* error = nullptr);

/// Little-endian helpers for CANopen payloads.
inline uint16_t getU16(const uint8_t* p)
{
  return static_cast<uint16_t>(p[0] | (p[1] << 8));
}
inline uint32_t getU32(const uint8_t* p)
{
  return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) | (static_cast<uint32_t>(p[2]) << 16) |
         (static_cast<uint32_t>(p[3]) << 24);
}
inline void putU16(uint8_t* p, uint16_t v)
{
  p[0] = static_cast<uint8_t>(v & 0xFF);
  p[1] = static_cast<uint8_t>(v >> 8);
}
inline void putU32(uint8_t* p, uint32_t v)
{
  for (int i = 0; i < 4; ++i)
    p[i] = static_cast<uint8_t>((v >> (8 * i)) & 0xFF);
}

}  // namespace can
}  // namespace trolley

#endif  // TROLLEY_BASE_DRIVER_CAN_FRAME_H
