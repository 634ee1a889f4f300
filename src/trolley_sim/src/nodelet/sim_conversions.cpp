#include "sim_conversions.h"

#include <algorithm>
#include <cmath>

#include <sensor_msgs/point_cloud2_iterator.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>

namespace trolley_sim
{

geometry_msgs::Quaternion yawToMsg(double yaw)
{
  tf2::Quaternion q;
  q.setRPY(0.0, 0.0, yaw);
  return tf2::toMsg(q);
}

tf2::Transform toTf(const Pose2& p)
{
  tf2::Quaternion q;
  q.setRPY(0.0, 0.0, p.yaw);
  return tf2::Transform(q, tf2::Vector3(p.x, p.y, 0.0));
}

geometry_msgs::Pose2D toPose2D(const Pose2& p)
{
  geometry_msgs::Pose2D m;
  m.x = p.x;
  m.y = p.y;
  m.theta = p.yaw;
  return m;
}

trolley_msgs::SimEvent toMsg(const Event& e, const ros::Time& stamp)
{
  trolley_msgs::SimEvent m;
  m.header.stamp = stamp;
  m.header.frame_id = "map";
  switch (e.type)
  {
    case Event::Type::Collision:
      m.type = trolley_msgs::SimEvent::COLLISION;
      break;
    case Event::Type::Detached:
      m.type = trolley_msgs::SimEvent::DETACHED;
      break;
    case Event::Type::FaultInjected:
      m.type = trolley_msgs::SimEvent::FAULT_INJECTED;
      break;
    case Event::Type::Info:
      m.type = trolley_msgs::SimEvent::INFO;
      break;
    case Event::Type::DriveStopped:
      m.type = trolley_msgs::SimEvent::DRIVE_STOPPED;
      break;
    case Event::Type::Runaway:
      m.type = trolley_msgs::SimEvent::RUNAWAY;
      break;
  }
  m.body_a = e.body_a;
  m.body_b = e.body_b;
  m.position.x = e.where.x;
  m.position.y = e.where.y;
  m.value = e.value;
  m.description = e.description;
  return m;
}

nav_msgs::Odometry toOdometry(const RobotState& s, const std::string& robot, const ros::Time& stamp)
{
  nav_msgs::Odometry m;
  m.header.stamp = stamp;
  m.header.frame_id = robot + "/odom";
  m.child_frame_id = robot + "/base_link";
  m.pose.pose.position.x = s.odom.x;
  m.pose.pose.position.y = s.odom.y;
  m.pose.pose.orientation = yawToMsg(s.odom.yaw);
  m.twist.twist.linear.x = s.odom_v;
  m.twist.twist.angular.z = s.odom_omega;
  // Growing with distance in reality; constant small values as a driver would report.
  for (int k : { 0, 7, 14, 21, 28, 35 })
  {
    m.pose.covariance[static_cast<std::size_t>(k)] = 1e-3;
    m.twist.covariance[static_cast<std::size_t>(k)] = 1e-3;
  }
  return m;
}

sensor_msgs::JointState toWheelState(const RobotState& s, const std::string& robot, const ros::Time& stamp)
{
  sensor_msgs::JointState m;
  m.header.stamp = stamp;
  m.name = { robot + "/left_wheel_joint", robot + "/right_wheel_joint" };
  m.position = { s.wheel_pos[0], s.wheel_pos[1] };
  m.velocity = { s.wheel_vel[0], s.wheel_vel[1] };
  return m;
}

trolley_msgs::AssemblyState toTruth(const RobotState& L, const RobotState& F, const StackState& st,
                                    const ros::Time& stamp)
{
  trolley_msgs::AssemblyState m;
  m.header.stamp = stamp;
  m.header.frame_id = "map";
  m.leader = toPose2D(L.pose);
  m.follower = toPose2D(F.pose);
  m.reference.x = 0.5 * (L.pose.x + F.pose.x);
  m.reference.y = 0.5 * (L.pose.y + F.pose.y);
  m.reference.theta = std::atan2(L.pose.y - F.pose.y, L.pose.x - F.pose.x);
  m.v_leader = L.v;
  m.omega_leader = L.omega;
  m.v_follower = F.v;
  m.omega_follower = F.omega;
  m.l = st.l;
  m.r = st.r;
  m.e_p = st.e_p;
  m.phi_leader = st.phi_leader;
  m.phi_follower = st.phi_follower;
  m.valid = true;
  m.status = st.attached ? "ground truth" : "ground truth: stack detached";
  return m;
}

trolley_msgs::ObstacleArray toObstacles(const std::vector<Person>& people, double radius, const ros::Time& stamp)
{
  trolley_msgs::ObstacleArray m;
  m.header.stamp = stamp;
  m.header.frame_id = "map";
  for (const Person& p : people)
  {
    if (p.gone)
      continue;
    trolley_msgs::Obstacle o;
    o.id = static_cast<uint32_t>(p.id);
    o.classification = trolley_msgs::Obstacle::CLASS_PERSON;
    o.position.x = p.position.x;
    o.position.y = p.position.y;
    o.velocity.x = p.velocity.x;
    o.velocity.y = p.velocity.y;
    o.radius = radius;
    o.confidence = 1.0;
    m.obstacles.push_back(o);
  }
  return m;
}

visualization_msgs::MarkerArray toMarkers(const Simulator& sim, const ros::Time& stamp, double lifetime)
{
  visualization_msgs::MarkerArray arr;
  auto base = [&](const char* ns, int id, int type) {
    visualization_msgs::Marker mk;
    mk.header.stamp = stamp;
    mk.header.frame_id = "map";
    mk.ns = ns;
    mk.id = id;
    mk.type = type;
    mk.action = visualization_msgs::Marker::ADD;
    mk.lifetime = ros::Duration(lifetime);
    mk.color.a = 0.8f;
    return mk;
  };
  const trolley::AssemblyParams& a = sim.assembly();
  int id = 0;
  for (const Person& p : sim.people())
  {
    auto mk = base("people", id++, visualization_msgs::Marker::CYLINDER);
    if (p.gone)
      mk.action = visualization_msgs::Marker::DELETE;
    mk.pose.position.x = p.position.x;
    mk.pose.position.y = p.position.y;
    mk.pose.position.z = 0.5 * sim.params().people.height;
    mk.pose.orientation.w = 1.0;
    mk.scale.x = mk.scale.y = 2.0 * sim.params().people.radius;
    mk.scale.z = sim.params().people.height;
    mk.color.r = mk.color.g = mk.color.b = 0.5f;
    arr.markers.push_back(mk);
  }
  const StackState& st = sim.stack();
  auto box = [&](const char* ns, int bid, const OrientedBox& b, double h, float r, float g, float bl) {
    auto mk = base(ns, bid, visualization_msgs::Marker::CUBE);
    mk.pose.position.x = b.centre.x;
    mk.pose.position.y = b.centre.y;
    mk.pose.position.z = 0.5 * h;
    mk.pose.orientation = yawToMsg(b.yaw);
    mk.scale.x = 2.0 * b.half_length;
    mk.scale.y = 2.0 * b.half_width;
    mk.scale.z = h;
    mk.color.r = r;
    mk.color.g = g;
    mk.color.b = bl;
    arr.markers.push_back(mk);
  };
  box("stack", 0, st.body, a.trolley_height, st.attached ? 0.1f : 1.0f, st.attached ? 0.8f : 0.1f, 0.1f);
  box("robots", 0, sim.robotBody(RobotId::Leader), sim.params().robot.height, 0.1f, 0.3f, 1.0f);
  box("robots", 1, sim.robotBody(RobotId::Follower), sim.params().robot.height, 1.0f, 0.2f, 0.2f);
  // the scenario's unmapped objects: present ones drawn, removed (or not yet placed) ones deleted
  const std::vector<SceneObject> present = sim.presentObjects();
  for (std::size_t i = 0; i < sim.scenario().objects.size(); ++i)
  {
    const SceneObject& o = sim.scenario().objects[i];
    bool here = false;
    for (const SceneObject& p : present)
      here = here || p.name == o.name;
    const std::size_t before = arr.markers.size();
    if (o.shape == SceneObject::Shape::Box)
    {
      box("objects", static_cast<int>(i), objectBox(o), o.height, 0.9f, 0.6f, 0.1f);
    }
    else
    {
      auto c = base("objects", static_cast<int>(i), visualization_msgs::Marker::CYLINDER);
      c.pose.position.x = o.pose.x;
      c.pose.position.y = o.pose.y;
      c.pose.position.z = 0.5 * o.height;
      c.pose.orientation.w = 1.0;
      c.scale.x = c.scale.y = 2.0 * o.radius;
      c.scale.z = o.height;
      c.color.r = 0.9f;
      c.color.g = 0.6f;
      c.color.b = 0.1f;
      arr.markers.push_back(c);
    }
    if (!here && arr.markers.size() > before)
      arr.markers.back().action = visualization_msgs::Marker::DELETE;
  }
  auto mk = base("marker", 0, visualization_msgs::Marker::CYLINDER);
  mk.pose.position.x = sim.robot(RobotId::Leader).pose.x;
  mk.pose.position.y = sim.robot(RobotId::Leader).pose.y;
  mk.pose.position.z = 0.5 * (a.marker_z_min + a.marker_z_max);
  mk.pose.orientation.w = 1.0;
  mk.scale.x = mk.scale.y = 2.0 * a.marker_radius;
  mk.scale.z = a.marker_z_max - a.marker_z_min;
  mk.color.r = mk.color.g = 1.0f;
  arr.markers.push_back(mk);
  return arr;
}

geometry_msgs::PoseWithCovarianceStamped toLocalization(const PendingLocalization& p, const LocalizationParams& lp,
                                                        const ros::Time& stamp)
{
  geometry_msgs::PoseWithCovarianceStamped m;
  m.header.stamp = stamp;
  m.header.frame_id = "map";
  m.pose.pose.position.x = p.estimate.x;
  m.pose.pose.position.y = p.estimate.y;
  m.pose.pose.orientation = yawToMsg(p.estimate.yaw);
  const double sp = std::max(lp.position_sigma, 1e-3), sy = std::max(lp.yaw_sigma, 1e-3);
  m.pose.covariance[0] = m.pose.covariance[7] = sp * sp;
  m.pose.covariance[14] = m.pose.covariance[21] = m.pose.covariance[28] = 1e6;  // z, roll, pitch unused
  m.pose.covariance[35] = sy * sy;
  return m;
}

void toCloud(const std::vector<LidarPoint>& pts, const std::string& frame, const ros::Time& stamp,
             sensor_msgs::PointCloud2& cloud)
{
  cloud.header.stamp = stamp;
  cloud.header.frame_id = frame;
  sensor_msgs::PointCloud2Modifier mod(cloud);
  mod.setPointCloud2Fields(5, "x", 1, sensor_msgs::PointField::FLOAT32, "y", 1, sensor_msgs::PointField::FLOAT32, "z",
                           1, sensor_msgs::PointField::FLOAT32, "intensity", 1, sensor_msgs::PointField::FLOAT32,
                           "ring", 1, sensor_msgs::PointField::UINT16);
  mod.resize(pts.size());
  cloud.height = 1;
  cloud.width = static_cast<uint32_t>(pts.size());
  cloud.is_dense = true;
  sensor_msgs::PointCloud2Iterator<float> x(cloud, "x"), y(cloud, "y"), z(cloud, "z"), in(cloud, "intensity");
  sensor_msgs::PointCloud2Iterator<uint16_t> ring(cloud, "ring");
  for (const LidarPoint& p : pts)
  {
    *x = p.x;
    *y = p.y;
    *z = p.z;
    *in = p.intensity;
    *ring = p.ring;
    ++x;
    ++y;
    ++z;
    ++in;
    ++ring;
  }
}

}  // namespace trolley_sim
