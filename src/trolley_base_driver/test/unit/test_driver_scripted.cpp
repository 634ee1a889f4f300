// The driver against a scripted bus: candump-style expected frames for start-up, enable,
// velocity commands, quick stop, watchdog and fault reset (after socketcan_interface's tests).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>

#include "trolley_base_driver/base_driver.h"

using namespace trolley;
using namespace trolley::base_driver;

namespace
{
/// A scripted bus plus a minimal SDO responder standing in for the drives' dictionaries.
struct Rig
{
  std::shared_ptr<can::ScriptedBus> bus = std::make_shared<can::ScriptedBus>();
  BaseDriverParams params;
  std::unique_ptr<BaseDriver> driver;
  double t = 0.0;
  std::vector<std::string> all;  // every frame sent, in order (master heartbeats apart)
  std::vector<double> heartbeats;  // times our own heartbeat (77F#05, master node 127) was sent
  std::map<int, uint16_t> statusword{ { 1, 0x0250 }, { 2, 0x0250 } };
  bool feedback = false;         // inject heartbeat + TPDOs each cycle

  Rig() { driver = std::make_unique<BaseDriver>(params, bus); }
  Rig(const BaseDriverParams& p, std::shared_ptr<can::ScriptedBus> b) : bus(std::move(b)), params(p)
  {
    driver = std::make_unique<BaseDriver>(params, bus);
  }

  /// One 20 ms cycle; returns the frames sent during it.
  std::vector<std::string> cycle()
  {
    if (feedback)
      for (int node : { 1, 2 })
      {
        char buf[40];
        std::snprintf(buf, sizeof(buf), "70%d#05", node);
        bus->inject(buf);
        std::snprintf(buf, sizeof(buf), "18%d#%02X%02X00000000", node, statusword[node] & 0xFF, statusword[node] >> 8);
        bus->inject(buf);
        std::snprintf(buf, sizeof(buf), "28%d#00000000", node);
        bus->inject(buf);
      }
    driver->update(t);
    std::vector<std::string> sent = bus->sent();
    bus->clearSent();
    // the master heartbeat is checked on its own (MasterHeartbeatIsPeriodic)
    const auto hb = std::remove(sent.begin(), sent.end(), std::string("77F#05"));
    if (hb != sent.end())
      heartbeats.push_back(t);
    sent.erase(hb, sent.end());
    t += 0.02;
    respondToSdo(sent);
    all.insert(all.end(), sent.begin(), sent.end());
    return sent;
  }

  void respondToSdo(const std::vector<std::string>& sent)
  {
    for (const auto& s : sent)
    {
      can::Frame f;
      ASSERT_TRUE(can::parseCandump(s, f));
      if (f.id < 0x601 || f.id > 0x67F || f.dlc != 8)
        continue;
      const uint8_t node = static_cast<uint8_t>(f.id - 0x600);
      const canopen::SdoMessage m = canopen::decodeSdo(f, false);
      if (m.kind == canopen::SdoMessage::Kind::kDownloadRequest)
        bus->injectFrame(canopen::encodeSdoDownloadResponse(node, m.index, m.subindex));
      else if (m.kind == canopen::SdoMessage::Kind::kUploadRequest)
        bus->injectFrame(canopen::encodeSdoUploadResponse(node, m.index, m.subindex, m.index == 0x1000 ? 4 : 1,
                                                          m.index == 0x1000 ? 0x00020192u : 3u));
    }
  }

  /// Runs cycles until a frame is sent (max n cycles); returns true if seen.
  bool runUntil(const std::string& frame, int n = 200)
  {
    for (int i = 0; i < n; ++i)
    {
      const auto s = cycle();
      if (std::find(s.begin(), s.end(), frame) != s.end())
        return true;
    }
    return false;
  }

  void startUp()
  {
    ASSERT_TRUE(runUntil("000#0102")) << "NMT start of node 2 never sent";
    feedback = true;
    for (int i = 0; i < 5; ++i)
      cycle();
  }

  void enable()
  {
    driver->setCommand(0.5, 0.0, t);
    auto step = [&](uint16_t sw) {
      statusword[1] = statusword[2] = sw;
    };
    ASSERT_TRUE(runUntil("201#060000000000", 3)) << "shutdown (transition 2)";
    step(0x0231);
    driver->setCommand(0.5, 0.0, t);
    ASSERT_TRUE(runUntil("201#070000000000", 3)) << "switch on (transition 3)";
    step(0x0233);
    driver->setCommand(0.5, 0.0, t);
    ASSERT_TRUE(runUntil("201#0F0000000000", 3)) << "enable operation (transition 4)";
    step(0x0237);
  }

