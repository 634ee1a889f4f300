// The bus link shared by the driver and the drive emulator (bus_link.h): open / adopt, drain,
// error frames per policy, failures closing the transport and reopening with back-off.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "trolley_base_driver/bus_link.h"
#include "trolley_base_driver/can_frame.h"

using namespace trolley::base_driver;
using trolley::can::Frame;
using trolley::can::ScriptedBus;

namespace
{
std::vector<std::string> drain(BusLink& link, double now, BusLink::DrainResult& r)
{
  std::vector<std::string> got;
  r = link.drain(now, [&got](const Frame& f) { got.push_back(trolley::can::toCandump(f)); });
  return got;
}

Frame busOff()
{
  Frame f(trolley::can::kErrBusOff, {});
  f.error = true;
  return f;
}
}  // namespace

TEST(BusLink, OpensAdoptsAndKeepsTheSession)
{
  auto bus = std::make_shared<ScriptedBus>();
  BusLink link(bus, 0.5, 4.0, BusLink::ErrorFrames::kSupervise);
  EXPECT_EQ(link.poll(0.0), BusLink::LinkState::kOpened);
  EXPECT_EQ(link.poll(0.02), BusLink::LinkState::kUp);
  EXPECT_EQ(link.opens(), 1);
  EXPECT_EQ(bus->openCount(), 1);

  auto open_already = std::make_shared<ScriptedBus>();
  std::string err;
  ASSERT_TRUE(open_already->open(err));
  BusLink adopted(open_already, 0.5, 4.0, BusLink::ErrorFrames::kSupervise);
  EXPECT_EQ(adopted.poll(0.0), BusLink::LinkState::kOpened) << "an open transport is adopted";
  EXPECT_EQ(open_already->openCount(), 1) << "and not opened again";
}

TEST(BusLink, FailedOpensBackOffDoublingToTheBound)
{
  auto bus = std::make_shared<ScriptedBus>();
  bus->setFailures(true, false);
  BusLink link(bus, 0.5, 1.5, BusLink::ErrorFrames::kSupervise);
  EXPECT_EQ(link.poll(0.0), BusLink::LinkState::kOpenFailed);
  EXPECT_DOUBLE_EQ(link.retryDelay(), 0.5);
  EXPECT_EQ(link.poll(0.49), BusLink::LinkState::kWaiting);
  EXPECT_EQ(link.poll(0.5), BusLink::LinkState::kOpenFailed);
  EXPECT_DOUBLE_EQ(link.retryDelay(), 1.0);
  EXPECT_EQ(link.poll(1.5), BusLink::LinkState::kOpenFailed);
  EXPECT_DOUBLE_EQ(link.retryDelay(), 1.5) << "bounded by reopen_backoff_max";
  bus->setFailures(false, false);
  EXPECT_EQ(link.poll(2.9), BusLink::LinkState::kWaiting);
  EXPECT_EQ(link.poll(3.0), BusLink::LinkState::kOpened);
  EXPECT_EQ(link.failures(), 0) << "failed opens are not link failures";
}

TEST(BusLink, DrainsFramesInOrder)
{
  auto bus = std::make_shared<ScriptedBus>();
  BusLink link(bus, 0.5, 4.0, BusLink::ErrorFrames::kSupervise);
  link.poll(0.0);
  bus->inject("701#05");
  bus->inject("181#0102030405060708");
  BusLink::DrainResult r;
  EXPECT_EQ(drain(link, 0.0, r), (std::vector<std::string>{ "701#05", "181#0102030405060708" }));
  EXPECT_EQ(r, BusLink::DrainResult::kDrained);
}

TEST(BusLink, SupervisedErrorFramesAreCountedAndBusOffEndsTheSession)
{
  auto bus = std::make_shared<ScriptedBus>();
  BusLink link(bus, 0.5, 4.0, BusLink::ErrorFrames::kSupervise);
  link.poll(0.0);
  Frame warn(trolley::can::kErrController, {});
  warn.error = true;
  bus->injectFrame(warn);
  bus->inject("701#05");
  BusLink::DrainResult r;
  EXPECT_EQ(drain(link, 0.0, r), (std::vector<std::string>{ "701#05" })) << "error frames are not handed on";
  EXPECT_EQ(link.errorFrames(), 1u);
  bus->injectFrame(busOff());
  bus->inject("701#05");
  EXPECT_TRUE(drain(link, 1.0, r).empty());
  EXPECT_EQ(r, BusLink::DrainResult::kBusOff);
  EXPECT_FALSE(bus->isOpen());
  EXPECT_FALSE(link.up());
  EXPECT_EQ(link.failures(), 1);
  EXPECT_EQ(link.poll(1.4), BusLink::LinkState::kWaiting);
  EXPECT_EQ(link.poll(1.5), BusLink::LinkState::kOpened);
}

TEST(BusLink, DeliveredErrorFramesReachTheHandler)
{
  auto bus = std::make_shared<ScriptedBus>();
  BusLink link(bus, 0.5, 0.5, BusLink::ErrorFrames::kDeliver);
  link.poll(0.0);
  bus->injectFrame(busOff());
  int n = 0;
  EXPECT_EQ(link.drain(0.0, [&n](const Frame& f) { n += f.error ? 1 : 0; }), BusLink::DrainResult::kDrained);
  EXPECT_EQ(n, 1);
  EXPECT_TRUE(link.up());
}

TEST(BusLink, ReceiveAndSendFailuresCloseAndReopenWithBackoff)
{
  auto bus = std::make_shared<ScriptedBus>();
  BusLink link(bus, 0.5, 4.0, BusLink::ErrorFrames::kSupervise);
  link.poll(0.0);
  bus->setFailures(false, true);
  BusLink::DrainResult r;
  drain(link, 0.0, r);
  EXPECT_EQ(r, BusLink::DrainResult::kReceiveFailed);
  EXPECT_FALSE(link.error().empty());
  EXPECT_DOUBLE_EQ(link.retryDelay(), 0.5);
  EXPECT_EQ(link.poll(0.5), BusLink::LinkState::kOpened);
  EXPECT_FALSE(link.send(Frame(0x77F, { 5 }), 0.5));
  EXPECT_DOUBLE_EQ(link.retryDelay(), 1.0) << "doubles while the link keeps failing";
  EXPECT_EQ(link.failures(), 2);
  bus->setFailures(false, false);
  EXPECT_EQ(link.poll(1.5), BusLink::LinkState::kOpened);
  link.resetBackoff();
  link.fail(2.0);
  EXPECT_DOUBLE_EQ(link.retryDelay(), 0.5) << "back to reopen_backoff once the link worked";
}
