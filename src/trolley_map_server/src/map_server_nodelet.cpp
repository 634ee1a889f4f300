/// @file map_server_nodelet.cpp
/// trolley_map_server/MapServerNodelet: loads a map_server-format map (trolley::loadMap()) once
/// and publishes it latched on `map` (nav_msgs/OccupancyGrid) and `map_metadata`
/// (nav_msgs/MapMetaData), and serves it on `static_map` (nav_msgs/GetMap), as map_server does.
///
/// Parameters (private): `map_file` (string, required): path of the map YAML; `frame_id`
/// (string, default "map", not empty). A bad file (missing, malformed YAML, truncated or short
/// image, a map without a single free cell) or a bad parameter is reported with one FATAL naming
/// the file and the field (or the parameter), and onInit() throws: the manager's load_nodelet then
/// fails, so spawn_nodelet exits non-zero and ends the launch (no launch waits on a map that never
/// comes).

#include <nav_msgs/GetMap.h>
#include <nav_msgs/MapMetaData.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>

#include <algorithm>
#include <stdexcept>
#include <string>

#include "trolley_common/ros_conversions.h"
#include "trolley_common/ros_param_table.h"
#include "trolley_map_server/map_loader.h"
#include "trolley_map_server/map_server_settings.h"

namespace trolley_map_server
{

class MapServerNodelet : public nodelet::Nodelet
{
public:
  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    MapServerSettings settings;
    trolley::Grid grid;
    try
    {
      settings = trolley::loadParams(pnh, mapServerSettingsTable());
      grid = trolley::loadMap(settings.map_file);
      if (std::none_of(grid.data.begin(), grid.data.end(), [](int8_t c) { return c == 0; }))
        throw trolley::MapLoadError(settings.map_file, "image",
                                    "the map has no free cell (" + std::to_string(grid.width) + " x " +
                                        std::to_string(grid.height) +
                                        " cells, all occupied or unknown): nothing can be planned on it");
    }
    catch (const std::exception& e)  // MapLoadError, ParamError
    {
      NODELET_FATAL("map server: cannot start: %s", e.what());
      throw std::runtime_error(std::string("map server: ") + e.what());
    }

    map_.map = trolley::toMsg(grid);
    map_.map.header.frame_id = settings.frame_id;
    map_.map.header.stamp = ros::Time::now();
    map_.map.info.map_load_time = map_.map.header.stamp;

    map_pub_ = nh.advertise<nav_msgs::OccupancyGrid>("map", 1, true);
    meta_pub_ = nh.advertise<nav_msgs::MapMetaData>("map_metadata", 1, true);
    service_ = nh.advertiseService("static_map", &MapServerNodelet::getMap, this);
    map_pub_.publish(map_.map);
    meta_pub_.publish(map_.map.info);
    NODELET_INFO("map server: %s: %d x %d cells at %.3f m/cell, origin (%.3f, %.3f, %.3f), frame '%s'",
                 settings.map_file.c_str(), grid.width, grid.height, grid.resolution, grid.origin_x, grid.origin_y,
                 grid.origin_yaw, settings.frame_id.c_str());
  }

private:
  bool getMap(nav_msgs::GetMap::Request& /*req*/, nav_msgs::GetMap::Response& res)
  {
    res = map_;
    return true;
  }

  nav_msgs::GetMap::Response map_;
  ros::Publisher map_pub_;
  ros::Publisher meta_pub_;
  ros::ServiceServer service_;
};

}  // namespace trolley_map_server

PLUGINLIB_EXPORT_CLASS(trolley_map_server::MapServerNodelet, nodelet::Nodelet)
