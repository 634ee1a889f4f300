// The real driver against the drive emulator over the in-process loopback bus, in simulated
// time: start-up, odometry, watchdog timing, heartbeat loss, drive reboot, faults, bus-off, e-stop.
#include <gtest/gtest.h>

#include <cmath>

#include "trolley_base_driver/base_driver.h"
#include "trolley_base_driver/drive_emulator.h"

using namespace trolley;
using namespace trolley::base_driver;

namespace
{
constexpr double kEmuDt = 0.01;  // emulator 100 Hz, driver 50 Hz

struct Sim
{
  std::shared_ptr<can::LoopbackBus> bus = can::LoopbackBus::create();
  BaseDriverParams params;
  std::unique_ptr<BaseDriver> driver;
  std::unique_ptr<DriveEmulator> emu;
  double t = 1.0;
  long k = 0;

  explicit Sim(const BaseDriverParams& p = BaseDriverParams()) : params(p)
  {
    EmulatedDriveParams l, r;
    l.node_id = p.left.node_id;
    l.polarity = p.left.polarity;
    r.name = "right";
    r.node_id = p.right.node_id;
    r.polarity = p.right.polarity;
    l.counts_per_rev = r.counts_per_rev = p.counts_per_rev;
    l.gear_ratio = r.gear_ratio = p.gear_ratio;
    emu = std::make_unique<DriveEmulator>(l, r, bus->endpoint("drives"));
    driver = std::make_unique<BaseDriver>(params, bus->endpoint("driver"));
  }

  /// Advances `seconds`; `cmd` (if set) is sent at 20 Hz.
  template <class F>
  void run(double seconds, F cmd)
  {
    const long n = std::lround(seconds / kEmuDt);
    for (long i = 0; i < n; ++i)
    {
      t += kEmuDt;
      ++k;
      emu->update(t);
      if (k % 5 == 0)
        cmd(t);
      if (k % 2 == 0)
        driver->update(t);
    }
  }
  void idle(double seconds)
  {
    run(seconds, [](double) {});
  }
  void drive(double seconds, double v, double w)
  {
    run(seconds, [&](double now) { driver->setCommand(v, w, now); });
  }
  double emuDistance() const
  {
    return params.wheel_radius * 0.5 * (emu->drive(0).wheelPosition() + emu->drive(1).wheelPosition());
  }
};
}  // namespace

TEST(DriverEmulator, StartsUpAndOdometryMatchesEncoders)
{
  Sim s;
  s.idle(1.0);
  ASSERT_EQ(s.driver->drive(0).phase(), DriveChannel::Phase::kRunning) << s.driver->drive(0).error();
  ASSERT_EQ(s.driver->drive(1).phase(), DriveChannel::Phase::kRunning);
  EXPECT_EQ(s.emu->drive(0).nmt(), canopen::NmtState::kOperational);
  EXPECT_EQ(s.driver->status(s.t).level, DriverStatus::kOk) << s.driver->status(s.t).message;
  s.drive(4.0, 0.5, 0.0);
  EXPECT_TRUE(s.driver->motionAllowed()) << s.driver->holdReason();
  EXPECT_EQ(s.emu->drive(0).state(), cia402::State::kOperationEnabled);
  EXPECT_NEAR(s.emu->drive(0).wheelVelocity(), 0.5 / s.params.wheel_radius, 0.05);
  EXPECT_NEAR(s.emu->drive(1).wheelVelocity(), 0.5 / s.params.wheel_radius, 0.05) << "right polarity handled";
  EXPECT_NEAR(s.driver->odometry().linear(), 0.5, 0.01);
  EXPECT_GT(s.driver->odometry().x(), 1.5);
  EXPECT_NEAR(s.driver->odometry().x(), s.emuDistance(), 0.02) << "odometry lags the encoders by one SYNC at most";
  EXPECT_NEAR(s.driver->odometry().y(), 0.0, 1e-6);
  // turn in place: yaw follows omega
  s.drive(2.0, 0.0, 0.5);
  EXPECT_GT(s.driver->odometry().yaw(), 0.6);
  EXPECT_NEAR(s.driver->odometry().angular(), 0.5, 0.02);
}

