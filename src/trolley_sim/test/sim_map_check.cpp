// The simulator compares the map server's /map with the scenario's map (issue 17: "a map that does
// not match the scenario's map gives no warning"): a different map is a diagnostics ERROR whose
// "map" value names the scenario's map and the difference (besides the ERROR log line and an INFO
// SimEvent, which a late subscriber misses: the latched /map arrives first); the same map is no error.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <trolley_msgs/SimEvent.h>

#include <mutex>
#include <string>

TEST(SimMapCheck, TheMapServersMapIsComparedWithTheScenarios)
{
  ros::NodeHandle nh, pnh("~");
  bool expect_mismatch = true;
  pnh.getParam("expect_mismatch", expect_mismatch);
  std::mutex m;
  std::string mismatch, diag_message, diag_map;
  int diag_level = -1;
  ros::Subscriber events = nh.subscribe<trolley_msgs::SimEvent>(
      "/sim/events", 100, [&](const trolley_msgs::SimEventConstPtr& e) {
        std::lock_guard<std::mutex> lock(m);
        if (e->type == trolley_msgs::SimEvent::INFO && e->body_a == "map")
          mismatch = e->description;
      });
  ros::Subscriber diag = nh.subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 10, [&](const diagnostic_msgs::DiagnosticArrayConstPtr& a) {
        for (const auto& s : a->status)
          for (const auto& kv : s.values)
            if (kv.key == "map" && kv.value != "no /map received")
            {
              std::lock_guard<std::mutex> lock(m);
              diag_level = s.level;
              diag_message = s.message;
              diag_map = kv.value;
            }
      });
  // The diagnostics come once per wall second, after the latched /map has been compared.
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(30.0);
  while (ros::ok() && ros::WallTime::now() < end)
  {
    {
      std::lock_guard<std::mutex> lock(m);
      if (diag_level >= 0)
        break;
    }
    ros::WallDuration(0.05).sleep();
  }
  std::lock_guard<std::mutex> lock(m);
  ASSERT_GE(diag_level, 0) << "no diagnostics with the map comparison";
  if (expect_mismatch)
  {
    EXPECT_EQ(diag_level, diagnostic_msgs::DiagnosticStatus::ERROR) << diag_message;
    EXPECT_EQ(diag_map.rfind("differs from ", 0), 0u) << diag_map;
    EXPECT_NE(diag_map.find("tracking_area.yaml"), std::string::npos) << diag_map;
    EXPECT_NE(diag_map.find("cells differs from the simulated"), std::string::npos) << diag_map;
  }
  else
  {
    EXPECT_TRUE(mismatch.empty()) << mismatch;
    EXPECT_NE(diag_level, diagnostic_msgs::DiagnosticStatus::ERROR) << diag_message;
    EXPECT_EQ(diag_map.rfind("matches ", 0), 0u) << diag_map;
  }
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "sim_map_check");
  ros::AsyncSpinner spinner(1);
  spinner.start();
  return RUN_ALL_TESTS();
}