  std::size_t indexOf(const std::string& frame) const
  {
    return static_cast<std::size_t>(std::find(all.begin(), all.end(), frame) - all.begin());
  }
};
}  // namespace

TEST(DriverScripted, StartUpSequence)
{
  Rig r;
  const auto first = r.cycle();
  ASSERT_GE(first.size(), 4u);
  EXPECT_EQ(first[0], "000#8001");  // NMT enter pre-operational, left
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

// ---- issue 17: the drives supervise the master; faults and malformed datagrams are never silent

namespace
{
bool hasEvent(const std::vector<DriverEvent>& ev, DriverStatus::Level level, const std::string& a,
              const std::string& b = "")
{
  for (const auto& e : ev)
    if (e.level == level && e.text.find(a) != std::string::npos && e.text.find(b) != std::string::npos)
      return true;
  return false;
}

std::string dump(const std::vector<DriverEvent>& ev)
{
  std::string s;
  for (const auto& e : ev)
    s += "[" + std::to_string(e.level) + "] " + e.text + "\n";
  return s;
}
}  // namespace

TEST(DriverScripted, ConfiguresTheDrivesToSuperviseTheMaster)
{
  BaseDriverParams p;
  p.master_node_id = 100;              // 0x64
  p.master_heartbeat_timeout = 0.3;    // 300 ms = 0x012C
  p.rpdo_deadline = 0.15;              // 150 ms = 0x0096
  p.abort_connection_option_code = 1;  // fault
  Rig r(p, std::make_shared<can::ScriptedBus>());
  r.startUp();
  for (const char* node : { "601", "602" })
  {
    const std::string n = node;
    // 0x1016:1 = (0x64 << 16) | 300: consumer heartbeat time for the master (CiA 301 7.5.2.33)
    EXPECT_LT(r.indexOf(n + "#231610012C016400"), r.all.size()) << n << ": 0x1016:1 not written";
    // 0x1400:5 = 150 ms: RPDO deadline, written while RPDO1 is invalid (before it is enabled)
    const std::size_t deadline = r.indexOf(n + "#2B00140596000000");
    const std::size_t rpdo_on = r.indexOf(n + "#230014010" + n.substr(2) + "020000");
    ASSERT_LT(deadline, r.all.size()) << n << ": 0x1400:5 not written";
    EXPECT_LT(deadline, rpdo_on) << n << ": deadline written before RPDO1 is valid";
    // 0x6007 = 1 (INTEGER16)
    EXPECT_LT(r.indexOf(n + "#2B07600001000000"), r.all.size()) << n << ": 0x6007 not written";
  }
  // and its heartbeat goes out with COB-ID 0x700 + 100
  bool seen = false;
  for (int i = 0; i < 10 && !seen; ++i)
  {
    r.driver->update(r.t);
    r.t += 0.02;
    for (const auto& f : r.bus->sent())
      seen = seen || f == "764#05";
    r.bus->clearSent();
  }
  EXPECT_TRUE(seen) << "no heartbeat 764#05 of master node 100";
}

TEST(DriverScripted, MasterHeartbeatIsPeriodicFromTheFirstCycle)
{
  Rig r;
  for (int i = 0; i < 100; ++i)  // 2 s: configuration, then running
    r.cycle();
  ASSERT_GE(r.heartbeats.size(), 30u);
  EXPECT_EQ(r.heartbeats.front(), 0.0) << "the master heartbeat starts with the first cycle";
  for (std::size_t i = 1; i < r.heartbeats.size(); ++i)
  {
    const double dt = r.heartbeats[i] - r.heartbeats[i - 1];
    EXPECT_GE(dt, 0.04 - 1e-9);
    EXPECT_LE(dt, r.params.master_heartbeat_period + r.params.control_period + 1e-9)
        << "gap at " << r.heartbeats[i];
  }
  EXPECT_EQ(r.driver->masterHeartbeats(), r.heartbeats.size());
}

TEST(DriverScripted, FaultWhileStandingStillIsLogged)
{
  Rig r;
  r.startUp();
  r.cycle();
  r.driver->takeEvents();
  ASSERT_FALSE(r.driver->motionAllowed()) << "standing still, no command";
  r.statusword[1] = 0x0218;             // fault
  r.bus->inject("081#1023010000000000"); // EMCY 0x2310
  r.cycle();
  const auto ev = r.driver->takeEvents();
  EXPECT_TRUE(hasEvent(ev, DriverStatus::kError, "left drive (node 1)", "0x2310 continuous over-current")) << dump(ev);
  // the same EMCY again within log_throttle is counted, not logged again
  r.bus->inject("081#1023010000000000");
  r.cycle();
  EXPECT_FALSE(hasEvent(r.driver->takeEvents(), DriverStatus::kError, "0x2310"));
  EXPECT_EQ(r.driver->drive(0).faults_total, 2u);
  for (int i = 0; i < 60; ++i)  // past log_throttle (1 s)
    r.cycle();
  r.bus->inject("081#1023010000000000");
  r.cycle();
  const auto later = r.driver->takeEvents();
  EXPECT_TRUE(hasEvent(later, DriverStatus::kError, "0x2310", "1 more like it")) << dump(later);
}

TEST(DriverScripted, FaultStateWithoutEmcyIsLoggedAndLatched)
{
  Rig r;
  r.startUp();
  r.cycle();
  r.driver->takeEvents();
  r.statusword[2] = 0x0218;  // right drive in fault, its EMCY lost
  r.cycle();
  r.cycle();
  const auto ev = r.driver->takeEvents();
  EXPECT_TRUE(hasEvent(ev, DriverStatus::kError, "right drive (node 2)", "without EMCY")) << dump(ev);
  EXPECT_EQ(r.driver->drive(1).faults_total, 1u);
}

TEST(DriverScripted, FaultClearedWithinOneReportPeriodIsStillReportedOnce)
{
  Rig r;
  r.startUp();
  r.enable();
  r.cycle();
  r.driver->acknowledgeReport();
  ASSERT_EQ(r.driver->status(r.t).level, DriverStatus::kOk) << r.driver->status(r.t).message;
  // a fault and its reset, both between two diagnostics reports
  r.statusword[1] = 0x0218;
  r.bus->inject("081#1023010000000000");
  r.cycle();
  r.statusword[1] = 0x0250;
  r.bus->inject("081#0000000000000000");  // error reset: "last EMCY" is now 0x0000
  for (int i = 0; i < 5; ++i)
    r.cycle();
  ASSERT_NE(r.driver->drive(0).lastEmcy().find("0x0000"), std::string::npos);
  DriverStatus st = r.driver->status(r.t);
  EXPECT_EQ(st.level, DriverStatus::kError) << "a fault seen since the last report must be reported";
  EXPECT_NE(st.message.find("0x2310"), std::string::npos) << st.message;
  bool counted = false;
  for (const auto& kv : st.values)
    counted = counted || (kv.first == "left faults since last report" && kv.second == "1");
  EXPECT_TRUE(counted);
  r.driver->acknowledgeReport();
  st = r.driver->status(r.t);
  EXPECT_NE(st.level, DriverStatus::kError) << "reported once, then cleared: " << st.message;
  for (const auto& kv : st.values)
  {
    if (kv.first == "left faults (total)")
    {
      EXPECT_EQ(kv.second, "1");
    }
  }
}

TEST(DriverScripted, DriveThatStopsOnItsOwnHoldsBothThenReEnables)
{
  Rig r;
  r.startUp();
  r.enable();
  for (int i = 0; i < 10; ++i)
  {
    r.driver->setCommand(0.5, 0.0, r.t);
    r.cycle();
  }
  ASSERT_TRUE(r.driver->motionAllowed());
  r.driver->takeEvents();
  // the left drive missed our heartbeat: EMCY 0x8130 and quick stop active (0x6007 = 3)
  r.bus->inject("081#3081110000000000");
  r.statusword[1] = 0x0217;
  const double stop_at = r.t;
  std::vector<std::string> s;
  for (int i = 0; i < 3; ++i)
  {
    r.driver->setCommand(0.5, 0.0, r.t);
    s = r.cycle();
  }
  EXPECT_FALSE(r.driver->motionAllowed());
  EXPECT_EQ(s[0], "201#020000000000");
  EXPECT_EQ(s[1], "202#020000000000") << "the other drive is stopped too";
  const auto ev = r.driver->takeEvents();
  EXPECT_TRUE(hasEvent(ev, DriverStatus::kError, "left drive (node 1)", "0x8130")) << dump(ev);
  EXPECT_TRUE(hasEvent(ev, DriverStatus::kError, "stopped on its own")) << dump(ev);
  EXPECT_EQ(r.driver->status(r.t).level, DriverStatus::kError);
  r.statusword[2] = 0x0217;
  // held for drive_stop_hold (0.5 s) although commands keep coming, then transition 16
  double enabled_at = -1.0;
  for (int i = 0; i < 50 && enabled_at < 0.0; ++i)
  {
    r.driver->setCommand(0.5, 0.0, r.t);
    const double t = r.t;
    s = r.cycle();
    if (s[0] == "201#0F0000000000")
      enabled_at = t;
  }
  ASSERT_GT(enabled_at, 0.0);
  EXPECT_GE(enabled_at - stop_at, r.params.drive_stop_hold - 1e-9);
  EXPECT_LE(enabled_at - stop_at, r.params.drive_stop_hold + 0.1);
}

namespace
{
/// A scripted bus whose receive path reports malformed datagrams, as the UDP gateway does.
struct MalformedBus : can::ScriptedBus
{
  std::size_t malformed{ 0 };
  std::string last;
  std::size_t malformedCount() const override { return malformed; }
  std::string lastMalformed() const override { return last; }
};
}  // namespace

TEST(DriverScripted, MalformedDatagramsAreShownAndLogged)
{
  auto bus = std::make_shared<MalformedBus>();
  Rig r(BaseDriverParams(), bus);
  r.startUp();
  r.cycle();
  r.driver->acknowledgeReport();
  r.driver->takeEvents();
  bus->malformed = 3;
  bus->last = "datagram length 7 is not a multiple of 13";
  r.cycle();
  const auto ev = r.driver->takeEvents();
  EXPECT_TRUE(hasEvent(ev, DriverStatus::kWarn, "3 malformed datagram(s)", "not a multiple of 13")) << dump(ev);
  DriverStatus st = r.driver->status(r.t);
  EXPECT_EQ(st.level, DriverStatus::kWarn) << st.message;
  EXPECT_NE(st.message.find("malformed"), std::string::npos) << st.message;
  bool count = false, reason = false;
  for (const auto& kv : st.values)
  {
    count = count || (kv.first == "malformed datagrams" && kv.second == "3");
    reason = reason || (kv.first == "last malformed" && kv.second.find("multiple of 13") != std::string::npos);
  }
  EXPECT_TRUE(count);
  EXPECT_TRUE(reason);
  r.driver->acknowledgeReport();
  EXPECT_EQ(r.driver->status(r.t).level, DriverStatus::kOk) << "shown until reported once";
  bus->malformed = 4;  // the next one within log_throttle: counted, not logged again
  r.cycle();
  EXPECT_FALSE(hasEvent(r.driver->takeEvents(), DriverStatus::kWarn, "malformed"));
}

TEST(DriverScripted, SupervisionParametersValidated)
{
  const auto rejects = [](const std::function<void(BaseDriverParams&)>& f, const std::string& key) {
    BaseDriverParams p;
    f(p);
    try
    {
      p.validate();
      ADD_FAILURE() << key << " accepted";
    }
    catch (const std::invalid_argument& e)
    {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  rejects([](BaseDriverParams& p) { p.master_node_id = 0; }, "master_node_id");
  rejects([](BaseDriverParams& p) { p.master_node_id = 1; }, "master_node_id");  // the left drive's id
  rejects([](BaseDriverParams& p) { p.master_heartbeat_period = std::nan(""); }, "master_heartbeat_period");
  rejects([](BaseDriverParams& p) { p.master_heartbeat_period = 0.001; }, "master_heartbeat_period");
  rejects([](BaseDriverParams& p) { p.master_heartbeat_timeout = 0.06; }, "master_heartbeat_timeout");
  rejects([](BaseDriverParams& p) { p.master_heartbeat_timeout = INFINITY; }, "master_heartbeat_timeout");
  rejects([](BaseDriverParams& p) { p.rpdo_deadline = 0.02; }, "rpdo_deadline");
  rejects([](BaseDriverParams& p) { p.abort_connection_option_code = 0; }, "abort_connection_option_code");
  rejects([](BaseDriverParams& p) { p.drive_stop_hold = -1.0; }, "drive_stop_hold");
  rejects([](BaseDriverParams& p) { p.log_throttle = std::nan(""); }, "log_throttle");
  EXPECT_NO_THROW(BaseDriverParams().validate());
}
