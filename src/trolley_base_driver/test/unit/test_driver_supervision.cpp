// The driver against a scripted bus (issue 17): the drives supervise the master (heartbeat, RPDO
// deadline, abort connection); faults and malformed datagrams are never silent.
#include <gtest/gtest.h>

#include "scripted_rig.h"

using namespace trolley;
using namespace trolley::base_driver;
using scripted_rig::Rig;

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
    EXPECT_LE(dt, r.params.master_heartbeat_period + r.params.control_period + 1e-9) << "gap at " << r.heartbeats[i];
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
  r.statusword[1] = 0x0218;               // fault
  r.bus->inject("081#1023010000000000");  // EMCY 0x2310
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
