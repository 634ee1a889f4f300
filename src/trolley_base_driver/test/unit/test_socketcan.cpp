// Runs where the kernel has AF_CAN and a vcan0 interface; skips itself (with the reason) elsewhere.
#include <gtest/gtest.h>
#include <linux/can.h>
#include <sys/socket.h>
#include <unistd.h>

#include "trolley_base_driver/socket_transports.h"

using namespace trolley::can;

TEST(SocketCan, RoundTripOnVcan)
{
  const int fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0)
    GTEST_SKIP() << "socket(PF_CAN, SOCK_RAW, CAN_RAW) failed: this kernel has no AF_CAN; SocketCAN test skipped";
  ::close(fd);
  SocketCanTransport a("vcan0"), b("vcan0");
  std::string err;
  if (!a.open(err))
    GTEST_SKIP() << "no vcan0 (" << err << "); create it with: ip link add dev vcan0 type vcan && ip link set up vcan0";
  ASSERT_TRUE(b.open(err)) << err;
  ASSERT_TRUE(a.send(Frame(0x601, { 0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0 }), err)) << err;
  Frame f;
  RxStatus st = RxStatus::kEmpty;
  for (int i = 0; i < 100000 && st == RxStatus::kEmpty; ++i)
    st = b.receive(f, err);
  ASSERT_EQ(st, RxStatus::kFrame);
  EXPECT_EQ(toCandump(f), "601#4000100000000000");
}

TEST(SocketCan, MissingInterfaceFailsCleanly)
{
  SocketCanTransport a("nosuchcan9");
  std::string err;
  EXPECT_FALSE(a.open(err));
  EXPECT_FALSE(err.empty());
  EXPECT_FALSE(a.isOpen());
  Frame f;
  EXPECT_EQ(a.receive(f, err), RxStatus::kError);
}
