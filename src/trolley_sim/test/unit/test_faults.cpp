// Scenario faults of the fault campaign (issue 17): each does what the campaign asks for its
// duration and nothing outside it, and is announced by a FAULT_INJECTED event at its start and end.
#include <gtest/gtest.h>

#include <cmath>

#include "test_helpers.h"

using namespace trolley_sim;

namespace
{
constexpr double kTimeTolerance = 1e-6;  ///< event times are multiples of dt [s]

Fault fault(Fault::Type type, const std::string& robot, double time, double duration)
{
  Fault f;
  f.type = type;
  f.robot = robot;
  f.time = time;
  f.duration = duration;
  return f;
}

Simulator makeSim(const Fault& f)
{
  Scenario s = test::scenarioAt(10, 10, 0);
  s.faults.push_back(f);
  return Simulator(test::idealParams(), trolley::AssemblyParams(), s, World(test::room(20, 20), 2.0));
}

/// Steps until sim time t [s], collecting the FAULT_INJECTED events.
void runUntil(Simulator& sim, double t, std::vector<Event>& faults)
{
  while (sim.time() < t - 1e-9)
  {
    sim.step();
    for (const Event& e : sim.takeEvents())
      if (e.type == Event::Type::FaultInjected)
        faults.push_back(e);
  }
}

/// The start and end events of one fault: times, robot, type, duration in the description.
void expectAnnounced(const std::vector<Event>& ev, const std::string& type, const std::string& robot, double start,
                     double duration)
{
  ASSERT_EQ(ev.size(), 2u) << type;
  EXPECT_NEAR(ev[0].time, start, kTimeTolerance);
  EXPECT_NEAR(ev[1].time, start + duration, kTimeTolerance);
  for (const Event& e : ev)
  {
    EXPECT_EQ(e.body_a, robot);
    EXPECT_EQ(e.body_b, type);
    EXPECT_DOUBLE_EQ(e.value, duration);
    EXPECT_NE(e.description.find(type), std::string::npos) << e.description;
    EXPECT_NE(e.description.find(robot), std::string::npos) << e.description;
  }
  std::ostringstream d;
  d << duration << " s";
  EXPECT_EQ(ev[0].description.rfind("fault start: " + type + " on " + robot + " for " + d.str(), 0), 0u)
      << ev[0].description;
  EXPECT_EQ(ev[1].description, "fault end: " + type + " on " + robot + " after " + d.str());
}

int markerReturns(const std::vector<LidarPoint>& pts)
{
  int n = 0;
  for (const LidarPoint& p : pts)
    n += p.material == Material::Marker || p.intensity > 1000.0f;
  return n;
}
}  // namespace

TEST(Faults, LocalizationDropoutSilencesOneRobotFor2s)
{
  Simulator sim = makeSim(fault(Fault::Type::LocalizationDropout, "leader", 1.0, 2.0));
  std::vector<Event> ev;
  Pose2 q;
  runUntil(sim, 0.99, ev);
  EXPECT_TRUE(sim.localize(RobotId::Leader, q));
  runUntil(sim, 1.0, ev);
  EXPECT_FALSE(sim.localize(RobotId::Leader, q));
  EXPECT_TRUE(sim.localize(RobotId::Follower, q));  // the other robot is not affected
  runUntil(sim, 2.99, ev);
  EXPECT_FALSE(sim.localize(RobotId::Leader, q));
  runUntil(sim, 3.0, ev);
  EXPECT_TRUE(sim.localize(RobotId::Leader, q));
  runUntil(sim, 5.0, ev);
  expectAnnounced(ev, "localization_dropout", "leader", 1.0, 2.0);
}

TEST(Faults, LocalizationJumpOffsetsOneRobotBy0p5m)
{
  Fault f = fault(Fault::Type::LocalizationJump, "follower", 1.0, 2.0);
  f.dx = 0.5;
  Simulator sim = makeSim(f);
  std::vector<Event> ev;
  Pose2 q;
  auto offset = [&](RobotId id) {
    EXPECT_TRUE(sim.localize(id, q));
    return std::hypot(q.x - sim.robot(id).pose.x, q.y - sim.robot(id).pose.y);
  };
  runUntil(sim, 0.99, ev);
  EXPECT_NEAR(offset(RobotId::Follower), 0.0, 1e-12);
  runUntil(sim, 1.0, ev);
  EXPECT_NEAR(offset(RobotId::Follower), 0.5, 1e-12);
  EXPECT_NEAR(q.x - sim.robot(RobotId::Follower).pose.x, 0.5, 1e-12);  // along +x of the map
  EXPECT_NEAR(offset(RobotId::Leader), 0.0, 1e-12);
  runUntil(sim, 2.99, ev);
  EXPECT_NEAR(offset(RobotId::Follower), 0.5, 1e-12);
  runUntil(sim, 3.0, ev);
  EXPECT_NEAR(offset(RobotId::Follower), 0.0, 1e-12);
  runUntil(sim, 4.0, ev);
  expectAnnounced(ev, "localization_jump", "follower", 1.0, 2.0);
  EXPECT_NE(ev[0].description.find("dx 0.5 m"), std::string::npos) << ev[0].description;
}

