// Issue 17, "the wheels keep driving when the driver dies": the drives supervise their master
// (CiA 301 consumer heartbeat 0x1016, RPDO deadline 0x1400:5) and take the CiA 402 abort
// connection action (0x6007 = 3, quick stop) on its loss.
//  - EmulatedDrive against a scripted master: each supervision alone stops a moving drive within
//    0.5 s of the master going silent, with the EMCY of CiA 301;
//  - the real driver and the emulator, over the loopback bus and over UDP on 127.0.0.1: the
//    driver is destroyed mid-motion and both wheels stop by themselves within 0.5 s.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>

#include "trolley_base_driver/base_driver.h"
#include "trolley_base_driver/drive_emulator.h"
#include "trolley_base_driver/socket_transports.h"

using namespace trolley;
using namespace trolley::base_driver;
using cia402::State;

namespace
{
constexpr double kStopWithin = 0.5;  ///< the requirement [s]
constexpr double kStep = 0.01;       ///< emulator step [s]

/// The master side of one drive, scripted frame by frame (no BaseDriver).
struct ScriptedMaster
{
  BaseDriverParams params;  // for the ramps the driver writes
  EmulatedDrive drive{ EmulatedDriveParams{} };
  std::vector<can::Frame> out;  // what the drive sent
  double t = 0.0;
  bool heartbeat = true;
  bool rpdo = true;
  uint16_t cw = 0x0F;
  int32_t target = 0;

  ScriptedMaster() { drive.powerOn(t, out); }

  void sdo(uint16_t index, uint8_t sub, uint8_t size, uint32_t value)
  {
    canopen::SdoRequest r;
    r.index = index;
    r.subindex = sub;
    r.size = size;
    r.value = value;
    std::vector<can::Frame> tx;
    drive.handle(canopen::encodeSdoRequest(1, r), t, tx);
    ASSERT_EQ(tx.size(), 1u);
    const canopen::SdoMessage m = canopen::decodeSdo(tx[0], true);
    ASSERT_EQ(m.kind, canopen::SdoMessage::Kind::kDownloadResponse)
        << std::hex << index << ":" << int(sub) << " refused: " << canopen::describeSdoAbort(m.value);
  }

  /// What the driver writes: ramps, quick stop option 6, then the supervision under test.
  void configure(uint16_t consumer_ms, uint16_t deadline_ms, int16_t option)
  {
    const double cpr = params.countsPerRadian();
    sdo(0x6083, 0, 4, static_cast<uint32_t>(std::lround(params.drive_acceleration * cpr)));
    sdo(0x6084, 0, 4, static_cast<uint32_t>(std::lround(params.drive_deceleration * cpr)));
    sdo(0x6085, 0, 4, static_cast<uint32_t>(std::lround(params.quick_stop_deceleration * cpr)));
    sdo(0x605A, 0, 2, 6);
    sdo(0x6060, 0, 1, 3);
    sdo(0x1016, 1, 4, canopen::heartbeatConsumerEntry(127, consumer_ms));
    sdo(0x1400, 5, 2, deadline_ms);
    sdo(0x6007, 0, 2, static_cast<uint16_t>(option));
    std::vector<can::Frame> tx;
    drive.handle(canopen::makeNmt(canopen::NmtCommand::kStart, 1), t, tx);
  }

  /// One 10 ms step; the master talks every 20 ms (RPDO, immediate type 255) and beats every 50 ms.
  void step()
  {
    const long k = std::lround(t / kStep);
    std::vector<can::Frame>& tx = out;
    if (heartbeat && k % 5 == 0)
      drive.handle(canopen::makeHeartbeat(127, canopen::NmtState::kOperational), t, tx);
    if (rpdo && k % 2 == 0)
    {
      can::Frame f(0x201, { 0, 0, 0, 0, 0, 0 });
      can::putU16(&f.data[0], cw);
      can::putU32(&f.data[2], static_cast<uint32_t>(target));
      drive.handle(f, t, tx);
    }
    drive.step(t, kStep, tx);
    t += kStep;
  }
  void run(double seconds)
  {
    for (long i = 0, n = std::lround(seconds / kStep); i < n; ++i)
      step();
  }

  /// Enables the drive at the driver's top speed (1 m/s on 0.085 m wheels: 11.8 rad/s).
  void enableAtTopSpeed()
  {
    target = static_cast<int32_t>(
        std::lround(params.max_linear_velocity / params.wheel_radius * params.countsPerRadian()));
    for (uint16_t c : { 0x06, 0x07, 0x0F })
    {
      cw = c;
      run(0.04);
    }
    run(1.0);
    ASSERT_EQ(drive.state(), State::kOperationEnabled);
    ASSERT_NEAR(drive.wheelVelocity(), params.max_linear_velocity / params.wheel_radius, 0.01);
  }

