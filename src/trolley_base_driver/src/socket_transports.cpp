#include "trolley_base_driver/socket_transports.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <netinet/in.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace trolley
{
namespace can
{

namespace
{
std::string errnoText(const std::string& what)
{
  return what + ": " + std::strerror(errno);
}
}  // namespace

// ---------------------------------------------------------------------------------------------
bool SocketCanTransport::open(std::string& error)
{
  close();
  if (interface_.empty() || interface_.size() >= IFNAMSIZ)
  {
    error = "socketcan: bad interface name '" + interface_ + "'";
    return false;
  }
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0)
  {
    error = errnoText("socketcan: socket(PF_CAN, SOCK_RAW, CAN_RAW) failed (no AF_CAN in this kernel?)");
    return false;
  }
  const can_err_mask_t err_mask = CAN_ERR_MASK;
  if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof(err_mask)) < 0)
  {
    error = errnoText("socketcan: CAN_RAW_ERR_FILTER");
    ::close(fd);
    return false;
  }
  struct ifreq ifr;
  std::memset(&ifr, 0, sizeof(ifr));
  std::strncpy(ifr.ifr_name, interface_.c_str(), IFNAMSIZ - 1);
  if (::ioctl(fd, SIOCGIFINDEX, &ifr) < 0)
  {
    error = errnoText("socketcan: interface '" + interface_ + "' not found");
    ::close(fd);
    return false;
  }
  struct sockaddr_can addr;
  std::memset(&addr, 0, sizeof(addr));
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (::bind(fd, reinterpret_cast<struct sockaddr*>(&addr), sizeof(addr)) < 0)
  {
    error = errnoText("socketcan: bind to '" + interface_ + "'");
    ::close(fd);
    return false;
  }
  fd_ = fd;
  return true;
}

void SocketCanTransport::close()
{
  if (fd_ >= 0)
    ::close(fd_);
  fd_ = -1;
}

bool SocketCanTransport::send(const Frame& f, std::string& error)
{
  if (fd_ < 0)
  {
    error = "socketcan: not open";
    return false;
  }
  if (!f.valid() || f.error)
  {
    error = "socketcan: refusing to send invalid frame " + toCandump(f);
    return false;
  }
  struct can_frame cf;
  std::memset(&cf, 0, sizeof(cf));
  cf.can_id = f.id | (f.extended ? CAN_EFF_FLAG : 0u) | (f.rtr ? CAN_RTR_FLAG : 0u);
  cf.can_dlc = f.dlc;
  std::memcpy(cf.data, f.data.data(), 8);
  const ssize_t n = ::write(fd_, &cf, sizeof(cf));
  if (n != static_cast<ssize_t>(sizeof(cf)))
  {
    error = errnoText("socketcan: write");
    return false;
  }
  return true;
}

RxStatus SocketCanTransport::receive(Frame& out, std::string& error)
{
  if (fd_ < 0)
  {
    error = "socketcan: not open";
    return RxStatus::kError;
  }
  struct can_frame cf;
  const ssize_t n = ::read(fd_, &cf, sizeof(cf));
  if (n < 0)
  {
    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)
      return RxStatus::kEmpty;
    error = errnoText("socketcan: read");
    return RxStatus::kError;
  }
  if (n != static_cast<ssize_t>(sizeof(cf)) || cf.can_dlc > 8)
  {
    ++malformed_;
    last_malformed_ = "short or malformed frame (" + std::to_string(n) + " bytes, dlc " +
                      std::to_string(n >= 5 ? cf.can_dlc : 0) + ")";
    return RxStatus::kEmpty;
  }
  Frame f;
  f.error = (cf.can_id & CAN_ERR_FLAG) != 0;
  f.extended = !f.error && (cf.can_id & CAN_EFF_FLAG) != 0;
  f.rtr = !f.error && (cf.can_id & CAN_RTR_FLAG) != 0;
  f.id = f.error ? (cf.can_id & CAN_ERR_MASK) : (f.extended ? (cf.can_id & CAN_EFF_MASK) : (cf.can_id & CAN_SFF_MASK));
  f.dlc = cf.can_dlc;
  std::memcpy(f.data.data(), cf.data, 8);
  out = f;
  return RxStatus::kFrame;
}