TEST(DriverEmulator, WatchdogStopsWheelsThenQuickStop)
{
  Sim s;
  s.idle(1.0);
  s.drive(2.0, 0.5, 0.0);
  const double last_cmd = s.t - std::fmod(s.k, 5) * kEmuDt;  // cmd at every 5th step
  s.idle(0.3);
  ASSERT_TRUE(s.driver->watchdogFired());
  EXPECT_GE(s.driver->watchdogFiredAt() - last_cmd, 0.25 - 1e-9);
  EXPECT_LE(s.driver->watchdogFiredAt() - last_cmd, 0.25 + s.params.control_period + 1e-9);
  s.idle(1.0);
  EXPECT_EQ(s.emu->drive(0).wheelVelocity(), 0.0);
  EXPECT_EQ(s.emu->drive(1).wheelVelocity(), 0.0);
  EXPECT_EQ(s.emu->drive(0).state(), cia402::State::kQuickStopActive);
  EXPECT_EQ(s.driver->status(s.t).level, DriverStatus::kOk);
  // a fresh command re-enables (transition 16) and moves again
  s.drive(1.0, 0.3, 0.0);
  EXPECT_EQ(s.emu->drive(0).state(), cia402::State::kOperationEnabled);
  EXPECT_GT(s.emu->drive(0).wheelVelocity(), 1.0);
}

TEST(DriverEmulator, HeartbeatLossStopsBothAndRecovers)
{
  Sim s;
  s.idle(1.0);
  s.drive(2.0, 0.5, 0.0);
  s.emu->drive(0).dropout(s.t, 1.0, false);  // left drive goes silent (cable glitch)
  const double lost_at = s.t;
  double stopped_at = -1.0;
  s.run(0.8, [&](double now) {
    s.driver->setCommand(0.5, 0.0, now);
    if (stopped_at < 0.0 && !s.driver->motionAllowed())
      stopped_at = now;
  });
  ASSERT_GT(stopped_at, 0.0);
  EXPECT_LE(stopped_at - lost_at, s.params.heartbeat_timeout + 0.1);
  const DriverStatus st = s.driver->status(s.t);
  EXPECT_EQ(st.level, DriverStatus::kError);
  EXPECT_TRUE(st.message.find("heartbeat lost") != std::string::npos ||
              st.message.find("feedback lost") != std::string::npos)
      << st.message;
  EXPECT_EQ(s.emu->drive(1).wheelVelocity(), 0.0) << "the healthy drive is quick-stopped too";
  EXPECT_EQ(s.emu->drive(1).state(), cia402::State::kQuickStopActive);
  // the left drive comes back: fresh commands re-enable both
  s.drive(2.0, 0.5, 0.0);
  EXPECT_TRUE(s.driver->motionAllowed()) << s.driver->holdReason();
  EXPECT_GT(s.emu->drive(1).wheelVelocity(), 1.0);
}

TEST(DriverEmulator, DriveRebootIsReconfigured)
{
  Sim s;
  s.idle(1.0);
  s.drive(1.0, 0.4, 0.0);
  const double x_before = s.driver->odometry().x();
  s.emu->drive(1).dropout(s.t, 0.5, true);  // power loss of the right drive
  s.drive(3.0, 0.4, 0.0);
  EXPECT_EQ(s.driver->drive(1).configAttempts(), 2);
  EXPECT_EQ(s.driver->drive(1).phase(), DriveChannel::Phase::kRunning);
  EXPECT_TRUE(s.driver->motionAllowed()) << s.driver->holdReason();
  EXPECT_GT(s.driver->odometry().x(), x_before) << "odometry continues";
  EXPECT_LT(s.driver->odometry().x(), x_before + 3.0 * 0.4 + 0.05) << "no jump from the encoder reset";
}

TEST(DriverEmulator, FaultIsResetWithBackoff)
{
  Sim s;
  s.idle(1.0);
  s.drive(1.0, 0.4, 0.0);
  s.emu->drive(0).injectFault(0x4310, s.t, s.emu->pending(), true);  // latched: resets fail
  s.drive(0.1, 0.4, 0.0);
  DriverStatus st = s.driver->status(s.t);
  EXPECT_EQ(st.level, DriverStatus::kError);
  EXPECT_NE(st.message.find("excess temperature (drive)"), std::string::npos) << st.message;
  s.drive(4.0, 0.4, 0.0);
  // resets at +0.5, +1.5, +3.5 s
  EXPECT_EQ(s.driver->drive(0).fault_resets, 3);
  EXPECT_EQ(s.emu->drive(1).wheelVelocity(), 0.0);
  s.emu->drive(0).clearLatch();
  s.drive(5.0, 0.4, 0.0);
  EXPECT_EQ(s.emu->drive(0).state(), cia402::State::kOperationEnabled);
  EXPECT_TRUE(s.driver->motionAllowed()) << s.driver->holdReason();
  EXPECT_NE(s.driver->drive(0).lastEmcy().find("0x0000"), std::string::npos) << "error reset EMCY seen";
}

