// Fault injection of the drive emulator (the reliability campaign's CAN faults): the request
// grammar, and the outcome of each fault with the real driver on the loopback bus, in simulated
// time. The outcomes asserted here are the ones src/trolley_base_driver/README.md promises.
#include <gtest/gtest.h>

#include <cmath>

#include "trolley_base_driver/base_driver.h"
#include "trolley_base_driver/drive_emulator.h"
#include "trolley_base_driver/fault_injection.h"

using namespace trolley;
using namespace trolley::base_driver;
using Kind = FaultRequest::Kind;

// ---- grammar ----------------------------------------------------------------------------------

namespace
{
FaultRequest parsed(const std::string& text)
{
  FaultRequest r;
  std::string err;
  EXPECT_TRUE(parseFaultRequest(text, r, err)) << text << ": " << err;
  return r;
}

std::string rejected(const std::string& text)
{
  FaultRequest r;
  r.code = 0x1234;
  std::string err;
  EXPECT_FALSE(parseFaultRequest(text, r, err)) << text << " accepted";
  EXPECT_EQ(r.code, 0x1234) << "output untouched on error";
  return err;
}
}  // namespace

TEST(FaultGrammar, ParsesEveryKind)
{
  FaultRequest r = parsed("can_loss fraction=0.3 duration=2.0");
  EXPECT_EQ(r.kind, Kind::kCanLoss);
  EXPECT_DOUBLE_EQ(r.fraction, 0.3);
  EXPECT_DOUBLE_EQ(r.duration, 2.0);
  r = parsed("  latency   duration=2 delay=0.05 ");  // any order, any blanks
  EXPECT_EQ(r.kind, Kind::kLatency);
  EXPECT_DOUBLE_EQ(r.delay, 0.05);
  EXPECT_DOUBLE_EQ(r.duration, 2.0);
  r = parsed("emcy code=0x2310");
  EXPECT_EQ(r.kind, Kind::kEmcy);
  EXPECT_EQ(r.code, 0x2310);
  EXPECT_EQ(r.drive, 0) << "default drive: left";
  EXPECT_EQ(r.duration, 0.0) << "not latched by default";
  r = parsed("emcy code=8977 drive=right duration=3");
  EXPECT_EQ(r.code, 8977);
  EXPECT_EQ(r.drive, 1);
  EXPECT_DOUBLE_EQ(r.duration, 3.0);
  r = parsed("heartbeat_loss duration=1.5 drive=both");
  EXPECT_EQ(r.kind, Kind::kHeartbeatLoss);
  EXPECT_EQ(r.drive, -1);
  EXPECT_EQ(parsed("dropout duration=1").kind, Kind::kDropout);
  EXPECT_EQ(parsed("powerloss duration=0.5 drive=right").kind, Kind::kPowerLoss);
}

TEST(FaultGrammar, AcceptsTheLegacyInjectForms)
{
  FaultRequest r = parsed("fault right 0x4310");
  EXPECT_EQ(r.kind, Kind::kEmcy);
  EXPECT_EQ(r.drive, 1);
  EXPECT_EQ(r.code, 0x4310);
  r = parsed("dropout left 1.0");
  EXPECT_EQ(r.kind, Kind::kDropout);
  EXPECT_DOUBLE_EQ(r.duration, 1.0);
  EXPECT_EQ(parsed("powerloss left 0.5").kind, Kind::kPowerLoss);
}

TEST(FaultGrammar, DescribeIsCanonicalAndParsesBack)
{
  for (const char* text : { "can_loss fraction=0.3 duration=2", "latency delay=0.05 duration=2",
                            "emcy code=0x2310 drive=left", "emcy code=0x4310 drive=both duration=3",
                            "heartbeat_loss duration=1.5 drive=left", "powerloss duration=0.5 drive=right" })
  {
    EXPECT_EQ(describe(parsed(text)), text);
    EXPECT_EQ(describe(parsed(describe(parsed(text)))), text);
  }
}

