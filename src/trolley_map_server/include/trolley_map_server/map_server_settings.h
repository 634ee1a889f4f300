#ifndef TROLLEY_MAP_SERVER_MAP_SERVER_SETTINGS_H
#define TROLLEY_MAP_SERVER_MAP_SERVER_SETTINGS_H

/// @file map_server_settings.h
/// MapServerNodelet's parameters and their table (no ROS): ~map_file (required), ~frame_id.

#include <string>

#include "trolley_common/param_table.h"

namespace trolley_map_server
{

struct MapServerSettings
{
  std::string map_file;           ///< map_server YAML of the map (required)
  std::string frame_id{ "map" };  ///< frame of /map
};

inline const trolley::ParamTable<MapServerSettings>& mapServerSettingsTable()
{
  using S = MapServerSettings;
  static const auto t = trolley::ParamTable<S>()
                            .add("map_file", &S::map_file, "map_server YAML of the map", trolley::nonEmpty())
                            .required()
                            .add("frame_id", &S::frame_id, "frame of /map", trolley::nonEmpty());
  return t;
}

}  // namespace trolley_map_server

#endif  // TROLLEY_MAP_SERVER_MAP_SERVER_SETTINGS_H
