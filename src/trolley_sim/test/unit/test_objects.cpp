// The scenario's unmapped objects (issue 19): parsing and validation, presence in time, seen by the
// LiDAR, colliding with the assembly, walked around by people.
#include <gtest/gtest.h>

#include <cmath>

#include "test_helpers.h"

using namespace trolley_sim;

namespace
{
std::string parseError(const std::string& objects)
{
  try
  {
    parseScenario("scenario: {map: m.yaml, start: {x: 0}, goal: {x: 1}, objects: " + objects + "}", "x.yaml");
  }
  catch (const ScenarioError& e)
  {
    return e.what();
  }
  return "";
}

Scenario withObject(const SceneObject& o)
{
  Scenario s = test::scenarioAt(5, 10, 0);
  s.objects.push_back(o);
  return s;
}

SceneObject cart(double x, double y, double appear = 0.0, double remove = -1.0)
{
  SceneObject o;
  o.name = "cart";
  o.pose = { x, y, 0.0 };
  o.length = 1.2;
  o.width = 0.8;
  o.height = 1.0;
  o.appear_time = appear;
  o.remove_time = remove;
  return o;
}

int countObjectPoints(Simulator& sim, RobotId id)
{
  std::vector<LidarPoint> pts;
  EXPECT_TRUE(sim.scan(id, pts));
  int n = 0;
  for (const LidarPoint& p : pts)
    n += p.material == Material::Object;
  return n;
}
}  // namespace

TEST(Objects, ParsesBoxAndDisc)
{
  const Scenario s = parseScenario(R"(
scenario:
  map: m.yaml
  start: {x: 0}
  goal: {x: 1}
  objects:
    - {name: cart, shape: box, x: 4, y: 2, yaw: 0.3, length: 1.2, width: 0.8, height: 1.1, appear_time: 8, remove_time: 28}
    - {name: bin, shape: disc, x: 6, y: 1, radius: 0.3}
)");
  ASSERT_EQ(s.objects.size(), 2u);
  EXPECT_EQ(s.objects[0].name, "cart");
  EXPECT_EQ(s.objects[0].shape, SceneObject::Shape::Box);
  EXPECT_DOUBLE_EQ(s.objects[0].pose.yaw, 0.3);
  EXPECT_DOUBLE_EQ(s.objects[0].length, 1.2);
  EXPECT_DOUBLE_EQ(s.objects[0].remove_time, 28.0);
  EXPECT_EQ(s.objects[1].shape, SceneObject::Shape::Disc);
  EXPECT_DOUBLE_EQ(s.objects[1].radius, 0.3);
  EXPECT_DOUBLE_EQ(s.objects[1].appear_time, 0.0);
  EXPECT_LT(s.objects[1].remove_time, 0.0);  // stays
  EXPECT_FALSE(s.objects[0].presentAt(7.9));
  EXPECT_TRUE(s.objects[0].presentAt(8.0));
  EXPECT_TRUE(s.objects[0].presentAt(27.9));
  EXPECT_FALSE(s.objects[0].presentAt(28.0));
}

TEST(Objects, BadObjectsNameTheField)
{
  EXPECT_NE(parseError("[{name: a, x: 1, y: 1, colour: red}]").find("unknown field 'colour'"), std::string::npos);
  EXPECT_NE(parseError("[{name: a, shape: cone, x: 1, y: 1}]").find("'shape' = 'cone'"), std::string::npos);
  EXPECT_NE(parseError("[{x: 1, y: 1}]").find("'name'"), std::string::npos);
  EXPECT_NE(parseError("[{name: a, y: 1}]").find("'x' and 'y'"), std::string::npos);
  EXPECT_NE(parseError("[{name: a, x: 1, y: 1}, {name: a, x: 2, y: 2}]").find("used twice"), std::string::npos);
  EXPECT_NE(parseError("[{name: a, x: 1, y: 1, appear_time: 5, remove_time: 3}]").find("remove_time"),
            std::string::npos);
  EXPECT_NE(parseError("[{name: a, x: 1, y: 1, length: 0}]").find("length/width"), std::string::npos);
  EXPECT_NE(parseError("[{name: a, shape: disc, x: 1, y: 1, radius: -1}]").find("radius"), std::string::npos);
  EXPECT_NE(parseError("[{name: a, x: 1, y: 1, appear_time: -1}]").find("appear_time"), std::string::npos);
  EXPECT_NE(parseError("[{name: a, x: .nan, y: 1}]").find("finite"), std::string::npos);
  EXPECT_NE(parseError("{name: a}").find("'objects' must be a list"), std::string::npos);
  EXPECT_NE(parseError("[{name: a, y: 1}]").find("x.yaml"), std::string::npos);
  EXPECT_EQ(parseError("[{name: a, x: 1, y: 1}]"), "");
}