TEST(DriverEmulator, BusOffRecoversWithoutRestart)
{
  Sim s;
  s.idle(1.0);
  s.drive(1.0, 0.4, 0.0);
  const double x_before = s.driver->odometry().x();
  s.bus->setFailed(true);
  s.drive(2.0, 0.4, 0.0);
  EXPECT_FALSE(s.driver->transportOpen());
  EXPECT_EQ(s.driver->status(s.t).level, DriverStatus::kError);
  EXPECT_NE(s.driver->status(s.t).message.find("transport down"), std::string::npos);
  s.bus->setFailed(false);
  s.drive(4.0, 0.4, 0.0);
  EXPECT_TRUE(s.driver->transportOpen());
  EXPECT_GE(s.driver->transportOpens(), 2);
  EXPECT_TRUE(s.driver->motionAllowed()) << s.driver->holdReason();
  EXPECT_GT(s.driver->odometry().x(), x_before + 0.1);
}

TEST(DriverEmulator, EStopAndCleanReEnable)
{
  Sim s;
  s.idle(1.0);
  s.drive(2.0, 0.5, 0.0);
  s.driver->setEStop(true, s.t);
  s.drive(1.0, 0.5, 0.0);  // commands are ignored while engaged
  EXPECT_EQ(s.emu->drive(0).wheelVelocity(), 0.0);
  EXPECT_EQ(s.emu->drive(0).state(), cia402::State::kQuickStopActive);
  EXPECT_EQ(s.driver->status(s.t).level, DriverStatus::kWarn);
  s.driver->setEStop(false, s.t);
  s.idle(0.5);
  EXPECT_EQ(s.emu->drive(0).wheelVelocity(), 0.0) << "no motion without a fresh command";
  s.drive(1.0, 0.5, 0.0);
  EXPECT_GT(s.emu->drive(0).wheelVelocity(), 1.0);
}

TEST(DriverEmulator, EventDrivenTpdosWithoutSync)
{
  BaseDriverParams p;
  p.use_sync = false;
  p.quick_stop_option_code = 2;
  Sim s(p);
  s.idle(1.0);
  s.drive(3.0, 0.5, 0.0);
  EXPECT_TRUE(s.driver->motionAllowed()) << s.driver->holdReason();
  EXPECT_NEAR(s.driver->odometry().x(), s.emuDistance(), 0.03);
  // option code 2: quick stop ends in switch on disabled; re-enable goes 2, 3, 4
  s.idle(1.5);
  EXPECT_EQ(s.emu->drive(0).state(), cia402::State::kSwitchOnDisabled);
  s.drive(1.0, 0.5, 0.0);
  EXPECT_EQ(s.emu->drive(0).state(), cia402::State::kOperationEnabled);
}

TEST(DriveEmulator, QuickStopsWhenTheMasterIsLost)
{
  Sim s;
  s.idle(1.0);
  s.drive(1.0, 0.5, 0.0);
  ASSERT_EQ(s.emu->drive(0).state(), cia402::State::kOperationEnabled);
  // the driver stops talking (crashed): no RPDOs for longer than rpdo_timeout
  for (int i = 0; i < 80; ++i)
  {
    s.t += kEmuDt;
    s.emu->update(s.t);
  }
  EXPECT_EQ(s.emu->drive(0).state(), cia402::State::kQuickStopActive);
  EXPECT_EQ(s.emu->drive(0).wheelVelocity(), 0.0) << "ramped down with the quick stop deceleration";
  // a restarted driver (NMT pre-operational + reconfiguration) gets it back
  s.driver = std::make_unique<BaseDriver>(s.params, s.bus->endpoint("driver2"));
  s.drive(2.0, 0.5, 0.0);
  EXPECT_TRUE(s.driver->motionAllowed()) << s.driver->holdReason();
  EXPECT_GT(s.emu->drive(0).wheelVelocity(), 1.0);
}

TEST(DriveEmulator, NmtPreOperationalWhileEnabledQuickStops)
{
  EmulatedDrive d{ EmulatedDriveParams{} };
  std::vector<can::Frame> tx;
  d.powerOn(0.0, tx);
  d.handle(canopen::makeNmt(canopen::NmtCommand::kStart, 1), 0.0, tx);
  for (uint16_t cw : { 0x06, 0x07, 0x0F })
  {
    can::Frame f(0x601, { 0x2B, 0x40, 0x60, 0x00, static_cast<uint8_t>(cw), 0, 0, 0 });  // SDO write 0x6040
    d.handle(f, 0.0, tx);
  }
  ASSERT_EQ(d.state(), cia402::State::kOperationEnabled);
  d.handle(canopen::makeNmt(canopen::NmtCommand::kPreOperational, 0), 0.01, tx);
  EXPECT_EQ(d.state(), cia402::State::kQuickStopActive);
  EXPECT_EQ(d.nmt(), canopen::NmtState::kPreOperational);
}
