/// TrackingPathPublisherNodelet: publishes the paper's tracking reference path (trackingPath() of the
/// core) once, latched, on /trolley/global_path in the map frame. The end-to-end tracking experiment
/// uses it instead of the global planner.

#include <nav_msgs/Path.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>

#include <cmath>
#include <stdexcept>
#include <string>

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
    std::string frame_id = "map";
    double x = 0.0, y = 0.0, heading_deg = 0.41, curvature = 0.44, sweep_deg = 85.24;
    int waypoints = 30;
    pnh.param("frame_id", frame_id, frame_id);
    pnh.param("start_x", x, x);
    pnh.param("start_y", y, y);
    pnh.param("start_heading_deg", heading_deg, heading_deg);
    pnh.param("curvature", curvature, curvature);
    pnh.param("sweep_deg", sweep_deg, sweep_deg);
    pnh.param("waypoints", waypoints, waypoints);
    std::vector<Pose2> wp;
    try
    {
      if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(heading_deg))
        throw std::invalid_argument("start_x, start_y and start_heading_deg must be finite");
      wp = trackingPath({ x, y, heading_deg * M_PI / 180.0 }, curvature, sweep_deg * M_PI / 180.0, waypoints);
    }
    catch (const std::invalid_argument& e)
    {
      NODELET_FATAL("tracking_path_publisher: %s; nothing published", e.what());
      return;
    }
    nav_msgs::Path path;
    path.header.frame_id = frame_id;
    path.header.stamp = ros::Time::now();
    for (const Pose2& p : wp)
    {
      geometry_msgs::PoseStamped ps;
      ps.header = path.header;
      ps.pose.position.x = p.x;
      ps.pose.position.y = p.y;
      tf2::Quaternion q;
      q.setRPY(0.0, 0.0, p.theta);
      ps.pose.orientation = tf2::toMsg(q);
      path.poses.push_back(ps);
    }
    pub_ = nh.advertise<nav_msgs::Path>("trolley/global_path", 1, true);
    pub_.publish(path);
    NODELET_INFO("tracking_path_publisher: %zu waypoints from (%.2f, %.2f) to (%.3f, %.3f) in '%s'", wp.size(),
                 wp.front().x, wp.front().y, wp.back().x, wp.back().y, frame_id.c_str());
  }

private:
  ros::Publisher pub_;
};

}  // namespace trolley_nmpc

PLUGINLIB_EXPORT_CLASS(trolley_nmpc::TrackingPathPublisherNodelet, nodelet::Nodelet)
