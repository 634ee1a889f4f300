/// TrackingPathPublisherNodelet: publishes the paper's tracking reference path (trackingPath() of the
/// core) once, latched, on /trolley/global_path in the map frame. The end-to-end tracking experiment
/// uses it instead of the global planner.

#include <nav_msgs/Path.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "trolley_common/ros_conversions.h"
#include "trolley_common/ros_param_table.h"
#include "trolley_nmpc/nmpc_param_table.h"
#include "trolley_nmpc/reference_path.h"

namespace trolley_nmpc
{

class TrackingPathPublisherNodelet : public nodelet::Nodelet
{
public:
  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    TrackingPathSettings cfg;
    std::vector<Pose2> wp;
    try
    {
      cfg = trolley::loadParams(pnh, trackingPathTable());  // finite numbers of the right type, or it throws
      wp = trackingPath({ cfg.start_x, cfg.start_y, cfg.start_heading_deg * M_PI / 180.0 }, cfg.curvature,
                        cfg.sweep_deg * M_PI / 180.0, cfg.waypoints);
    }
    catch (const std::invalid_argument& e)
    {
      NODELET_FATAL("tracking_path_publisher: %s; nothing published", e.what());
      throw;
    }
    std_msgs::Header header;
    header.frame_id = cfg.frame_id;
    header.stamp = ros::Time::now();
    const nav_msgs::Path path = trolley::toPathMsg(
        header, wp.size(), [&wp](std::size_t k) { return trolley::toPoseMsg(wp[k].x, wp[k].y, wp[k].theta); });
    pub_ = nh.advertise<nav_msgs::Path>("trolley/global_path", 1, true);
    pub_.publish(path);
    NODELET_INFO("tracking_path_publisher: %zu waypoints from (%.2f, %.2f) to (%.3f, %.3f) in '%s'", wp.size(),
                 wp.front().x, wp.front().y, wp.back().x, wp.back().y, cfg.frame_id.c_str());
  }

private:
  ros::Publisher pub_;
};

}  // namespace trolley_nmpc

PLUGINLIB_EXPORT_CLASS(trolley_nmpc::TrackingPathPublisherNodelet, nodelet::Nodelet)