TEST(Objects, AppearAndVanishOnTimeWithEvents)
{
  Simulator sim(test::idealParams(), trolley::AssemblyParams(), withObject(cart(12, 10, 1.0, 2.0)),
                World(test::room(20, 20), 2.0));
  std::vector<Event> info;
  int seen_before = 0, seen_during = 0, seen_after = 0;
  for (int i = 0; i < 300; ++i)  // 3 s
  {
    sim.step();
    for (const Event& e : sim.takeEvents())
      if (e.body_a == "object_cart")
        info.push_back(e);
    if (i % 10 != 0)
      continue;
    const int n = countObjectPoints(sim, RobotId::Leader);
    (sim.time() < 0.99 ? seen_before : sim.time() < 1.99 ? seen_during : seen_after) += n;
    EXPECT_EQ(sim.presentObjects().size(), sim.time() >= 1.0 - 1e-6 && sim.time() < 2.0 - 1e-6 ? 1u : 0u) << sim.time();
  }
  EXPECT_EQ(seen_before, 0);
  EXPECT_GT(seen_during, 0);  // the LiDAR sees it while it is there
  EXPECT_EQ(seen_after, 0);
  ASSERT_EQ(info.size(), 2u);
  EXPECT_NEAR(info[0].time, 1.0, 0.011);
  EXPECT_NE(info[0].description.find("appears"), std::string::npos);
  EXPECT_NEAR(info[1].time, 2.0, 0.011);
  EXPECT_NE(info[1].description.find("removed"), std::string::npos);
}

TEST(Objects, LidarSeesADiscAtItsRange)
{
  SceneObject bin;
  bin.name = "bin";
  bin.shape = SceneObject::Shape::Disc;
  bin.pose = { 10.0, 10.0, 0.0 };
  bin.radius = 0.4;
  Simulator sim(test::idealParams(), trolley::AssemblyParams(), withObject(bin), World(test::room(20, 20), 2.0));
  const LidarPose lp = sim.lidarPose(RobotId::Leader);
  std::vector<LidarPoint> pts;
  ASSERT_TRUE(sim.scan(RobotId::Leader, pts));
  double nearest = 1e9;
  for (const LidarPoint& p : pts)
    if (p.material == Material::Object)
      nearest = std::min(nearest, static_cast<double>(std::hypot(p.x, p.y)));
  // straight ahead, the disc's near side: 10 - 0.4 - the sensor's x
  EXPECT_NEAR(nearest, 10.0 - 0.4 - lp.x, 0.05);
}

TEST(Objects, TheAssemblyCollidesWithAnObjectOnce)
{
  Simulator sim(test::idealParams(), trolley::AssemblyParams(), withObject(cart(10, 10)),
                World(test::room(20, 20), 2.0));
  int hits = 0;
  std::string bodies;
  for (int i = 0; i < 1000 && hits == 0; ++i)  // both robots drive east at 0.5 m/s
  {
    sim.commandVelocity(RobotId::Leader, 0.5, 0.0);
    sim.commandVelocity(RobotId::Follower, 0.5, 0.0);
    sim.step();
    for (const Event& e : sim.takeEvents())
      if (e.type == Event::Type::Collision && e.body_b == "object_cart")
      {
        ++hits;
        bodies = e.body_a;
      }
  }
  ASSERT_EQ(hits, 1);
  EXPECT_EQ(bodies, "leader");
  // the cart's west side at 9.4; the leader's chassis front reached it
  const OrientedBox leader = sim.robotBody(RobotId::Leader);
  EXPECT_NEAR(leader.centre.x + leader.half_length, 9.4, 0.02);
  for (int i = 0; i < 50; ++i)  // still touching: no second event
  {
    sim.commandVelocity(RobotId::Leader, 0.1, 0.0);
    sim.commandVelocity(RobotId::Follower, 0.1, 0.0);
    sim.step();
    for (const Event& e : sim.takeEvents())
      EXPECT_FALSE(e.type == Event::Type::Collision && e.body_a == "leader" && e.body_b == "object_cart");
  }
}

TEST(Objects, PeopleWalkAroundAnObject)
{
  // The assembly parked in a corner; a person walks a route straight through the cart.
  Scenario s = withObject(cart(10, 10));
  s.start = { 3.0, 3.0, 0.0 };
  Simulator sim(test::idealParams(), trolley::AssemblyParams(), s, World(test::room(20, 20), 2.0));
  sim.addPerson({ 5.0, 10.0 }, { { 15.0, 10.0 }, { 17.0, 10.0 } }, 1.0);
  int contacts = 0;
  double closest = 1e9;
  for (int i = 0; i < 2000; ++i)  // 20 s
  {
    sim.step();
    for (const Event& e : sim.takeEvents())
      contacts += e.type == Event::Type::Collision;
    closest = std::min(closest, distanceToObject(s.objects[0], sim.people()[0].position));
  }
  EXPECT_EQ(contacts, 0);
  EXPECT_GE(closest, sim.params().people.radius);
  EXPECT_GT(sim.people()[0].position.x, 12.0);  // got past it
}
