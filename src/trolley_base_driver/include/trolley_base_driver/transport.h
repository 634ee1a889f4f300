#ifndef TROLLEY_BASE_DRIVER_TRANSPORT_H
#define TROLLEY_BASE_DRIVER_TRANSPORT_H

/// @file transport.h
/// One interface for every CAN transport (SocketCAN, UDP gateway, in-process loopback, scripted
/// fake). All calls are non-blocking so the protocol core can be driven from a timer on ROS time.

#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "trolley_base_driver/can_frame.h"

namespace trolley
{
namespace can
{

/// Result of a receive call.
enum class RxStatus
{
  kFrame,  ///< `out` holds a frame (possibly an error frame)
  kEmpty,  ///< nothing pending
  kError,  ///< the transport failed (socket error, bus down); close and reopen it
};

/// A CAN transport. Not thread-safe unless stated by the implementation.
class Transport
{
public:
  virtual ~Transport() = default;
  /// Opens the transport; returns false and fills `error` on failure.
  virtual bool open(std::string& error) = 0;
  virtual void close() = 0;
  virtual bool isOpen() const = 0;
  /// Queues one frame for transmission; returns false and fills `error` on failure.
  virtual bool send(const Frame& f, std::string& error) = 0;
  /// Non-blocking receive of one frame.
  virtual RxStatus receive(Frame& out, std::string& error) = 0;
  /// Human-readable description ("udp 127.0.0.1:20002", "socketcan can0").
  virtual std::string describe() const = 0;
  /// Received datagrams/frames dropped because they did not decode (since construction).
  virtual std::size_t malformedCount() const { return 0; }
  /// Why the last of them was dropped ("" if none).
  virtual std::string lastMalformed() const { return std::string(); }
};

class LoopbackEndpoint;

/// In-process bus: every frame sent by one endpoint is delivered to all other open endpoints.
/// Thread-safe. `setFailed(true)` emulates bus-off: sends fail and receives report an error.
class LoopbackBus : public std::enable_shared_from_this<LoopbackBus>
{
public:
  static std::shared_ptr<LoopbackBus> create() { return std::shared_ptr<LoopbackBus>(new LoopbackBus()); }
  /// A new endpoint attached to this bus (closed until open()).
  std::shared_ptr<LoopbackEndpoint> endpoint(const std::string& name);
  void setFailed(bool failed);
  bool failed() const;
  /// Number of frames delivered so far (all endpoints).
  std::size_t framesSent() const;

private:
  friend class LoopbackEndpoint;
  LoopbackBus() = default;
  void deliver(const LoopbackEndpoint* from, const Frame& f);
  mutable std::mutex mutex_;
  std::vector<LoopbackEndpoint*> endpoints_;
  bool failed_{ false };
  std::size_t sent_{ 0 };
};

/// One node's view of a LoopbackBus.
class LoopbackEndpoint : public Transport
{
public:
  LoopbackEndpoint(std::shared_ptr<LoopbackBus> bus, std::string name);
  ~LoopbackEndpoint() override;
  bool open(std::string& error) override;
  void close() override;
  bool isOpen() const override;
  bool send(const Frame& f, std::string& error) override;
  RxStatus receive(Frame& out, std::string& error) override;
  std::string describe() const override { return "loopback " + name_; }

private:
  friend class LoopbackBus;
  void push(const Frame& f);
  std::shared_ptr<LoopbackBus> bus_;
  std::string name_;
  mutable std::mutex mutex_;
  std::deque<Frame> rx_;
  bool open_{ false };
};

/// Scripted fake bus for candump-style tests (after socketcan_interface's DummyInterface):
/// `expect("000#8001", {"701#7F"})` makes the bus answer the frame 000#8001 with 701#7F.
/// Every sent frame is recorded as candump text; `inject()` queues an unsolicited frame.
class ScriptedBus : public Transport
{
public:
  /// Adds replies to a frame given in candump text; throws std::invalid_argument on bad text.
  void expect(const std::string& trigger, const std::vector<std::string>& replies);
  /// Queues a frame (candump text) for the next receive(); throws on bad text.
  void inject(const std::string& frame);
  void injectFrame(const Frame& f) { rx_.push_back(f); }
  /// Makes open() fail (`fail_open`) or makes send/receive report an error (`fail_io`).
  void setFailures(bool fail_open, bool fail_io)
  {
    fail_open_ = fail_open;
    fail_io_ = fail_io;
  }
  /// Frames sent since the last clearSent(), as candump text.
  const std::vector<std::string>& sent() const { return sent_; }
  void clearSent() { sent_.clear(); }
  int openCount() const { return open_count_; }

  bool open(std::string& error) override;
  void close() override { open_ = false; }
  bool isOpen() const override { return open_; }
  bool send(const Frame& f, std::string& error) override;
  RxStatus receive(Frame& out, std::string& error) override;
  std::string describe() const override { return "scripted"; }

private:
  std::multimap<std::string, std::vector<std::string>> replies_;
  std::deque<Frame> rx_;
  std::vector<std::string> sent_;
  bool open_{ false };
  bool fail_open_{ false };
  bool fail_io_{ false };
  int open_count_{ 0 };
};

}  // namespace can
}  // namespace trolley

#endif  // TROLLEY_BASE_DRIVER_TRANSPORT_H
