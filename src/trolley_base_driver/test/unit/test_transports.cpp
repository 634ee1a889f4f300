#include <gtest/gtest.h>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include "trolley_base_driver/socket_transports.h"
#include "trolley_base_driver/transport.h"

using namespace trolley::can;

TEST(Loopback, DeliversToOtherEndpointsOnly)
{
  auto bus = LoopbackBus::create();
  auto a = bus->endpoint("a"), b = bus->endpoint("b"), c = bus->endpoint("c");
  std::string err;
  ASSERT_TRUE(a->open(err));
  ASSERT_TRUE(b->open(err));
  ASSERT_TRUE(a->send(Frame(0x123, { 1, 2 }), err));  // c closed: not delivered
  Frame f;
  EXPECT_EQ(a->receive(f, err), RxStatus::kEmpty);
  ASSERT_EQ(b->receive(f, err), RxStatus::kFrame);
  EXPECT_EQ(toCandump(f), "123#0102");
  ASSERT_TRUE(c->open(err));
  EXPECT_EQ(c->receive(f, err), RxStatus::kEmpty);
}

TEST(Loopback, FailedBusReportsErrors)
{
  auto bus = LoopbackBus::create();
  auto a = bus->endpoint("a");
  std::string err;
  ASSERT_TRUE(a->open(err));
  bus->setFailed(true);
  EXPECT_FALSE(a->send(Frame(0x1, {}), err));
  Frame f;
  EXPECT_EQ(a->receive(f, err), RxStatus::kError);
  a->close();
  EXPECT_FALSE(a->open(err));
  bus->setFailed(false);
  EXPECT_TRUE(a->open(err));
}

TEST(ScriptedBus, RepliesOnceToTrigger)
{
  ScriptedBus bus;
  bus.expect("000#8001", { "701#7F" });
  std::string err;
  ASSERT_TRUE(bus.open(err));
  ASSERT_TRUE(bus.send(Frame(0x000, { 0x80, 0x01 }), err));
  Frame f;
  ASSERT_EQ(bus.receive(f, err), RxStatus::kFrame);
  EXPECT_EQ(toCandump(f), "701#7F");
  ASSERT_TRUE(bus.send(Frame(0x000, { 0x80, 0x01 }), err));
  EXPECT_EQ(bus.receive(f, err), RxStatus::kEmpty);
  EXPECT_EQ(bus.sent().size(), 2u);
  EXPECT_THROW(bus.expect("zz", {}), std::invalid_argument);
}

TEST(UdpGateway, ExchangesFramesOnLoopback)
{
  const uint16_t base = static_cast<uint16_t>(41000 + (getpid() % 4000) * 2);
  UdpGatewayTransport a("127.0.0.1", base, "127.0.0.1", static_cast<uint16_t>(base + 1));
  UdpGatewayTransport b("127.0.0.1", static_cast<uint16_t>(base + 1), "127.0.0.1", base);
  std::string err;
  ASSERT_TRUE(a.open(err)) << err;
  ASSERT_TRUE(b.open(err)) << err;
  Frame ext;
  ext.id = 0x18FF1234;
  ext.extended = true;
  ext.dlc = 3;
  ext.data[0] = 0xAA;
  ASSERT_TRUE(a.send(Frame(0x601, { 0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0 }), err)) << err;
  ASSERT_TRUE(a.send(ext, err)) << err;
  Frame f;
  RxStatus st = RxStatus::kEmpty;
  for (int i = 0; i < 100000 && st == RxStatus::kEmpty; ++i)  // poll: loopback delivery is immediate
    st = b.receive(f, err);
  ASSERT_EQ(st, RxStatus::kFrame);
  EXPECT_EQ(toCandump(f), "601#4000100000000000");
  st = RxStatus::kEmpty;
  for (int i = 0; i < 100000 && st == RxStatus::kEmpty; ++i)
    st = b.receive(f, err);
  ASSERT_EQ(st, RxStatus::kFrame);
  EXPECT_EQ(f, ext);
  EXPECT_FALSE(a.send(Frame(0x900, {}), err)) << "invalid id must be refused";
  a.close();
  EXPECT_EQ(a.receive(f, err), RxStatus::kError);
}

