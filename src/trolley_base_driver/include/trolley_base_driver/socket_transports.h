#ifndef TROLLEY_BASE_DRIVER_SOCKET_TRANSPORTS_H
#define TROLLEY_BASE_DRIVER_SOCKET_TRANSPORTS_H

/// @file socket_transports.h
/// Kernel-socket transports: SocketCAN (CAN_RAW with error frames) and a UDP Ethernet-CAN
/// gateway speaking 13-byte frames. Both are non-blocking; POSIX only, no ROS.

#include <cstdint>
#include <string>
#include <vector>

#include "trolley_base_driver/transport.h"

namespace trolley
{
namespace can
{

/// SocketCAN raw socket bound to one interface (e.g. "can0", "vcan0"), receiving error frames
/// (bus-off, controller problems) as Frame::error frames.
class SocketCanTransport : public Transport
{
public:
  explicit SocketCanTransport(std::string interface) : interface_(std::move(interface)) {}
  ~SocketCanTransport() override { close(); }
  bool open(std::string& error) override;
  void close() override;
  bool isOpen() const override { return fd_ >= 0; }
  bool send(const Frame& f, std::string& error) override;
  RxStatus receive(Frame& out, std::string& error) override;
  std::string describe() const override { return "socketcan " + interface_; }
  std::size_t malformedCount() const override { return malformed_; }
  std::string lastMalformed() const override { return last_malformed_; }

private:
  std::string interface_;
  int fd_{ -1 };
  std::size_t malformed_{ 0 };
  std::string last_malformed_;
};

/// UDP Ethernet-CAN gateway (USR-CANET / ZLG style): each datagram carries one or more 13-byte
/// frames. Binds `local_port` on `local_host` (exclusively: no SO_REUSEADDR, so a second
/// instance on the same port fails to open with "address already in use" instead of silently
/// sharing the traffic) and sends to `remote_host:remote_port`.
/// Malformed datagrams are dropped and counted (see malformedCount()), never fatal.
class UdpGatewayTransport : public Transport
{
public:
  UdpGatewayTransport(std::string local_host, uint16_t local_port, std::string remote_host, uint16_t remote_port)
    : local_host_(std::move(local_host))
    , local_port_(local_port)
    , remote_host_(std::move(remote_host))
    , remote_port_(remote_port)
  {
  }
  ~UdpGatewayTransport() override { close(); }
  bool open(std::string& error) override;
  void close() override;
  bool isOpen() const override { return fd_ >= 0; }
  bool send(const Frame& f, std::string& error) override;
  RxStatus receive(Frame& out, std::string& error) override;
  std::string describe() const override;
  /// Datagrams dropped because they did not decode.
  std::size_t malformedCount() const override { return malformed_; }
  /// The last decode error of a dropped datagram.
  std::string lastMalformed() const override { return last_malformed_; }

private:
  std::string local_host_;
  uint16_t local_port_;
  std::string remote_host_;
  uint16_t remote_port_;
  int fd_{ -1 };
  std::vector<Frame> pending_;
  std::size_t pending_pos_{ 0 };
  std::size_t malformed_{ 0 };
  std::string last_malformed_;
};

}  // namespace can
}  // namespace trolley

#endif  // TROLLEY_BASE_DRIVER_SOCKET_TRANSPORTS_H
