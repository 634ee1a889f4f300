/// joint_state_bridge's parameter table (no ROS).
#include <gtest/gtest.h>

#include "trolley_description/bridge_settings.h"

using trolley_description::BridgeSettings;
using trolley_description::bridgeSettingsTable;

TEST(BridgeSettings, RobotMustBeLeaderOrFollowerAndRateInRange)
{
  BridgeSettings s;
  bridgeSettingsTable().set(s, "robot", std::string("follower"));
  EXPECT_EQ(s.robot, "follower");
  EXPECT_THROW(bridgeSettingsTable().set(s, "robot", std::string("middle")), trolley::ParamError);
  EXPECT_THROW(bridgeSettingsTable().set(s, "rate", 0.0), trolley::ParamError);
  EXPECT_THROW(bridgeSettingsTable().set(s, "rate", std::string("abc")), trolley::ParamError);
  bridgeSettingsTable().set(s, "rate", 20);
  EXPECT_DOUBLE_EQ(s.rate, 20.0);
  EXPECT_TRUE(bridgeSettingsTable().find("robot")->required);
}
