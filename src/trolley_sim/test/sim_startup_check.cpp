// Start-up errors of trolley_sim/SimNodelet (issue 17): an invalid configuration makes the
// manager's load_nodelet fail (onInit throws after its FATAL) and the spawner exit non-zero, and no
// /clock is published; a valid one still starts. Each case loads the nodelet under its own name
// with its private parameters.
#include <gtest/gtest.h>
#include <nodelet/NodeletLoad.h>
#include <nodelet/NodeletUnload.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>

#include <sys/wait.h>
#include <unistd.h>

namespace
{
namespace fs = std::filesystem;

const char* kManager = "/startup_test_manager";

class SimStartup : public ::testing::Test
{
protected:
  static void SetUpTestSuite()
  {
    dir_ = fs::temp_directory_path() / ("trolley_sim_startup_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    write("map.yaml", "image: map.pgm\nresolution: 0.5\norigin: [0.0, 0.0, 0.0]\noccupied_thresh: 0.65\n"
                      "free_thresh: 0.196\n");
    write("map.pgm", "P5\n40 20\n255\n" + std::string(40 * 20, '\xff'));
    write("short.yaml", "image: short.pgm\nresolution: 0.5\norigin: [0.0, 0.0, 0.0]\noccupied_thresh: 0.65\n"
                        "free_thresh: 0.196\n");
    write("short.pgm", "P5\n40 20\n255\n" + std::string(100, '\xff'));  // truncated: 100 of 800 bytes
    const std::string body = "  start: {x: 5, y: 5, yaw: 0}\n  goal: {x: 15, y: 5, yaw: 0}\n  trolley_count: 3\n";
    write("good.yaml", "scenario:\n  name: good\n  map: map.yaml\n" + body);
    write("truncated_map.yaml", "scenario:\n  name: t\n  map: short.yaml\n" + body);
    write("missing_map.yaml", "scenario:\n  name: t\n  map: nowhere.yaml\n" + body);
    write("minus3.yaml", "scenario:\n  name: t\n  map: map.yaml\n  start: {x: 5, y: 5}\n  goal: {x: 9, y: 5}\n"
                         "  trolley_count: -3\n");
    write("not_yaml.yaml", "scenario: {name: [unclosed\n");
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  static void write(const std::string& name, const std::string& text)
  {
    std::ofstream((dir_ / name).string(), std::ios::binary) << text;
  }
  static std::string path(const std::string& name) { return (dir_ / name).string(); }

  void SetUp() override
  {
    clock_sub_ = nh_.subscribe<rosgraph_msgs::Clock>("/clock", 10,
                                                     [this](const rosgraph_msgs::ClockConstPtr&) { ++clocks_; });
    ASSERT_TRUE(ros::service::waitForService(std::string(kManager) + "/load_nodelet", ros::Duration(30.0)));
  }

  /// Sets the private parameters of node `name` (a valid scenario unless overridden) and loads the
  /// simulator under that name. Returns whether it loaded (the manager answers a failed load with
  /// success = false, and its service call then fails as well).
  bool load(const std::string& name, std::map<std::string, XmlRpc::XmlRpcValue> params)
  {
    if (!params.count("scenario_file"))
      params["scenario_file"] = path("good.yaml");
    params["maps_dir"] = dir_.string();
    if (!params.count("real_time_factor"))
      params["real_time_factor"] = 0.0;
    for (auto& kv : params)
      nh_.setParam("/" + name + "/" + kv.first, kv.second);
    nodelet::NodeletLoad srv;
    srv.request.name = "/" + name;
    srv.request.type = "trolley_sim/SimNodelet";
    return ros::service::call(std::string(kManager) + "/load_nodelet", srv) && srv.response.success;
  }

  ros::NodeHandle nh_;
  ros::Subscriber clock_sub_;
  std::atomic<int> clocks_{ 0 };
  static fs::path dir_;
};
fs::path SimStartup::dir_;
}  // namespace

TEST_F(SimStartup, InvalidConfigurationsFailTheLoadAndPublishNoClock)
{
  const std::vector<std::pair<std::string, std::map<std::string, XmlRpc::XmlRpcValue>>> cases = {
    { "no_scenario_file", { { "scenario_file", XmlRpc::XmlRpcValue(std::string()) } } },
    { "absent_scenario", { { "scenario_file", XmlRpc::XmlRpcValue(path("absent.yaml")) } } },
    { "not_yaml", { { "scenario_file", XmlRpc::XmlRpcValue(path("not_yaml.yaml")) } } },
    { "trolleys_minus3", { { "scenario_file", XmlRpc::XmlRpcValue(path("minus3.yaml")) } } },
    { "truncated_pgm", { { "scenario_file", XmlRpc::XmlRpcValue(path("truncated_map.yaml")) } } },
    { "missing_map", { { "scenario_file", XmlRpc::XmlRpcValue(path("missing_map.yaml")) } } },
    { "dt_abc", { { "dt", XmlRpc::XmlRpcValue(std::string("abc")) } } },
    { "dt_nan", { { "dt", XmlRpc::XmlRpcValue(std::numeric_limits<double>::quiet_NaN()) } } },
    { "rings_fraction", { { "lidar/rings", XmlRpc::XmlRpcValue(16.5) } } },
    { "lag_negative", { { "robot/velocity_lag", XmlRpc::XmlRpcValue(-0.1) } } },
    { "mode_sideways", { { "mode", XmlRpc::XmlRpcValue(std::string("sideways")) } } },
    { "lockstep_yes", { { "lockstep", XmlRpc::XmlRpcValue(std::string("yes")) } } },
    { "rtf_nan", { { "real_time_factor", XmlRpc::XmlRpcValue(std::numeric_limits<double>::quiet_NaN()) } } },
  };
  for (const auto& c : cases)
    EXPECT_FALSE(load(c.first, c.second)) << c.first << " was loaded";
  // The assembly: trolleys:=0 and a NaN stack length (global parameters, restored afterwards).
  int count = 3;
  nh_.getParam("/trolley/assembly/trolley_count", count);
  nh_.setParam("/trolley/assembly/trolley_count", 0);
  EXPECT_FALSE(load("assembly_zero", {})) << "trolley_count 0 was loaded";
  nh_.setParam("/trolley/assembly/trolley_count", -3);
  EXPECT_FALSE(load("assembly_minus3", {})) << "trolley_count -3 was loaded";
  nh_.setParam("/trolley/assembly/trolley_count", count);
  std::vector<double> table;
  ASSERT_TRUE(nh_.getParam("/trolley/assembly/stack_length_table", table));
  std::vector<double> bad = table;
  bad[static_cast<std::size_t>(count - 1)] = std::numeric_limits<double>::quiet_NaN();
  nh_.setParam("/trolley/assembly/stack_length_table", bad);
  EXPECT_FALSE(load("assembly_nan_length", {})) << "a NaN stack length was loaded";
  nh_.setParam("/trolley/assembly/stack_length_table", table);

  // The spawner of the launch files exits non-zero on such a failure.
  nh_.setParam("/bad_spawn/scenario_file", path("truncated_map.yaml"));
  nh_.setParam("/bad_spawn/maps_dir", dir_.string());
  const int status = std::system((std::string("rosrun trolley_common spawn_nodelet trolley_sim/SimNodelet ") +
                                  kManager + " __name:=bad_spawn > /dev/null 2>&1")
                                     .c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) != 0) << "spawn_nodelet status " << status;

  ros::spinOnce();
  EXPECT_EQ(clocks_.load(), 0) << "a simulator that did not start published /clock";

  // A valid configuration still starts and runs.
  ASSERT_TRUE(load("good_sim", {}));
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(20.0);
  while (clocks_.load() == 0 && ros::WallTime::now() < end && ros::ok())
    ros::WallDuration(0.01).sleep();
  EXPECT_GT(clocks_.load(), 0) << "the valid simulator published no /clock";
  nodelet::NodeletUnload unload;
  unload.request.name = "/good_sim";
  EXPECT_TRUE(ros::service::call(std::string(kManager) + "/unload_nodelet", unload));
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "sim_startup_check");
  ros::AsyncSpinner spinner(1);
  spinner.start();
  return RUN_ALL_TESTS();
}
