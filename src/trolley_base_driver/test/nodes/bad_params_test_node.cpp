// rostest: a driver or emulator nodelet with a bad parameter does not start (issue 17).
// Each case copies config/base_driver.yaml (loaded at /base_config) under a fresh nodelet name,
// spoils one key (a string for a number, .nan, inf, a double for an integer, a port taken by
// another instance), asks the manager to load the nodelet, and expects load_nodelet to fail
// (onInit threw) and a FATAL on /rosout naming the key. The shipped configuration loads.
#include <gtest/gtest.h>
#include <nodelet/NodeletLoad.h>
#include <nodelet/NodeletUnload.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Log.h>

#include <cmath>
#include <limits>
#include <mutex>
#include <string>
#include <vector>

namespace
{
std::mutex g_mutex;
std::vector<std::string> g_fatal;
int g_case = 0;

void onLog(const rosgraph_msgs::Log::ConstPtr& m)
{
  if (m->level == rosgraph_msgs::Log::FATAL)
  {
    std::lock_guard<std::mutex> lock(g_mutex);
    g_fatal.push_back(m->msg);
  }
}

std::string manager()
{
  return ros::param::param<std::string>("~manager", "/bad_params_manager");
}

/// Loads a nodelet of `type` with the shipped config plus one override; returns success.
bool start(const std::string& type, const std::string& key, const XmlRpc::XmlRpcValue& value, int port,
           std::string& name)
{
  name = "/case_" + std::to_string(++g_case);
  XmlRpc::XmlRpcValue config;
  EXPECT_TRUE(ros::param::get("/base_config", config));
  ros::param::set(name, config);
  ros::param::set(name + "/udp/local_host", std::string("127.0.0.1"));
  ros::param::set(name + "/udp/local_port", port);
  ros::param::set(name + "/udp/remote_port", port + 1);
  if (!key.empty())
    ros::param::set(name + "/" + key, value);
  nodelet::NodeletLoad srv;
  srv.request.name = name;
  srv.request.type = "trolley_base_driver/" + type;
  // the manager answers a failed load (onInit threw) with a failed call
  return ros::service::call(manager() + "/load_nodelet", srv) && srv.response.success;
}

/// Waits (wall-bounded) for a FATAL holding every word.
::testing::AssertionResult fatalSeen(const std::vector<std::string>& words)
{
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(10.0);
  while (ros::ok() && ros::WallTime::now() < end)
  {
    {
      std::lock_guard<std::mutex> lock(g_mutex);
      for (const auto& m : g_fatal)
      {
        bool all = true;
        for (const auto& w : words)
          all = all && m.find(w) != std::string::npos;
        if (all)
          return ::testing::AssertionSuccess() << m;
      }
    }
    ros::WallDuration(0.02).sleep();
  }
  std::string seen;
  std::lock_guard<std::mutex> lock(g_mutex);
  for (const auto& m : g_fatal)
    seen += "\n  " + m;
  std::string want;
  for (const auto& w : words)
    want += " '" + w + "'";
  return ::testing::AssertionFailure() << "no FATAL with" << want << "; FATALs seen:" << seen;
}

void expectRefused(const std::string& type, const std::string& key, const XmlRpc::XmlRpcValue& value,
                   const std::string& what)
{
  std::string name;
  EXPECT_FALSE(start(type, key, value, 47400, name)) << type << " loaded with " << key << " = " << value.toXml();
  EXPECT_TRUE(fatalSeen({ name + "/" + key, what }));
}

XmlRpc::XmlRpcValue list(std::initializer_list<double> v)
{
  XmlRpc::XmlRpcValue l;
  l.setSize(static_cast<int>(v.size()));
  int i = 0;
  for (double x : v)
    l[i++] = x;
  return l;
}
}  // namespace

TEST(BadParams, DriverRefusesNonNumericAndNonFiniteNumbers)
{
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  expectRefused("BaseDriverNodelet", "cmd_timeout", XmlRpc::XmlRpcValue("abc"), "must be a number, got 'abc'");
  expectRefused("BaseDriverNodelet", "cmd_timeout", XmlRpc::XmlRpcValue(nan), "must be a finite number");
  expectRefused("BaseDriverNodelet", "linear/max_velocity", XmlRpc::XmlRpcValue(inf), "must be a finite number");
  expectRefused("BaseDriverNodelet", "master_heartbeat_timeout", XmlRpc::XmlRpcValue("fast"), "must be a number");
  expectRefused("BaseDriverNodelet", "control_rate", list({ 50.0 }), "a list");
}

TEST(BadParams, DriverRefusesWrongIntegerBoolStringAndListTypes)
{
  expectRefused("BaseDriverNodelet", "left/node_id", XmlRpc::XmlRpcValue(1.5), "must be an integer");
  expectRefused("BaseDriverNodelet", "use_sync", XmlRpc::XmlRpcValue("sometimes"), "true or false");
  expectRefused("BaseDriverNodelet", "transport", XmlRpc::XmlRpcValue(3), "must be a string");
  expectRefused("BaseDriverNodelet", "pose_covariance_diagonal", list({ 1.0, 2.0 }), "6 numbers");
}

TEST(BadParams, EmulatorRefusesBadNumbers)
{
  expectRefused("DriveEmulatorNodelet", "update_rate", XmlRpc::XmlRpcValue("abc"), "must be a number");
  expectRefused("DriveEmulatorNodelet", "drop_probability",
                XmlRpc::XmlRpcValue(std::numeric_limits<double>::quiet_NaN()), "finite");
  expectRefused("DriveEmulatorNodelet", "counts_per_rev", XmlRpc::XmlRpcValue("lots"), "must be a number");
}

TEST(BadParams, GoodConfigLoadsAndASecondInstanceOnItsPortFails)
{
  std::string first, second;
  ASSERT_TRUE(start("BaseDriverNodelet", "", XmlRpc::XmlRpcValue(), 47410, first)) << "the shipped config must load";
  EXPECT_FALSE(start("BaseDriverNodelet", "", XmlRpc::XmlRpcValue(), 47410, second))
      << "a second driver on the same UDP port must not start";
  EXPECT_TRUE(fatalSeen({ "bind 127.0.0.1:47410", "already in use" }));
  nodelet::NodeletUnload u;
  u.request.name = first;
  EXPECT_TRUE(ros::service::call(manager() + "/unload_nodelet", u));
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "bad_params_test");
  ros::NodeHandle nh;
  // the manager's own /rosout (the aggregator may not run in every rostest setup)
  ros::Subscriber sub = nh.subscribe("/rosout", 200, onLog);
  ros::AsyncSpinner spinner(1);
  spinner.start();
  if (!ros::service::waitForService(manager() + "/load_nodelet", ros::Duration(30.0)))
  {
    ADD_FAILURE() << "manager did not come up";
    return 1;
  }
  // wait until the manager's /rosout is connected (ours counts as one publisher)
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(10.0);
  while (sub.getNumPublishers() < 2 && ros::WallTime::now() < end)
    ros::WallDuration(0.05).sleep();
  return RUN_ALL_TESTS();
}