TEST(Faults, MarkerOcclusionHidesTheLeadersMarkerFromTheFollowerFor3s)
{
  Simulator sim = makeSim(fault(Fault::Type::MarkerOcclusion, "follower", 1.0, 3.0));
  std::vector<Event> ev;
  std::vector<LidarPoint> pts;
  runUntil(sim, 0.99, ev);
  ASSERT_TRUE(sim.scan(RobotId::Follower, pts));
  const std::size_t visible_points = pts.size();
  ASSERT_GT(markerReturns(pts), 20);
  runUntil(sim, 1.0, ev);
  ASSERT_TRUE(sim.scan(RobotId::Follower, pts));  // the LiDAR works ...
  EXPECT_EQ(markerReturns(pts), 0);               // ... but no marker return
  EXPECT_GT(pts.size(), visible_points / 2);      // the rest of the scene is still there
  for (const LidarPoint& p : pts)
    ASSERT_LT(p.intensity, 1000.0f);  // no retro-reflective intensity anywhere
  runUntil(sim, 3.99, ev);
  ASSERT_TRUE(sim.scan(RobotId::Follower, pts));
  EXPECT_EQ(markerReturns(pts), 0);
  runUntil(sim, 4.0, ev);
  ASSERT_TRUE(sim.scan(RobotId::Follower, pts));
  EXPECT_GT(markerReturns(pts), 20);
  runUntil(sim, 5.0, ev);
  expectAnnounced(ev, "marker_occlusion", "follower", 1.0, 3.0);
}

TEST(Faults, MarkerOcclusionConcernsTheFollowerOnly)
{
  // Parsed without a robot it is the follower's (the observer); the leader is refused by name.
  const std::string head = "scenario: {map: m.yaml, start: {x: 0, y: 0}, goal: {x: 1, y: 0}, faults: [";
  const Scenario s = parseScenario(head + "{type: marker_occlusion, time: 2, duration: 3}]}");
  ASSERT_EQ(s.faults.size(), 1u);
  EXPECT_EQ(s.faults[0].type, Fault::Type::MarkerOcclusion);
  EXPECT_EQ(s.faults[0].robot, "follower");
  EXPECT_DOUBLE_EQ(s.faults[0].duration, 3.0);
  try
  {
    parseScenario(head + "{type: marker_occlusion, robot: leader, time: 2, duration: 3}]}", "occl.yaml");
    FAIL() << "a marker_occlusion on the leader was accepted";
  }
  catch (const ScenarioError& e)
  {
    EXPECT_NE(std::string(e.what()).find("occl.yaml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("faults[0].robot"), std::string::npos) << e.what();
  }
  // An unknown type lists the known ones, marker_occlusion among them.
  try
  {
    parseScenario(head + "{type: marker_hidden}]}");
    FAIL() << "an unknown fault type was accepted";
  }
  catch (const ScenarioError& e)
  {
    EXPECT_NE(std::string(e.what()).find("marker_occlusion"), std::string::npos) << e.what();
  }
  EXPECT_STREQ(faultTypeName(Fault::Type::MarkerOcclusion), "marker_occlusion");
}

TEST(Faults, LidarDropoutSilencesOneLidarFor1s)
{
  Simulator sim = makeSim(fault(Fault::Type::LidarDropout, "leader", 2.0, 1.0));
  std::vector<Event> ev;
  std::vector<LidarPoint> pts;
  runUntil(sim, 1.99, ev);
  EXPECT_TRUE(sim.scan(RobotId::Leader, pts));
  EXPECT_FALSE(pts.empty());
  runUntil(sim, 2.0, ev);
  EXPECT_FALSE(sim.scan(RobotId::Leader, pts));
  EXPECT_TRUE(pts.empty());
  EXPECT_TRUE(sim.scan(RobotId::Follower, pts));  // the other LiDAR is not affected
  runUntil(sim, 2.99, ev);
  EXPECT_FALSE(sim.scan(RobotId::Leader, pts));
  runUntil(sim, 3.0, ev);
  EXPECT_TRUE(sim.scan(RobotId::Leader, pts));
  runUntil(sim, 4.0, ev);
  expectAnnounced(ev, "lidar_dropout", "leader", 2.0, 1.0);
}

TEST(Faults, SlipBurstScalesTheSlipOfOneRobot)
{
  // Slip separates the true motion from the wheel odometry; a burst of factor 0 removes it, a burst
  // of factor 5 makes it larger than without a burst (same seed, same random draws).
  auto drift = [](double factor) {
    SimParams p = test::idealParams();
    p.stack.enabled = false;
    p.robot.slip_sigma = 0.05;
    p.robot.yaw_slip_sigma = 0.05;
    Scenario s = test::scenarioAt(10, 10, 0);
    if (factor >= 0.0)
    {
      Fault f = fault(Fault::Type::SlipBurst, "leader", 0.0, 3.0);
      f.factor = factor;
      s.faults.push_back(f);
    }
    Simulator sim(p, trolley::AssemblyParams(), s, World(test::room(20, 20), 2.0));
    const Pose2 start = sim.robot(RobotId::Leader).pose;
    double worst = 0.0;
    for (int i = 0; i < 300; ++i)
    {
      sim.commandVelocity(RobotId::Leader, 0.5, 0.0);
      sim.step();
      const RobotState& r = sim.robot(RobotId::Leader);
      const double truth = std::hypot(r.pose.x - start.x, r.pose.y - start.y);
      worst = std::max(worst, std::fabs(truth - std::hypot(r.odom.x, r.odom.y)));
    }
    return worst;
  };
  const double none = drift(-1.0), calm = drift(0.0), burst = drift(5.0);
  EXPECT_LT(calm, 1e-9);
  EXPECT_GT(none, 1e-4);
  EXPECT_GT(burst, 2.0 * none);
}

TEST(Faults, AFaultWithoutDurationLastsToTheEndAndOnlyStarts)
{
  Simulator sim = makeSim(fault(Fault::Type::LidarDropout, "follower", 0.5, 0.0));
  std::vector<Event> ev;
  std::vector<LidarPoint> pts;
  runUntil(sim, 10.0, ev);
  EXPECT_FALSE(sim.scan(RobotId::Follower, pts));
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].description, "fault start: lidar_dropout on follower for the rest of the run");
}
