// The driver against a scripted bus: candump-style expected frames for start-up, enable,
// velocity commands, quick stop, watchdog and fault reset (after socketcan_interface's tests).
#include <gtest/gtest.h>

#include "scripted_rig.h"

using namespace trolley;
using namespace trolley::base_driver;
using scripted_rig::Rig;

TEST(DriverScripted, StartUpSequence)
{
  Rig r;
  const auto first = r.cycle();
  ASSERT_GE(first.size(), 4u);
  EXPECT_EQ(first[0], "000#8001");              // NMT enter pre-operational, left
  EXPECT_EQ(first[1], "601#4000100000000000");  // read device type
  EXPECT_EQ(first[2], "000#8002");
  EXPECT_EQ(first[3], "602#4000100000000000");
  r.startUp();
  // the configuration of node 1, in this order (CiA 301 PDO mapping procedure)
  const std::vector<std::string> order = {
    "601#23FF600000000000",  // target velocity 0 first: never the last master's
    "601#2B40600002000000",  // controlword 0x0002 = quick stop
    "601#2B17100064000000",  // heartbeat producer time 100 ms
    "601#23161001FA007F00",  // consumer heartbeat time: master node 0x7F, 250 ms
    "601#2300140101020080",  // RPDO1 COB-ID 0x201, invalid while mapping
    "601#2F00160000000000",  // RPDO1 mapping count 0
    "601#2300160110004060",  // map 0x6040 controlword (16 bit)
    "601#230016022000FF60",  // map 0x60FF target velocity (32 bit)
    "601#2F00160002000000",  // mapping count 2
    "601#2F00140201000000",  // transmission type 1: applied at the next SYNC
    "601#2B001405C8000000",  // RPDO1 deadline (event timer) 200 ms
    "601#2300140101020000",  // RPDO1 valid
    "601#23001801810100C0",  // TPDO1 COB-ID 0x181 invalid, no RTR
    "601#2F001A0000000000",
    "601#23001A0110004160",  // map 0x6041 statusword
    "601#23001A0220006C60",  // map 0x606C velocity actual
    "601#2F001A0002000000",
    "601#2F00180201000000",  // synchronous, every SYNC
    "601#2B00180500000000",  // no event timer
    "601#2300180181010040",  // TPDO1 valid
    "601#2301180181020040",  // TPDO2 0x281 valid (position actual)
    "601#2F60600003000000",  // mode of operation = profile velocity
    "601#2B5A600006000000",  // quick stop option code 6
    "601#2B07600003000000",  // abort connection option code 3 = quick stop
    "601#4061600000000000",  // read back mode display
    "000#0101",              // NMT start
  };
  std::size_t last = 0;
  for (const std::string& e : order)
  {
    const std::size_t i = r.indexOf(e);
    ASSERT_LT(i, r.all.size()) << e << " never sent";
    EXPECT_GT(i, last) << e << " out of order";
    last = i;
  }
  EXPECT_EQ(r.driver->drive(0).phase(), DriveChannel::Phase::kRunning);
  EXPECT_EQ(r.driver->drive(1).phase(), DriveChannel::Phase::kRunning);
  // running without a command: quick stop held, zero target, SYNC each cycle
  const auto s = r.cycle();
  EXPECT_EQ(s, (std::vector<std::string>{ "201#020000000000", "202#020000000000", "080#" }));
  EXPECT_FALSE(r.driver->motionAllowed());
  EXPECT_EQ(r.driver->holdReason(), "waiting for cmd_vel");
}

TEST(DriverScripted, EnableThenVelocityCommand)
{
  Rig r;
  r.startUp();
  r.enable();
  r.driver->setCommand(0.5, 0.0, r.t);
  const auto s = r.cycle();
  // first ramp step: 1.0 m/s^2 * 0.02 s = 0.02 m/s -> 0.235 rad/s -> 153 counts/s; right mirrored
  EXPECT_EQ(s, (std::vector<std::string>{ "201#0F0099000000", "202#0F0067FFFFFF", "080#" }));
  EXPECT_TRUE(r.driver->motionAllowed());
  EXPECT_NEAR(r.driver->commandedLinear(), 0.02, 1e-12);
}

TEST(DriverScripted, EStopQuickStopsAndNeedsFreshCommand)
{
  Rig r;
  r.startUp();
  r.enable();
  for (int i = 0; i < 10; ++i)
  {
    r.driver->setCommand(0.5, 0.0, r.t);
    r.cycle();
  }
  r.driver->setEStop(true, r.t);
  auto s = r.cycle();
  EXPECT_EQ(s[0], "201#020000000000");  // quick stop (transition 11), target 0
  EXPECT_EQ(s[1], "202#020000000000");
  EXPECT_EQ(r.driver->setCommand(0.5, 0.0, r.t), CommandResult::kIgnoredEStop);
  r.statusword[1] = r.statusword[2] = 0x0217;  // quick stop active
  r.cycle();
  r.driver->setEStop(false, r.t);
  s = r.cycle();
  EXPECT_EQ(s[0], "201#020000000000") << "released: still held until a fresh cmd_vel";
  r.driver->setCommand(0.3, 0.0, r.t);
  s = r.cycle();
  EXPECT_EQ(s[0], "201#0F0000000000") << "enable operation (transition 16), speed still 0";
  r.statusword[1] = r.statusword[2] = 0x0237;
  r.driver->setCommand(0.3, 0.0, r.t);
  s = r.cycle();
  EXPECT_EQ(s[0], "201#0F0099000000") << "ramps from zero again";
}