TEST(FaultGrammar, RejectsMalformedRequestsNamingTheProblem)
{
  EXPECT_NE(rejected("").find("empty"), std::string::npos);
  EXPECT_NE(rejected("meteor size=3").find("unknown fault kind 'meteor'"), std::string::npos);
  EXPECT_NE(rejected("can_loss fraction=0.3").find("missing 'duration='"), std::string::npos);
  EXPECT_NE(rejected("can_loss fraction=1.5 duration=1").find("fraction"), std::string::npos);
  EXPECT_NE(rejected("can_loss fraction=0 duration=1").find("(0, 1]"), std::string::npos);
  EXPECT_NE(rejected("can_loss fraction=abc duration=1").find("bad value 'abc'"), std::string::npos);
  EXPECT_NE(rejected("can_loss fraction=nan duration=1").find("bad value 'nan'"), std::string::npos);
  EXPECT_NE(rejected("latency delay=0.05 duration=-1").find("duration"), std::string::npos);
  EXPECT_NE(rejected("latency delay=0.05 duration=inf").find("duration"), std::string::npos);
  EXPECT_NE(rejected("latency delay=9 duration=1").find("delay"), std::string::npos);
  EXPECT_NE(rejected("latency delay=0.05 duration=1s").find("bad value '1s'"), std::string::npos);
  EXPECT_NE(rejected("emcy code=0").find("0x0001..0xFFFF"), std::string::npos);
  EXPECT_NE(rejected("emcy code=0x10000").find("0x0001..0xFFFF"), std::string::npos);
  EXPECT_NE(rejected("emcy code=-5").find("code"), std::string::npos);
  EXPECT_NE(rejected("emcy code=0x2310 drive=middle").find("left, right or both"), std::string::npos);
  EXPECT_NE(rejected("emcy code=0x2310 code=0x2320").find("given twice"), std::string::npos);
  EXPECT_NE(rejected("heartbeat_loss duration=1 fraction=0.5").find("'fraction' is not a key of heartbeat_loss"),
            std::string::npos);
  EXPECT_NE(rejected("heartbeat_loss 1.5").find("not key=value"), std::string::npos);
  EXPECT_NE(rejected("heartbeat_loss duration=").find("not key=value"), std::string::npos);
  EXPECT_NE(rejected("fault left zz").find("bad value 'zz'"), std::string::npos) << "legacy form validated too";
  // every error shows the grammar
  EXPECT_NE(rejected("meteor").find("can_loss fraction=F duration=S"), std::string::npos);
}

// ---- outcomes with the real driver --------------------------------------------------------------

namespace
{
constexpr double kStep = 0.01;

struct Sim
{
  std::shared_ptr<can::LoopbackBus> bus = can::LoopbackBus::create();
  BaseDriverParams params;
  std::unique_ptr<BaseDriver> driver;
  std::unique_ptr<DriveEmulator> emu;
  std::vector<DriverEvent> events;
  double t = 1.0;
  long k = 0;
  int hold_cycles = 0;          // driver cycles with motion not allowed while commanded
  double first_hold = -1.0;     // first such time
  double wheel_stopped = -1.0;  // first time both emulated wheels stood still

  explicit Sim(unsigned seed = 1)
  {
    EmulatedDriveParams l, r;
    l.node_id = params.left.node_id;
    l.polarity = params.left.polarity;
    r.name = "right";
    r.node_id = params.right.node_id;
    r.polarity = params.right.polarity;
    emu = std::make_unique<DriveEmulator>(l, r, bus->endpoint("drives"), 0.0, seed);
    driver = std::make_unique<BaseDriver>(params, bus->endpoint("driver"));
    run(1.5, 0.0, false);
    run(2.0, 0.5, true);
    EXPECT_TRUE(driver->motionAllowed()) << driver->holdReason();
    reset();
  }
  void reset()
  {
    hold_cycles = 0;
    first_hold = wheel_stopped = -1.0;
    events.clear();
    driver->takeEvents();
  }
  void run(double seconds, double v, bool command = true)
  {
    for (long i = 0, n = std::lround(seconds / kStep); i < n; ++i)
    {
      t += kStep;
      ++k;
      emu->update(t);
      if (command && k % 5 == 0)
        driver->setCommand(v, 0.0, t);
      if (k % 2 == 0)
      {
        driver->update(t);
        for (auto& e : driver->takeEvents())
          events.push_back(e);
        if (command && !driver->motionAllowed())
        {
          ++hold_cycles;
          if (first_hold < 0.0)
            first_hold = t;
        }
      }
      if (wheel_stopped < 0.0 && emu->drive(0).wheelVelocity() == 0.0 && emu->drive(1).wheelVelocity() == 0.0)
        wheel_stopped = t;
    }
  }
  void inject(const std::string& text)
  {
    FaultRequest r;
    std::string err;
    ASSERT_TRUE(parseFaultRequest(text, r, err)) << err;
    emu->inject(r, t);
  }
  bool logged(DriverStatus::Level level, const std::string& a, const std::string& b = "") const
  {
    for (const auto& e : events)
      if (e.level == level && e.text.find(a) != std::string::npos && e.text.find(b) != std::string::npos)
        return true;
    return false;
  }
  std::string dump() const
  {
    std::string s;
    for (const auto& e : events)
      s += "[" + std::to_string(e.level) + "] " + e.text + "\n";
    return s;
  }
  bool moving() const { return driver->motionAllowed() && emu->drive(0).wheelVelocity() > 5.0; }
};
}  // namespace