// ---------------------------------------------------------------------------------------------
bool UdpGatewayTransport::open(std::string& error)
{
  close();
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0)
  {
    error = errnoText("udp gateway: socket");
    return false;
  }
  // No SO_REUSEADDR: with it a second driver instance could bind the same port and take part of
  // the gateway's traffic without a word. Without it the second bind fails with EADDRINUSE.
  struct sockaddr_in local;
  std::memset(&local, 0, sizeof(local));
  local.sin_family = AF_INET;
  local.sin_port = htons(local_port_);
  if (::inet_pton(AF_INET, local_host_.c_str(), &local.sin_addr) != 1)
  {
    error = "udp gateway: bad local address '" + local_host_ + "'";
    ::close(fd);
    return false;
  }
  if (::bind(fd, reinterpret_cast<struct sockaddr*>(&local), sizeof(local)) < 0)
  {
    const bool in_use = errno == EADDRINUSE;
    error = errnoText("udp gateway: bind " + local_host_ + ":" + std::to_string(local_port_));
    if (in_use)
      error += " (another process, e.g. a second driver instance, already owns UDP port " +
               std::to_string(local_port_) + ")";
    ::close(fd);
    return false;
  }
  struct sockaddr_in remote;
  std::memset(&remote, 0, sizeof(remote));
  remote.sin_family = AF_INET;
  remote.sin_port = htons(remote_port_);
  if (::inet_pton(AF_INET, remote_host_.c_str(), &remote.sin_addr) != 1)
  {
    error = "udp gateway: bad remote address '" + remote_host_ + "'";
    ::close(fd);
    return false;
  }
  // connect() fixes the peer: send() goes there and only its datagrams are received.
  if (::connect(fd, reinterpret_cast<struct sockaddr*>(&remote), sizeof(remote)) < 0)
  {
    error = errnoText("udp gateway: connect " + remote_host_ + ":" + std::to_string(remote_port_));
    ::close(fd);
    return false;
  }
  fd_ = fd;
  pending_.clear();
  pending_pos_ = 0;
  return true;
}

void UdpGatewayTransport::close()
{
  if (fd_ >= 0)
    ::close(fd_);
  fd_ = -1;
}

std::string UdpGatewayTransport::describe() const
{
  return "udp gateway " + local_host_ + ":" + std::to_string(local_port_) + " -> " + remote_host_ + ":" +
         std::to_string(remote_port_);
}

bool UdpGatewayTransport::send(const Frame& f, std::string& error)
{
  if (fd_ < 0)
  {
    error = "udp gateway: not open";
    return false;
  }
  if (!f.valid() || f.error)
  {
    error = "udp gateway: refusing to send invalid frame " + toCandump(f);
    return false;
  }
  uint8_t buf[kGatewayFrameSize];
  encodeGatewayFrame(f, buf);
  const ssize_t n = ::send(fd_, buf, sizeof(buf), 0);
  if (n < 0)
  {
    // The peer not listening yet (ICMP port unreachable) is not a transport failure.
    if (errno == ECONNREFUSED || errno == EAGAIN || errno == EWOULDBLOCK)
      return true;
    error = errnoText("udp gateway: send");
    return false;
  }
  return true;
}

RxStatus UdpGatewayTransport::receive(Frame& out, std::string& error)
{
  if (fd_ < 0)
  {
    error = "udp gateway: not open";
    return RxStatus::kError;
  }
  while (pending_pos_ >= pending_.size())
  {
    pending_.clear();
    pending_pos_ = 0;
    uint8_t buf[1500];
    const ssize_t n = ::recv(fd_, buf, sizeof(buf), 0);
    if (n < 0)
    {
      if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR || errno == ECONNREFUSED)
        return RxStatus::kEmpty;
      error = errnoText("udp gateway: recv");
      return RxStatus::kError;
    }
    std::string err;
    if (!decodeGatewayDatagram(buf, static_cast<std::size_t>(n), pending_, &err))
    {
      ++malformed_;
      last_malformed_ = err;
    }
  }
  out = pending_[pending_pos_++];
  return RxStatus::kFrame;
}

}  // namespace can
}  // namespace trolley