TEST(UdpGateway, MalformedDatagramIsDroppedNotFatal)
{
  const uint16_t base = static_cast<uint16_t>(45000 + (getpid() % 4000) * 2);
  UdpGatewayTransport a("127.0.0.1", base, "127.0.0.1", static_cast<uint16_t>(base + 1));
  std::string err;
  ASSERT_TRUE(a.open(err)) << err;
  // a raw peer at the remote address sends a 7-byte datagram, then a valid frame
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in self{}, to{};
  self.sin_family = to.sin_family = AF_INET;
  self.sin_port = htons(static_cast<uint16_t>(base + 1));
  to.sin_port = htons(base);
  inet_pton(AF_INET, "127.0.0.1", &self.sin_addr);
  inet_pton(AF_INET, "127.0.0.1", &to.sin_addr);
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&self), sizeof(self)), 0);
  const uint8_t junk[7] = { 1, 2, 3, 4, 5, 6, 7 };
  ASSERT_EQ(::sendto(fd, junk, sizeof(junk), 0, reinterpret_cast<sockaddr*>(&to), sizeof(to)), 7);
  uint8_t good[13];
  encodeGatewayFrame(Frame(0x123, { 1 }), good);
  ASSERT_EQ(::sendto(fd, good, sizeof(good), 0, reinterpret_cast<sockaddr*>(&to), sizeof(to)), 13);
  Frame f;
  RxStatus st = RxStatus::kEmpty;
  for (int i = 0; i < 100000 && st == RxStatus::kEmpty; ++i)
    st = a.receive(f, err);
  ::close(fd);
  ASSERT_EQ(st, RxStatus::kFrame);
  EXPECT_EQ(toCandump(f), "123#01");
  EXPECT_EQ(a.malformedCount(), 1u);
  EXPECT_NE(a.lastMalformed().find("multiple of 13"), std::string::npos);
}

TEST(UdpGateway, BadAddressFailsToOpen)
{
  UdpGatewayTransport a("not-an-ip", 1234, "127.0.0.1", 1235);
  std::string err;
  EXPECT_FALSE(a.open(err));
  EXPECT_NE(err.find("bad local address"), std::string::npos);
}

TEST(UdpGateway, SecondInstanceOnTheSamePortFailsWithAClearError)
{
  // Issue 17: with SO_REUSEADDR a second driver bound the same port silently and took part of
  // the traffic. The second bind must fail, naming the address and the port.
  const uint16_t base = static_cast<uint16_t>(37000 + (getpid() % 4000) * 2);
  UdpGatewayTransport first("127.0.0.1", base, "127.0.0.1", static_cast<uint16_t>(base + 1));
  UdpGatewayTransport second("127.0.0.1", base, "127.0.0.1", static_cast<uint16_t>(base + 1));
  std::string err;
  ASSERT_TRUE(first.open(err)) << err;
  err.clear();
  EXPECT_FALSE(second.open(err));
  EXPECT_FALSE(second.isOpen());
  EXPECT_NE(err.find("bind 127.0.0.1:" + std::to_string(base)), std::string::npos) << err;
  EXPECT_NE(err.find("already in use"), std::string::npos) << err;
  // the wildcard address conflicts as well (the launch files bind 0.0.0.0)
  UdpGatewayTransport wildcard("0.0.0.0", base, "127.0.0.1", static_cast<uint16_t>(base + 1));
  err.clear();
  EXPECT_FALSE(wildcard.open(err));
  EXPECT_NE(err.find("0.0.0.0:" + std::to_string(base)), std::string::npos) << err;
  // once the first instance is gone the port is free again (UDP has no TIME_WAIT)
  first.close();
  EXPECT_TRUE(second.open(err)) << err;
}