TEST(FaultOutcome, ShortTotalCanLossRidesThrough)
{
  Sim s;
  s.inject("can_loss fraction=1.0 duration=0.1");
  s.run(1.0, 0.5);
  EXPECT_EQ(s.hold_cycles, 0) << "held from " << s.first_hold << "\n" << s.dump();
  EXPECT_FALSE(s.logged(DriverStatus::kError, "")) << s.dump();
  EXPECT_GT(s.emu->framesDropped(), 10u);
  EXPECT_TRUE(s.moving());
  EXPECT_TRUE(s.logged(DriverStatus::kWarn, "wheel feedback late", "lost or delayed")) << s.dump();
}

TEST(FaultOutcome, PartialCanLossIsLoggedAndRidesThrough)
{
  Sim s;
  s.run(2.0, 0.5);
  EXPECT_FALSE(s.logged(DriverStatus::kWarn, "wheel feedback late")) << "nothing lost yet\n" << s.dump();
  s.inject("can_loss fraction=0.5 duration=2.0");
  s.run(2.5, 0.5);
  EXPECT_TRUE(s.logged(DriverStatus::kWarn, "wheel feedback late")) << s.dump();
  EXPECT_GT(s.emu->framesDropped(), 10u);
  EXPECT_TRUE(s.moving()) << s.driver->holdReason() << "\n" << s.dump();
}

TEST(FaultOutcome, LongTotalCanLossStopsEverythingThenRecovers)
{
  Sim s;
  const double t0 = s.t;
  s.inject("can_loss fraction=1.0 duration=1.0");
  s.run(1.0, 0.5);
  ASSERT_GT(s.first_hold, 0.0);
  EXPECT_LE(s.first_hold - t0, s.params.feedback_timeout + 0.05) << "driver: PDO feedback lost";
  ASSERT_GT(s.wheel_stopped, 0.0);
  EXPECT_LE(s.wheel_stopped - t0, 0.5) << "the drives stop by themselves (they cannot hear the driver)";
  EXPECT_TRUE(s.logged(DriverStatus::kError, "holding both drives", "lost")) << s.dump();
  s.run(2.0, 0.5);
  EXPECT_TRUE(s.moving()) << s.driver->holdReason() << "\n" << s.dump();
}

TEST(FaultOutcome, LatencySpikeBelowTheTimeoutsRidesThrough)
{
  Sim s;
  s.inject("latency delay=0.05 duration=2.0");
  s.run(2.5, 0.5);
  EXPECT_EQ(s.hold_cycles, 0) << s.dump();
  EXPECT_GT(s.emu->framesDelayed(), 100u);
  EXPECT_TRUE(s.moving());
}

TEST(FaultOutcome, LatencySpikeOfSeveralCyclesIsLoggedAndRidesThrough)
{
  // The soak's latency fault (20-80 ms each way): at its onset the samples stop for the round trip (the
  // delayed SYNC, then the delayed TPDOs), longer than 2.5 control periods, so the driver says so; the
  // robot keeps driving.
  for (const char* fault :
       { "latency delay=0.02 duration=2.0", "latency delay=0.05 duration=2.0", "latency delay=0.08 duration=2.0" })
  {
    Sim s;
    s.run(1.0, 0.5);
    s.inject(fault);
    s.run(2.5, 0.5);
    EXPECT_TRUE(s.logged(DriverStatus::kWarn, "wheel feedback late")) << fault << "\n" << s.dump();
    EXPECT_EQ(s.hold_cycles, 0) << fault << "\n" << s.dump();
    EXPECT_TRUE(s.moving()) << fault;
  }
}

