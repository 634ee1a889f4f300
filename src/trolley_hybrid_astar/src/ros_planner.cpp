// Message and parameter conversions of PlannerNodelet (ros_planner.h). ROS types only, no algorithm.
#include "ros_planner.h"

#include <set>
#include <string>
#include <vector>

#include <tf2/LinearMath/Quaternion.h>

namespace trolley_hybrid_astar
{

namespace
{

ParamValue toParamValue(XmlRpc::XmlRpcValue& v)
{
  switch (v.getType())
  {
    case XmlRpc::XmlRpcValue::TypeInt:
      return ParamValue::ofInt(static_cast<int>(v));
    case XmlRpc::XmlRpcValue::TypeDouble:
      return ParamValue::ofDouble(static_cast<double>(v));
    case XmlRpc::XmlRpcValue::TypeBoolean:
      return ParamValue::ofBool(static_cast<bool>(v));
    case XmlRpc::XmlRpcValue::TypeString:
      return ParamValue::ofString(static_cast<std::string>(v));
    case XmlRpc::XmlRpcValue::TypeArray:
      return ParamValue::other("a list");
    case XmlRpc::XmlRpcValue::TypeStruct:
      return ParamValue::other("a dictionary");
    default:
      return ParamValue::other("a value of another type");
  }
}

}  // namespace

/// Reads every key of the parameter table from the private namespace (param_table.h): a wrong type
/// or an out-of-range value throws std::invalid_argument naming the key.
PlannerConfig loadConfig(const ros::NodeHandle& pnh)
{
  PlannerConfig config;
  std::vector<std::string> missing;
  for (const std::string& key : plannerParamKeys())
  {
    XmlRpc::XmlRpcValue v;
    if (!pnh.getParam(key, v))
    {
      missing.push_back(key);
      continue;
    }
    setPlannerParam(config, key, toParamValue(v));
  }
  config.validate();
  if (!missing.empty())
  {
    std::string list;
    for (const std::string& key : missing)
      list += (list.empty() ? "" : ", ") + key;
    ROS_WARN("trolley planner: %zu parameters not set under %s (is config/planner.yaml loaded?), using their "
             "defaults: %s",
             missing.size(), pnh.getNamespace().c_str(), list.c_str());
  }
  // A key we do not know is most likely a typo of one we do: say so.
  const std::vector<std::string> keys = plannerParamKeys();
  const std::set<std::string> known(keys.begin(), keys.end());
  std::vector<std::string> names;
  ros::param::getParamNames(names);
  const std::string prefix = pnh.getNamespace() + "/";
  const std::string replanning = prefix + "replanning/";  // its own table (replan.h)
  for (const std::string& name : names)
    if (name.compare(0, prefix.size(), prefix) == 0 && name.compare(0, replanning.size(), replanning) != 0 &&
        !known.count(name.substr(prefix.size())))
      ROS_WARN("trolley planner: unknown parameter '%s' ignored", name.c_str());
  return config;
}

uint8_t toResultCode(PlanCode c)
{
  switch (c)
  {
    case PlanCode::SUCCEEDED:
      return Result::SUCCEEDED;
    case PlanCode::GOAL_IN_COLLISION:
      return Result::GOAL_IN_COLLISION;
    case PlanCode::GOAL_OUTSIDE_MAP:
      return Result::GOAL_OUTSIDE_MAP;
    case PlanCode::START_IN_COLLISION:
      return Result::START_IN_COLLISION;
    case PlanCode::NO_PATH:
      return Result::NO_PATH;
    case PlanCode::TIMEOUT:
      return Result::TIMEOUT;
    case PlanCode::NO_MAP:
      return Result::NO_MAP;
    case PlanCode::INVALID_INPUT:
      return Result::INVALID_GOAL;
  }
  return Result::NO_PATH;
}

nav_msgs::Path toPathMsg(const std::vector<Pose2>& path, const std::string& frame, const ros::Time& stamp)
{
  nav_msgs::Path msg;
  msg.header.frame_id = frame;
  msg.header.stamp = stamp;
  msg.poses.reserve(path.size());
  for (const auto& p : path)
  {
    geometry_msgs::PoseStamped ps;
    ps.header = msg.header;
    ps.pose.position.x = p.x;
    ps.pose.position.y = p.y;
    tf2::Quaternion q;
    q.setRPY(0.0, 0.0, p.theta);
    ps.pose.orientation.x = q.x();
    ps.pose.orientation.y = q.y();
    ps.pose.orientation.z = q.z();
    ps.pose.orientation.w = q.w();
    msg.poses.push_back(ps);
  }
  return msg;
}

/// A goal of the action as the core's ROS-free request.
GoalRequest toRequest(const trolley_msgs::TransportGoal& g)
{
  GoalRequest r;
  r.frame_id = g.goal.header.frame_id;
  r.x = g.goal.pose.position.x;
  r.y = g.goal.pose.position.y;
  r.qx = g.goal.pose.orientation.x;
  r.qy = g.goal.pose.orientation.y;
  r.qz = g.goal.pose.orientation.z;
  r.qw = g.goal.pose.orientation.w;
  r.position_tolerance = g.position_tolerance;
  return r;
}

}  // namespace trolley_hybrid_astar