  /// Runs until the wheel stands still in Quick stop active; returns the time taken [s] (or 1e9).
  double timeToQuickStop(double limit = 3.0)
  {
    const double t0 = t;
    while (t - t0 < limit)
    {
      step();
      if (drive.wheelVelocity() == 0.0 && drive.state() == State::kQuickStopActive)
        return t - t0;
    }
    return 1e9;
  }

  bool sentEmcy(uint16_t code) const
  {
    for (const auto& f : out)
    {
      uint8_t node = 0;
      canopen::Emcy e;
      if (canopen::decodeEmcy(f, node, e) && e.code == code)
        return true;
    }
    return false;
  }
};
}  // namespace

TEST(MasterSupervision, UnconfiguredDriveKeepsDrivingWhenTheMasterGoesSilent)
{
  // What the issue saw: a drive left at its defaults (0x1016 = 0, 0x1400:5 = 0) never notices.
  ScriptedMaster m;
  m.configure(0, 0, cia402::kAbortQuickStop);
  m.enableAtTopSpeed();
  m.heartbeat = m.rpdo = false;
  m.run(5.0);
  EXPECT_EQ(m.drive.state(), State::kOperationEnabled);
  EXPECT_GT(m.drive.wheelVelocity(), 10.0) << "without supervision the wheel runs on";
}

TEST(MasterSupervision, HeartbeatConsumerQuickStopsWithinHalfASecond)
{
  ScriptedMaster m;
  m.configure(250, 0, cia402::kAbortQuickStop);  // consumer only
  m.enableAtTopSpeed();
  m.heartbeat = m.rpdo = false;  // the master dies
  const double t = m.timeToQuickStop();
  EXPECT_LE(t, kStopWithin) << "stopped after " << t << " s";
  EXPECT_GE(t, 0.25 - 0.05) << "not before the consumer time";
  RecordProperty("stop_after_heartbeat_loss_s", std::to_string(t));
  EXPECT_TRUE(m.sentEmcy(canopen::kEmcyHeartbeat)) << "EMCY 0x8130 heartbeat error";
  EXPECT_FALSE(m.sentEmcy(canopen::kEmcyRpdoTimeout)) << "deadline monitoring is off";
  EXPECT_EQ(m.drive.connectionAborts(), 1u);
  uint32_t reg = 0;
  ASSERT_TRUE(m.drive.read(0x1001, 0, reg));
  EXPECT_EQ(reg & 0x10u, 0x10u) << "error register: communication error";
  m.run(2.0);
  EXPECT_EQ(m.drive.state(), State::kQuickStopActive) << "stays stopped (option code 6)";
  EXPECT_EQ(m.drive.wheelVelocity(), 0.0);
}

TEST(MasterSupervision, RpdoDeadlineQuickStopsWithinHalfASecond)
{
  ScriptedMaster m;
  m.configure(0, 200, cia402::kAbortQuickStop);  // deadline only
  m.enableAtTopSpeed();
  m.heartbeat = m.rpdo = false;
  const double t = m.timeToQuickStop();
  EXPECT_LE(t, kStopWithin) << "stopped after " << t << " s";
  EXPECT_GE(t, 0.2 - 0.05);
  RecordProperty("stop_after_rpdo_loss_s", std::to_string(t));
  EXPECT_TRUE(m.sentEmcy(canopen::kEmcyRpdoTimeout)) << "EMCY 0x8250 RPDO timeout";
  EXPECT_FALSE(m.sentEmcy(canopen::kEmcyHeartbeat));
}

TEST(MasterSupervision, RpdoDeadlineAloneWhileTheHeartbeatGoesOn)
{
  ScriptedMaster m;
  m.configure(250, 200, cia402::kAbortQuickStop);
  m.enableAtTopSpeed();
  m.rpdo = false;  // control loop dead, heartbeat thread alive
  EXPECT_LE(m.timeToQuickStop(), kStopWithin);
  EXPECT_TRUE(m.sentEmcy(canopen::kEmcyRpdoTimeout));
  EXPECT_FALSE(m.sentEmcy(canopen::kEmcyHeartbeat));
}

