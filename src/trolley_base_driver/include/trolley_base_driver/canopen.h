#ifndef TROLLEY_BASE_DRIVER_CANOPEN_H
#define TROLLEY_BASE_DRIVER_CANOPEN_H

/// @file canopen.h
/// CANopen CiA 301 building blocks (std only): COB-IDs of the predefined connection set, NMT,
/// heartbeat, SYNC, expedited SDO (client side and message codec), EMCY decoding.

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "trolley_base_driver/can_frame.h"

namespace trolley
{
namespace canopen
{

// Predefined connection set (CiA 301 7.3.5): function code + node id.
constexpr uint32_t kCobNmt = 0x000;
constexpr uint32_t kCobSync = 0x080;
constexpr uint32_t kCobEmcy = 0x080;
constexpr uint32_t kCobTpdo1 = 0x180;
constexpr uint32_t kCobRpdo1 = 0x200;
constexpr uint32_t kCobTpdo2 = 0x280;
constexpr uint32_t kCobRpdo2 = 0x300;
constexpr uint32_t kCobSdoTx = 0x580;  ///< server -> client (responses)
constexpr uint32_t kCobSdoRx = 0x600;  ///< client -> server (requests)
constexpr uint32_t kCobHeartbeat = 0x700;

/// NMT command specifiers (CiA 301 7.2.8.3.1).
enum class NmtCommand : uint8_t
{
  kStart = 0x01,
  kStop = 0x02,
  kPreOperational = 0x80,
  kResetNode = 0x81,
  kResetCommunication = 0x82,
};

/// NMT states as reported in heartbeats (CiA 301 7.2.8.3.2).
enum class NmtState : uint8_t
{
  kBootUp = 0x00,
  kStopped = 0x04,
  kOperational = 0x05,
  kPreOperational = 0x7F,
  kUnknown = 0xFF,  ///< not heard from yet (never on the bus)
};

const char* toString(NmtState s);
const char* toString(NmtCommand c);

/// NMT frame for `node` (0 = all nodes).
can::Frame makeNmt(NmtCommand cmd, uint8_t node);
/// SYNC frame (no counter).
can::Frame makeSync();
/// Heartbeat frame of `node` in `state`.
can::Frame makeHeartbeat(uint8_t node, NmtState state);

/// True if `node` is a valid CANopen node id (1..127).
inline bool validNodeId(int node)
{
  return node >= 1 && node <= 127;
}

/// SDO abort codes (CiA 301 7.2.4.3.17), the subset drives use.
enum SdoAbort : uint32_t
{
  kAbortToggle = 0x05030000,
  kAbortTimeout = 0x05040000,
  kAbortCommand = 0x05040001,
  kAbortUnsupportedAccess = 0x06010000,
  kAbortWriteOnly = 0x06010001,
  kAbortReadOnly = 0x06010002,
  kAbortNoObject = 0x06020000,
  kAbortNotMappable = 0x06040041,
  kAbortPdoLength = 0x06040042,
  kAbortHardware = 0x06060000,
  kAbortTypeLength = 0x06070010,
  kAbortNoSubindex = 0x06090011,
  kAbortValueRange = 0x06090030,
  kAbortGeneral = 0x08000000,
  kAbortDeviceState = 0x08000022,
};

/// Readable text of an SDO abort code ("0x06020000 object does not exist in the dictionary").
std::string describeSdoAbort(uint32_t code);

/// One expedited SDO transfer (1..4 bytes).
struct SdoRequest
{
  bool write{ true };  ///< download (write) or upload (read)
  uint16_t index{ 0 };
  uint8_t subindex{ 0 };
  uint8_t size{ 4 };          ///< bytes for a download (1, 2 or 4)
  uint32_t value{ 0 };        ///< value to write
  std::string label;          ///< what this configures, for diagnostics ("profile acceleration")
  uint32_t expect_mask{ 0 };  ///< upload only: fail unless (read & mask) == (expected & mask)
  uint32_t expected{ 0 };
};

/// Encodes a client request (initiate expedited download / initiate upload).
can::Frame encodeSdoRequest(uint8_t node, const SdoRequest& r);

/// A decoded SDO response or request payload.
struct SdoMessage
{
  enum class Kind
  {
    kDownloadRequest,   ///< client -> server, with value
    kDownloadResponse,  ///< server -> client
    kUploadRequest,     ///< client -> server
    kUploadResponse,    ///< server -> client, with value
    kAbort,             ///< either direction, with abort code in `value`
    kUnsupported,       ///< segmented/block transfers and malformed payloads
  };
  Kind kind{ Kind::kUnsupported };
  uint16_t index{ 0 };
  uint8_t subindex{ 0 };
  uint8_t size{ 0 };    ///< data bytes (expedited), 0 when not indicated
  uint32_t value{ 0 };  ///< data or abort code
};

/// Decodes an SDO payload in the given direction (`from_server` = response COB 0x580+n).
SdoMessage decodeSdo(const can::Frame& f, bool from_server);
/// Encodes a server response: download ack, upload with value, or abort.
can::Frame encodeSdoDownloadResponse(uint8_t node, uint16_t index, uint8_t sub);
can::Frame encodeSdoUploadResponse(uint8_t node, uint16_t index, uint8_t sub, uint8_t size, uint32_t value);
can::Frame encodeSdoAbort(uint8_t node, uint16_t index, uint8_t sub, uint32_t code, bool from_server);

/// Expedited SDO client for one server node: runs a queue of requests one at a time, each with
/// a timeout and a bounded number of retries. Time is passed in [s] (ROS time in the nodelet).
class SdoClient
{
public:
  enum class Status
  {
    kIdle,    ///< queue empty, nothing failed
    kBusy,    ///< a transfer is outstanding or queued
    kFailed,  ///< a transfer aborted or timed out after retries; see error()
  };

