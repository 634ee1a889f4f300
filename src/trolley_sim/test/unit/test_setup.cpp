// Start-up validation (issue 17, "start-up errors hang forever"): every invalid scenario, map or
// parameter is an exception naming the file and the key (the nodelet logs it as FATAL and throws
// out of onInit); config/sim.yaml matches the parameter table; the /map check.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>

#include <unistd.h>

#include "test_helpers.h"
#include "trolley_sim/setup.h"

using namespace trolley_sim;
namespace fs = std::filesystem;

namespace
{
/// A temporary directory with a valid 20 x 10 cell map (map.yaml + map.pgm) and scenario.
class SetupFiles : public ::testing::Test
{
protected:
  void SetUp() override
  {
    dir_ = fs::temp_directory_path() / ("trolley_sim_setup_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    write("map.yaml", "image: map.pgm\nresolution: 0.5\norigin: [0.0, 0.0, 0.0]\noccupied_thresh: 0.65\n"
                      "free_thresh: 0.196\nnegate: 0\n");
    write("map.pgm", pgm(20, 10, 20 * 10));
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// A binary PGM header for w x h with `bytes` white pixels (fewer than w * h: truncated).
  static std::string pgm(int w, int h, int bytes)
  {
    return "P5\n" + std::to_string(w) + " " + std::to_string(h) + "\n255\n" + std::string(bytes, '\xff');
  }

  std::string write(const std::string& name, const std::string& text) const
  {
    const std::string path = (dir_ / name).string();
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }

  /// A scenario file on the map `map` with extra fields.
  std::string scenario(const std::string& extra = "", const std::string& map = "map.yaml") const
  {
    return write("scenario.yaml", "scenario:\n  name: t\n  map: " + map +
                                      "\n  start: {x: 2, y: 2.5, yaw: 0}\n  goal: {x: 8, y: 2.5, yaw: 0}\n" + extra);
  }

  /// loadSetup's error message (fails the test when it does not throw).
  std::string setupError(const std::string& scenario_file) const
  {
    try
    {
      loadSetup(scenario_file, dir_.string());
    }
    catch (const SetupError& e)
    {
      return e.what();
    }
    ADD_FAILURE() << scenario_file << " was accepted";
    return "";
  }

  fs::path dir_;
};

#define EXPECT_HAS(text, part) EXPECT_NE(std::string(text).find(part), std::string::npos) << (text)
}  // namespace

TEST_F(SetupFiles, AValidScenarioLoadsWithItsMap)
{
  const SimSetup s = loadSetup(scenario(), dir_.string());
  EXPECT_EQ(s.grid.width, 20);
  EXPECT_EQ(s.grid.height, 10);
  EXPECT_DOUBLE_EQ(s.grid.resolution, 0.5);
  EXPECT_EQ(s.map_path, (dir_ / "map.yaml").string());
  EXPECT_EQ(resolveMapPath("/abs/m.yaml", "/maps"), "/abs/m.yaml");
  EXPECT_EQ(resolveMapPath("m.yaml", "/maps/"), "/maps/m.yaml");
}

TEST_F(SetupFiles, ATruncatedMapImageIsAnErrorNamingTheImage)
{
  write("map.pgm", pgm(20, 10, 150));  // 150 of 200 pixels
  const std::string file = scenario();
  const std::string what = setupError(file);
  EXPECT_HAS(what, (dir_ / "map.pgm").string());
  EXPECT_HAS(what, "truncated");
  EXPECT_HAS(what, file);  // which scenario asked for it
  EXPECT_HAS(what, "field 'map'");
  write("map.pgm", "P5\n20 10\n");  // header only
  EXPECT_HAS(setupError(file), "map.pgm");
}

TEST_F(SetupFiles, AMissingMapFileIsAnErrorNamingIt)
{
  const std::string what = setupError(scenario("", "nowhere.yaml"));
  EXPECT_HAS(what, (dir_ / "nowhere.yaml").string());
  EXPECT_HAS(what, "does not exist");
  fs::remove(dir_ / "map.pgm");  // the YAML is there, its image is not
  EXPECT_HAS(setupError(scenario()), "map.pgm");
}

TEST_F(SetupFiles, BadScenariosAreErrorsNamingTheFileAndTheField)
{
  struct Case
  {
    std::string extra;
    std::string expected;  ///< part of the message
  };
  const std::vector<Case> cases = {
    { "  trolley_count: 0\n", "trolley_count" },
    { "  trolley_count: -3\n", "trolley_count' must be >= 1, got -3" },
    { "  trolley_count: many\n", "trolley_count" },
    { "  duration: .nan\n", "duration" },
    { "  seed: -1\n", "seed" },
    { "  people: [{count: 1, speed: .nan, route: [[1, 1], [2, 2]]}]\n", "people[0].speed" },
    { "  faults: [{type: lidar_dropout, robot: lidar, time: 1}]\n", "faults[0].robot" },
    { "  faults: [{type: lidar_dropout, time: 1, duration: -1}]\n", "faults[0].time/duration" },
    { "  faults: [{type: marker_occlusion, robot: leader, time: 1}]\n", "faults[0].robot" },
  };
  for (const Case& c : cases)
  {
    const std::string file = scenario(c.extra);
    const std::string what = setupError(file);
    EXPECT_HAS(what, file);
    EXPECT_HAS(what, c.expected);
  }
  // Not YAML at all, no 'scenario', no file, no file name.
  EXPECT_HAS(setupError(write("bad.yaml", "scenario: {map: [unclosed\n")), "bad.yaml");
  EXPECT_HAS(setupError(write("bad.yaml", "scenario: {map: [unclosed\n")), "not valid YAML");
  EXPECT_HAS(setupError(write("other.yaml", "something: 1\n")), "'scenario' is missing");
  EXPECT_HAS(setupError((dir_ / "absent.yaml").string()), "absent.yaml");
  try
  {
    loadSetup("", dir_.string());
    ADD_FAILURE() << "an empty scenario_file was accepted";
  }
  catch (const SetupError& e)
  {
    EXPECT_HAS(e.what(), "scenario_file");
  }
}

TEST(Setup, BadAssemblyAndParametersAreErrorsNamingTheKey)
{
  // The assembly (trolleys:=0 / -3 / 40 at launch, a NaN stack length) and the sim parameters are
  // checked by the Simulator's constructor, which the nodelet runs inside onInit.
  const Scenario s = test::scenarioAt(10, 10, 0);
  const World w(test::room(20, 20), 2.0);
  auto error = [&](const SimParams& p, const trolley::AssemblyParams& a) -> std::string {
    try
    {
      Simulator sim(p, a, s, w);
    }
    catch (const std::invalid_argument& e)
    {
      return e.what();
    }
    ADD_FAILURE() << "accepted";
    return "";
  };
  for (int n : { 0, -3, 40 })
  {
    trolley::AssemblyParams a;
    a.trolley_count = n;
    EXPECT_HAS(error(SimParams(), a), "trolley_count");
  }
  trolley::AssemblyParams nan_length;
  nan_length.stack_length_table[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_HAS(error(SimParams(), nan_length), "stack_length_table");
  SimParams p;
  p.robot.quick_stop_deceleration = std::numeric_limits<double>::quiet_NaN();
  EXPECT_HAS(error(p, trolley::AssemblyParams()), "robot/quick_stop_deceleration");
  p = SimParams();
  p.runaway.time = 0.0;
  EXPECT_HAS(error(p, trolley::AssemblyParams()), "runaway/time");
  p = SimParams();
  p.dt = std::numeric_limits<double>::quiet_NaN();
  EXPECT_HAS(error(p, trolley::AssemblyParams()), "'dt'");
}

namespace
{
/// The node at a table key ("robot/velocity_lag") in a YAML mapping.
YAML::Node at(const YAML::Node& root, const std::string& key)
{
  YAML::Node n = YAML::Clone(root);
  std::size_t from = 0;
  while (true)
  {
    const std::size_t slash = key.find('/', from);
    const std::string part = key.substr(from, slash == std::string::npos ? std::string::npos : slash - from);
    if (!n.IsMap() || !n[part])
      return YAML::Node();
    n = n[part];
    if (slash == std::string::npos)
      return n;
    from = slash + 1;
  }
}

void leafKeys(const YAML::Node& n, const std::string& prefix, std::set<std::string>& out)
{
  for (const auto& kv : n)
  {
    const std::string key = prefix + kv.first.as<std::string>();
    if (kv.second.IsMap())
      leafKeys(kv.second, key + "/", out);
    else
      out.insert(key);
  }
}
}  // namespace

TEST(Setup, ConfigSimYamlHoldsEveryTableParameterAtItsDefault)
{
  // One table (visitParams) is what the nodelet reads: each of its keys is in config/sim.yaml with
  // the struct's default, and the file has no key the simulator does not read (a typo would be
  // silently ignored).
  const YAML::Node root = YAML::LoadFile(std::string(TROLLEY_SIM_CONFIG_DIR) + "/sim.yaml");
  std::set<std::string> table;
  SimParams defaults;
  visitParams(defaults, [&](const std::string& key, auto& value) {
    table.insert(key);
    const YAML::Node n = at(root, key);
    ASSERT_TRUE(n.IsDefined() && n.IsScalar()) << "config/sim.yaml lacks '" << key << "'";
    using T = std::decay_t<decltype(value)>;
    EXPECT_EQ(n.as<T>(), value) << "config/sim.yaml '" << key << "' differs from the default of sim_params.h";
  });
  // The nodelet's own keys (run, rates, lock-step; read in sim_nodelet.cpp).
  const std::set<std::string> nodelet = { "mode",
                                          "real_time_factor",
                                          "start_time",
                                          "clock_rate",
                                          "lockstep",
                                          "lockstep_topic",
                                          "lockstep_timeout",
                                          "lockstep_latency",
                                          "drive_lockstep",
                                          "drive_lockstep_lag",
                                          "drive_lockstep_timeout",
                                          "odom_rate",
                                          "wheel_state_rate",
                                          "ground_truth_rate",
                                          "pedestrians_rate",
                                          "markers_rate",
                                          "transform_tolerance",
                                          "publish_map_odom_tf",
                                          "publish_goal",
                                          "goal_delay",
                                          "check_map",
                                          "built_map" };
  std::set<std::string> keys;
  leafKeys(root, "", keys);
  for (const std::string& k : keys)
    EXPECT_TRUE(table.count(k) || nodelet.count(k)) << "config/sim.yaml key '" << k << "' is read by nobody";
}

TEST(MapCheck, ThePublishedMapMustBeTheSimulatedOne)
{
  const trolley::Grid sim = test::room(10, 8);
  EXPECT_TRUE(compareMaps(sim, sim).matches());
  EXPECT_TRUE(compareMaps(sim, sim).message.empty());
  // OccupancyGrid carries the resolution as float32: not a difference.
  trolley::Grid g = sim;
  g.resolution = static_cast<float>(sim.resolution);
  EXPECT_TRUE(compareMaps(sim, g).matches());

  g = test::room(12, 8);
  MapComparison c = compareMaps(sim, g);
  EXPECT_EQ(c.difference, MapDifference::Size);
  EXPECT_HAS(c.message, "240 x 160");
  g = test::room(20, 16, 0.1);  // same cells, twice the cell size
  EXPECT_EQ(compareMaps(sim, g).difference, MapDifference::Resolution);
  g = sim;
  g.origin_x = -5.0;
  c = compareMaps(sim, g);
  EXPECT_EQ(c.difference, MapDifference::Origin);
  EXPECT_HAS(c.message, "origin (-5");
  g = sim;
  g.origin_yaw = 0.3;
  EXPECT_EQ(compareMaps(sim, g).difference, MapDifference::Origin);
  g = sim;
  test::block(g, 4.0, 4.0, 4.5, 4.5);  // a 10 x 10 cell pillar that the simulator does not have
  c = compareMaps(sim, g);
  EXPECT_EQ(c.difference, MapDifference::Cells);
  EXPECT_EQ(c.differing_cells, 100u);
  EXPECT_HAS(c.message, "100 of 32000 cells differ");
}

TEST(MapCheck, TheRepositorysMapsDifferFromEachOther)
{
  // The check tells the four maps apart (a scenario run against another scenario's map server).
  std::vector<trolley::Grid> grids;
  for (const char* name : { "tracking", "narrow_space", "populated_hall", "airport" })
  {
    const std::string file = std::string(TROLLEY_SIM_SCENARIO_DIR) + "/" + name + ".yaml";
    grids.push_back(loadSetup(file, TROLLEY_SIM_MAPS_DIR).grid);
  }
  for (std::size_t i = 0; i < grids.size(); ++i)
    for (std::size_t j = 0; j < grids.size(); ++j)
      EXPECT_EQ(compareMaps(grids[i], grids[j]).matches(), i == j) << i << " vs " << j;
}

TEST(Setup, TheFaultTemplateScenarioLoadsWithEveryFaultType)
{
  const SimSetup s = loadSetup(std::string(TROLLEY_SIM_SCENARIO_DIR) + "/faults/narrow_space_faults.yaml",
                               TROLLEY_SIM_MAPS_DIR);
  std::set<std::string> types;
  for (const Fault& f : s.scenario.faults)
    types.insert(faultTypeName(f.type));
  EXPECT_EQ(types, (std::set<std::string>{ "localization_jump", "localization_dropout", "lidar_dropout", "slip_burst",
                                           "marker_occlusion" }));
}