TEST(MasterSupervision, HeartbeatLossWithRpdosStillArrivingStaysStoppedUntilTheMasterIsBack)
{
  ScriptedMaster m;
  m.configure(250, 200, cia402::kAbortQuickStop);
  m.enableAtTopSpeed();
  m.heartbeat = false;  // RPDOs with "enable operation" keep coming
  EXPECT_LE(m.timeToQuickStop(), kStopWithin);
  EXPECT_TRUE(m.sentEmcy(canopen::kEmcyHeartbeat));
  m.run(1.0);
  EXPECT_EQ(m.drive.state(), State::kQuickStopActive) << "a stale enable command must not restart the wheel";
  EXPECT_EQ(m.drive.wheelVelocity(), 0.0);
  m.out.clear();
  m.heartbeat = true;  // the master is back: error reset, then the enable command (transition 16) works
  m.run(0.3);
  EXPECT_TRUE(m.sentEmcy(canopen::kEmcyNoError));
  EXPECT_EQ(m.drive.state(), State::kOperationEnabled);
}

TEST(MasterSupervision, ConsumerIsArmedByTheFirstHeartbeatOnly)
{
  ScriptedMaster m;
  m.heartbeat = false;  // configured, but the master never sent a heartbeat
  m.configure(250, 0, cia402::kAbortQuickStop);
  m.enableAtTopSpeed();
  EXPECT_FALSE(m.sentEmcy(canopen::kEmcyHeartbeat)) << "CiA 301: monitoring starts with the first heartbeat";
  EXPECT_EQ(m.drive.state(), State::kOperationEnabled);
}

TEST(MasterSupervision, AbortConnectionOptionCodes)
{
  {
    ScriptedMaster m;
    m.configure(250, 0, cia402::kAbortFaultSignal);
    m.enableAtTopSpeed();
    m.heartbeat = m.rpdo = false;
    m.run(kStopWithin);
    EXPECT_EQ(m.drive.state(), State::kFault) << "1: fault signal (13, 14)";
    EXPECT_EQ(m.drive.wheelVelocity(), 0.0);
    uint32_t code = 0;
    ASSERT_TRUE(m.drive.read(0x603F, 0, code));
    EXPECT_EQ(code, canopen::kEmcyHeartbeat);
  }
  {
    ScriptedMaster m;
    m.configure(250, 0, cia402::kAbortDisableVoltage);
    m.enableAtTopSpeed();
    m.heartbeat = m.rpdo = false;
    m.run(kStopWithin);
    EXPECT_EQ(m.drive.state(), State::kSwitchOnDisabled) << "2: disable voltage (9)";
    EXPECT_EQ(m.drive.wheelVelocity(), 0.0);
  }
  {
    ScriptedMaster m;  // out of range values are refused by SDO abort
    canopen::SdoRequest r;
    r.index = 0x6007;
    r.size = 2;
    r.value = 7;
    std::vector<can::Frame> tx;
    m.drive.handle(canopen::encodeSdoRequest(1, r), 0.0, tx);
    ASSERT_EQ(tx.size(), 1u);
    EXPECT_EQ(canopen::decodeSdo(tx[0], true).kind, canopen::SdoMessage::Kind::kAbort);
  }
}

// ---- the real driver, killed mid-motion -------------------------------------------------------

namespace
{
EmulatedDriveParams emulated(const BaseDriverParams& p, const DriveParams& d)
{
  EmulatedDriveParams e;
  e.name = d.name;
  e.node_id = d.node_id;
  e.polarity = d.polarity;
  e.counts_per_rev = p.counts_per_rev;
  e.gear_ratio = p.gear_ratio;
  return e;
}

/// Driver (50 Hz) and emulator (100 Hz) on simulated time over any pair of transports.
struct Rig
{
  BaseDriverParams params;
  std::unique_ptr<BaseDriver> driver;
  std::unique_ptr<DriveEmulator> emu;
  double t = 1.0;
  long k = 0;

  Rig(std::shared_ptr<can::Transport> driver_side, std::shared_ptr<can::Transport> drive_side)
  {
    emu = std::make_unique<DriveEmulator>(emulated(params, params.left), emulated(params, params.right),
                                          std::move(drive_side));
    driver = std::make_unique<BaseDriver>(params, std::move(driver_side));
  }
  void step(bool command, double v)
  {
    t += kStep;
    ++k;
    emu->update(t);
    if (driver && command && k % 5 == 0)
      driver->setCommand(v, 0.0, t);
    if (driver && k % 2 == 0)
      driver->update(t);
  }
  void run(double seconds, bool command, double v = 0.0)
  {
    for (long i = 0, n = std::lround(seconds / kStep); i < n; ++i)
      step(command, v);
  }
  bool stopped() const
  {
    return emu->drive(0).wheelVelocity() == 0.0 && emu->drive(1).wheelVelocity() == 0.0 &&
           emu->drive(0).state() == State::kQuickStopActive && emu->drive(1).state() == State::kQuickStopActive;
  }
  /// Drives at the top speed, destroys the driver (no goodbye frame: a crash), returns the time
  /// until both wheels stand still [s].
  double killMidMotion()
  {
    run(1.5, false);
    run(3.0, true, params.max_linear_velocity);
    EXPECT_TRUE(driver->motionAllowed()) << driver->holdReason();
    EXPECT_GT(std::fabs(emu->drive(0).wheelVelocity()), 11.0);
    EXPECT_GT(std::fabs(emu->drive(1).wheelVelocity()), 11.0);
    driver.reset();  // the driver dies
    const double t0 = t;
    while (t - t0 < 3.0 && !stopped())
      step(false, 0.0);
    return t - t0;
  }
};
}  // namespace