  SdoClient(uint8_t node = 1, double timeout = 0.1, int retries = 2) : node_(node), timeout_(timeout), retries_(retries)
  {
  }
  void setNode(uint8_t node) { node_ = node; }
  /// Replaces the queue and clears any failure.
  void start(const std::vector<SdoRequest>& requests);
  void reset();
  /// Sends the next request when idle and checks the timeout. Frames to send are appended.
  void update(double now, std::vector<can::Frame>& tx);
  /// Feeds a frame; returns true if it was this server's SDO response.
  bool handle(const can::Frame& f);
  Status status() const;
  const std::string& error() const { return error_; }
  /// Value of the last completed upload.
  uint32_t lastUpload() const { return last_upload_; }
  std::size_t remaining() const { return queue_.size(); }

private:
  uint8_t node_;
  double timeout_;
  int retries_;
  std::deque<SdoRequest> queue_;
  bool outstanding_{ false };
  double sent_at_{ 0.0 };
  int attempts_{ 0 };
  bool failed_{ false };
  std::string error_;
  uint32_t last_upload_{ 0 };
};

/// A decoded emergency message (CiA 301 7.2.7).
struct Emcy
{
  uint16_t code{ 0 };      ///< emergency error code
  uint8_t register_{ 0 };  ///< error register (0x1001)
  std::array<uint8_t, 5> manufacturer{};
  /// "0x2310 continuous over-current (output side); register 0x03"
  std::string describe() const;
};

/// Decodes an EMCY frame (0x080 + node, 8 bytes); false if malformed. Node 0 = SYNC.
bool decodeEmcy(const can::Frame& f, uint8_t& node, Emcy& out);
/// Encodes an EMCY frame.
can::Frame encodeEmcy(uint8_t node, const Emcy& e);
/// Readable text of an emergency error code (CiA 301 table 21 and CiA 402 additions).
std::string describeEmcyCode(uint16_t code);

/// Emergency error codes the drives raise when they lose their master (CiA 301 table 21).
constexpr uint16_t kEmcyHeartbeat = 0x8130;    ///< life guard or heartbeat error (consumer 0x1016 expired)
constexpr uint16_t kEmcyRpdoTimeout = 0x8250;  ///< RPDO timeout (deadline 0x1400:5 expired)
constexpr uint16_t kEmcyNoError = 0x0000;      ///< error reset / no error

/// Heartbeat consumer entry 0x1016:n (CiA 301 7.5.2.33): bits 16..23 node id, bits 0..15 time [ms].
inline uint32_t heartbeatConsumerEntry(uint8_t node, uint16_t time_ms)
{
  return (static_cast<uint32_t>(node) << 16) | time_ms;
}

/// Heartbeat consumer for one producer node: tracks its NMT state and declares it lost when no
/// heartbeat arrived within `timeout` [s].
class HeartbeatConsumer
{
public:
  explicit HeartbeatConsumer(uint8_t node = 1, double timeout = 0.3) : node_(node), timeout_(timeout) {}
  void setNode(uint8_t node) { node_ = node; }
  void setTimeout(double t) { timeout_ = t; }
  /// Returns true if `f` was this node's heartbeat (state updated, boot-up flagged).
  bool handle(const can::Frame& f, double now);
  /// True once a heartbeat has been received and the last one is older than timeout.
  bool lost(double now) const { return heard_ && now - last_ > timeout_; }
  bool heard() const { return heard_; }
  NmtState state() const { return state_; }
  /// True if a boot-up message arrived since the last call (the drive rebooted).
  bool takeBootUp()
  {
    const bool b = bootup_;
    bootup_ = false;
    return b;
  }
  void reset()
  {
    heard_ = false;
    bootup_ = false;
    state_ = NmtState::kUnknown;
  }
  double lastSeen() const { return last_; }

private:
  uint8_t node_;
  double timeout_;
  bool heard_{ false };
  bool bootup_{ false };
  double last_{ 0.0 };
  NmtState state_{ NmtState::kUnknown };
};

}  // namespace canopen
}  // namespace trolley

#endif  // TROLLEY_BASE_DRIVER_CANOPEN_H
