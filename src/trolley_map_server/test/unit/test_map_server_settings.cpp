/// MapServerNodelet's parameter table (no ROS).
#include <gtest/gtest.h>

#include "trolley_map_server/map_server_settings.h"

using trolley_map_server::MapServerSettings;
using trolley_map_server::mapServerSettingsTable;

TEST(MapServerSettings, MapFileIsRequiredAndFramesNonEmpty)
{
  const auto& t = mapServerSettingsTable();
  EXPECT_TRUE(t.find("map_file")->required);
  EXPECT_FALSE(t.find("frame_id")->required);
  MapServerSettings s;
  EXPECT_THROW(t.set(s, "map_file", std::string()), trolley::ParamError);
  EXPECT_THROW(t.set(s, "frame_id", 3), trolley::ParamError);
  t.set(s, "map_file", std::string("maps/narrow_space.yaml"));
  EXPECT_EQ(s.map_file, "maps/narrow_space.yaml");
  EXPECT_EQ(s.frame_id, "map");
}