TEST(DriverKilled, WheelsStopByThemselvesWithinHalfASecondOnTheLoopbackBus)
{
  auto bus = can::LoopbackBus::create();
  Rig r(bus->endpoint("driver"), bus->endpoint("drives"));
  const double t = r.killMidMotion();
  EXPECT_LE(t, kStopWithin) << "wheels stopped " << t << " s after the driver died";
  for (int i = 0; i < 2; ++i)
  {
    const auto& log = r.emu->drive(i).emcyLog();
    EXPECT_TRUE(std::find(log.begin(), log.end(), canopen::kEmcyRpdoTimeout) != log.end() ||
                std::find(log.begin(), log.end(), canopen::kEmcyHeartbeat) != log.end());
  }
  r.run(2.0, false);
  EXPECT_TRUE(r.stopped()) << "and they stay stopped";
  RecordProperty("stop_after_driver_death_s", std::to_string(t));
}

TEST(DriverKilled, WheelsStopByThemselvesWithinHalfASecondOverUdp)
{
  const uint16_t base = static_cast<uint16_t>(30000 + (getpid() % 4000) * 2);
  // only the driver holds its socket: destroying it closes the socket, as a dying process does
  Rig r(std::make_shared<can::UdpGatewayTransport>("127.0.0.1", base, "127.0.0.1", static_cast<uint16_t>(base + 1)),
        std::make_shared<can::UdpGatewayTransport>("127.0.0.1", static_cast<uint16_t>(base + 1), "127.0.0.1", base));
  const double t = r.killMidMotion();
  EXPECT_LE(t, kStopWithin) << "wheels stopped " << t << " s after the driver died";
  RecordProperty("stop_after_driver_death_udp_s", std::to_string(t));
}

TEST(DriverKilled, ARestartedDriverGetsTheWheelsBack)
{
  auto bus = can::LoopbackBus::create();
  Rig r(bus->endpoint("driver"), bus->endpoint("drives"));
  r.killMidMotion();
  r.driver = std::make_unique<BaseDriver>(r.params, bus->endpoint("driver2"));
  r.run(2.0, true, 0.5);
  EXPECT_TRUE(r.driver->motionAllowed()) << r.driver->holdReason();
  EXPECT_GT(r.emu->drive(0).wheelVelocity(), 5.0);
}

// The two-machine test bed's follower reboot (issue 21): the follower's driver was killed at speed
// and restarted with every cmd_vel 0, and its wheels then ran at about 0.5 m/s for half a second.
// A restarted driver must never move the wheels before it is commanded to.
TEST(DriverKilled, ARestartedDriverDoesNotMoveTheWheelsUntilCommanded)
{
  for (const bool commanded_zero : { false, true })
  {
    auto bus = can::LoopbackBus::create();
    Rig r(bus->endpoint("driver"), bus->endpoint("drives"));
    r.killMidMotion();
    r.run(1.0, false);  // down for a while, as a rebooting computer is
    r.driver = std::make_unique<BaseDriver>(r.params, bus->endpoint("driver2"));
    double peak = 0.0;
    for (long i = 0, n = std::lround(3.0 / kStep); i < n; ++i)
    {
      r.step(commanded_zero, 0.0);
      peak = std::max({ peak, std::fabs(r.emu->drive(0).wheelVelocity()), std::fabs(r.emu->drive(1).wheelVelocity()) });
    }
    EXPECT_EQ(peak, 0.0) << (commanded_zero ? "cmd_vel 0" : "no cmd_vel") << ": the wheels turned at up to " << peak
                         << " rad/s after the restart";
    if (commanded_zero)
    {
      EXPECT_TRUE(r.driver->motionAllowed()) << r.driver->holdReason();
    }
  }
}