TEST(DriverScripted, WatchdogRampsThenQuickStops)
{
  Rig r;
  r.startUp();
  r.enable();
  for (int i = 0; i < 30; ++i)
  {
    r.driver->setCommand(0.5, 0.0, r.t);
    r.cycle();
  }
  const double last_cmd = r.t - 0.02;
  ASSERT_NEAR(r.driver->commandedLinear(), 0.5, 1e-9);
  int cycles = 0;
  while (!r.driver->watchdogFired() && cycles < 100)
  {
    r.cycle();
    ++cycles;
  }
  ASSERT_TRUE(r.driver->watchdogFired());
  const double fired = r.driver->watchdogFiredAt() - last_cmd;
  EXPECT_GE(fired, 0.25 - 1e-9);
  EXPECT_LE(fired, 0.25 + r.params.control_period + 1e-9) << "within one cycle of the timeout";
  // ramp at 1.5 m/s^2: 0.5 m/s takes ~0.34 s, then quick stop
  std::vector<std::string> s;
  for (int i = 0; i < 30; ++i)
  {
    s = r.cycle();
    if (s[0] == "201#020000000000")
      break;
  }
  EXPECT_EQ(s[0], "201#020000000000");
  EXPECT_EQ(r.driver->commandedLinear(), 0.0);
}

TEST(DriverScripted, FaultResetWithBackoffAndEmcyText)
{
  Rig r;
  r.startUp();
  r.enable();
  r.driver->setCommand(0.5, 0.0, r.t);
  r.cycle();
  r.statusword[1] = 0x0218;  // fault
  r.bus->inject("081#1023010000000000");
  const double fault_at = r.t;
  r.cycle();
  const DriverStatus st = r.driver->status(r.t);
  EXPECT_EQ(st.level, DriverStatus::kError);
  EXPECT_NE(st.message.find("continuous over-current"), std::string::npos) << st.message;
  EXPECT_FALSE(r.driver->motionAllowed());
  std::vector<double> resets;
  for (int i = 0; i < 120; ++i)  // 2.4 s
  {
    const double t = r.t;
    const auto s = r.cycle();
    if (s[0] == "201#800000000000")
      resets.push_back(t);
    else
      EXPECT_EQ(s[0], "201#000000000000") << "bit 7 low between resets";
    EXPECT_EQ(s[1], "202#020000000000") << "the healthy drive is quick-stopped";
  }
  ASSERT_EQ(resets.size(), 2u);
  EXPECT_NEAR(resets[0] - fault_at, 0.5, 0.03);
  EXPECT_NEAR(resets[1] - resets[0], 1.0, 0.03) << "back-off doubles";
  // the reset takes effect: switch on disabled, then re-enable on command
  r.statusword[1] = 0x0250;
  r.bus->inject("081#0000000000000000");
  r.driver->setCommand(0.5, 0.0, r.t);
  EXPECT_TRUE(r.runUntil("201#060000000000", 3));
}

TEST(DriverScripted, RejectsBadCommands)
{
  Rig r;
  EXPECT_EQ(r.driver->setCommand(std::nan(""), 0.0, 0.0), CommandResult::kRejectedNonFinite);
  EXPECT_EQ(r.driver->setCommand(0.0, INFINITY, 0.0), CommandResult::kRejectedNonFinite);
  EXPECT_EQ(r.driver->setCommand(10.0, 0.0, 0.0), CommandResult::kRejectedRange);
  EXPECT_EQ(r.driver->setCommand(1.5, 0.0, 0.0), CommandResult::kClamped);
  EXPECT_EQ(r.driver->setCommand(0.5, 0.1, 0.0), CommandResult::kAccepted);
}

TEST(DriverScripted, ParametersValidated)
{
  BaseDriverParams p;
  p.left.node_id = 0;
  try
  {
    p.validate();
    FAIL();
  }
  catch (const std::invalid_argument& e)
  {
    EXPECT_NE(std::string(e.what()).find("left/node_id"), std::string::npos);
  }
  p = BaseDriverParams();
  p.heartbeat_timeout = 0.05;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = BaseDriverParams();
  p.right.node_id = p.left.node_id;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = BaseDriverParams();
  p.cmd_timeout = std::nan("");
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

TEST(DriverScripted, TransportOpenFailureBacksOff)
{
  Rig r;
  r.bus->setFailures(true, false);
  for (int i = 0; i < 200; ++i)  // 4 s
    r.cycle();
  // attempts at 0, 0.5, 1.5, 3.5 s
  EXPECT_EQ(r.bus->openCount(), 4);
  EXPECT_EQ(r.driver->status(r.t).level, DriverStatus::kError);
  r.bus->setFailures(false, false);
  for (int i = 0; i < 260; ++i)
    r.cycle();
  EXPECT_TRUE(r.driver->transportOpen());
}