TEST(FaultOutcome, LatencySpikeBeyondTheTimeoutsStopsThenRecovers)
{
  Sim s;
  s.inject("latency delay=0.5 duration=1.0");
  s.run(1.0, 0.5);
  EXPECT_GT(s.hold_cycles, 0);
  EXPECT_GT(s.wheel_stopped, 0.0);
  EXPECT_TRUE(s.logged(DriverStatus::kError, "holding both drives")) << s.dump();
  s.run(3.0, 0.5);
  EXPECT_TRUE(s.moving()) << s.driver->holdReason() << "\n" << s.dump();
}

TEST(FaultOutcome, DriveEmcyIsReportedHeldAndReset)
{
  Sim s;
  const double t0 = s.t;
  s.inject("emcy code=0x2310");
  s.run(0.1, 0.5);
  EXPECT_TRUE(s.logged(DriverStatus::kError, "left drive (node 1) EMCY 0x2310", "over-current")) << s.dump();
  EXPECT_FALSE(s.driver->motionAllowed());
  EXPECT_EQ(s.driver->status(s.t).level, DriverStatus::kError);
  s.run(0.4, 0.5);
  EXPECT_EQ(s.emu->drive(1).wheelVelocity(), 0.0) << "the healthy drive holds too";
  s.run(1.5, 0.5);
  EXPECT_EQ(s.driver->drive(0).fault_resets, 1) << "first reset after fault_reset_backoff";
  EXPECT_TRUE(s.moving()) << s.driver->holdReason();
  EXPECT_LT(s.first_hold - t0, 0.05);
}

TEST(FaultOutcome, LatchedEmcyHoldsForItsDuration)
{
  Sim s;
  const double t0 = s.t;
  s.inject("emcy code=0x4310 drive=right duration=3");
  s.run(2.9, 0.5);
  EXPECT_FALSE(s.driver->motionAllowed()) << "resets fail while latched";
  EXPECT_GE(s.driver->drive(1).fault_resets, 2);
  s.run(6.0, 0.5);
  EXPECT_TRUE(s.moving()) << s.driver->holdReason();
  EXPECT_GT(s.t - t0, 3.0);
}

TEST(FaultOutcome, ShortHeartbeatLossRidesThrough)
{
  Sim s;
  s.inject("heartbeat_loss duration=0.2");
  s.run(1.0, 0.5);
  EXPECT_EQ(s.hold_cycles, 0) << s.dump();
  EXPECT_TRUE(s.moving());
}

TEST(FaultOutcome, HeartbeatLossStopsBothWithErrorThenRecovers)
{
  Sim s;
  const double t0 = s.t;
  s.inject("heartbeat_loss duration=1.5");
  s.run(1.0, 0.5);
  ASSERT_GT(s.first_hold, 0.0);
  EXPECT_LE(s.first_hold - t0, s.params.heartbeat_timeout + s.params.heartbeat_period + 0.03);
  EXPECT_GE(s.first_hold - t0, s.params.heartbeat_timeout - s.params.heartbeat_period - 0.01)
      << "not before the last heartbeat + heartbeat_timeout";
  EXPECT_TRUE(s.logged(DriverStatus::kError, "left drive (node 1) heartbeat lost")) << s.dump();
  EXPECT_EQ(s.emu->drive(1).wheelVelocity(), 0.0) << "both stopped";
  EXPECT_EQ(s.emu->drive(0).wheelVelocity(), 0.0);
  s.run(1.5, 0.5);
  EXPECT_TRUE(s.moving()) << s.driver->holdReason() << "\n" << s.dump();
  EXPECT_TRUE(s.logged(DriverStatus::kOk, "drives available again")) << s.dump();
}

TEST(FaultOutcome, CutOffDriveStopsItselfAndTheDriverHoldsTheOther)
{
  Sim s;
  const double t0 = s.t;
  s.inject("dropout duration=1.0 drive=left");  // cable glitch: the drive runs on, deaf and mute
  s.run(0.5, 0.5);
  EXPECT_EQ(s.emu->drive(0).wheelVelocity(), 0.0) << "the cut-off drive misses the driver and quick-stops";
  EXPECT_EQ(s.emu->drive(0).state(), cia402::State::kQuickStopActive);
  EXPECT_EQ(s.emu->drive(1).wheelVelocity(), 0.0) << "the driver holds the other one";
  EXPECT_LE(s.wheel_stopped - t0, 0.5);
  EXPECT_TRUE(s.logged(DriverStatus::kError, "left drive (node 1)")) << s.dump();
  s.run(2.5, 0.5);
  EXPECT_TRUE(s.moving()) << s.driver->holdReason() << "\n" << s.dump();
}
