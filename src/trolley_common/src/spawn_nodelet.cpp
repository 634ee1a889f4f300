/// spawn_nodelet TYPE MANAGER [ARGS...]: loads a nodelet into a running manager, as `nodelet load`
/// does, then exits instead of staying alive as a loader process. Remappings and the node name given
/// to this process (roslaunch's <node name=... > and <remap>) become the nodelet's; its private
/// parameters are those set under the same name. No bond: the nodelet lives as long as its manager.
///
/// Why: with /use_sim_time every ROS process receives /clock (100 Hz of sim time), and a loader per
/// nodelet that does nothing else cost 14 % of the CPU of a simulated run on 2 cores (ten loaders).
/// Exit status 0 when the manager loaded the nodelet, 1 otherwise (the reason in the log).
#include <nodelet/NodeletLoad.h>
#include <ros/ros.h>

#include <string>
#include <vector>

int main(int argc, char** argv)
{
  ros::init(argc, argv, "spawn_nodelet");
  std::vector<std::string> args;
  ros::removeROSArgs(argc, argv, args);
  if (args.size() < 3)
  {
    ROS_FATAL("usage: spawn_nodelet pkg/Type manager [args...] (got %zu arguments)", args.size() - 1);
    return 1;
  }
  const std::string type = args[1], manager = args[2];
  ros::NodeHandle nh;
  nodelet::NodeletLoad srv;
  srv.request.name = ros::this_node::getName();
  srv.request.type = type;
  srv.request.my_argv.assign(args.begin() + 3, args.end());
  for (const auto& remap : ros::names::getRemappings())
  {
    srv.request.remap_source_args.push_back(remap.first);
    srv.request.remap_target_args.push_back(remap.second);
  }
  double timeout = 60.0;  // [s] wall time for the manager to come up
  ros::param::get("~spawn_timeout", timeout);
  ros::ServiceClient client = nh.serviceClient<nodelet::NodeletLoad>(manager + "/load_nodelet");
  if (!client.waitForExistence(ros::Duration(timeout)))
  {
    ROS_FATAL("spawn_nodelet: no manager '%s' (service %s/load_nodelet) within %.0f s; %s of type %s not loaded",
              manager.c_str(), manager.c_str(), timeout, srv.request.name.c_str(), type.c_str());
    return 1;
  }
  if (!client.call(srv) || !srv.response.success)
  {
    ROS_FATAL("spawn_nodelet: manager '%s' failed to load %s of type %s (see the manager's log)", manager.c_str(),
              srv.request.name.c_str(), type.c_str());
    return 1;
  }
  ROS_INFO("spawn_nodelet: %s (%s) loaded into %s", srv.request.name.c_str(), type.c_str(), manager.c_str());
  return 0;
}
