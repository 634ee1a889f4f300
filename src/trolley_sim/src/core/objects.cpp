/// @file objects.cpp
/// The scenario's unmapped objects (scenario.h, SceneObject): their geometry and when they are in the
/// scene. The simulator puts the present ones in the LiDAR scans, the collision checks and the people's
/// bodies (simulator.cpp, simulator_checks.cpp).

#include <cmath>
#include <sstream>

#include "trolley_sim/simulator.h"

namespace trolley_sim
{

OrientedBox objectBox(const SceneObject& o)
{
  const Vec2 c{ o.pose.x, o.pose.y };
  if (o.shape == SceneObject::Shape::Disc)
    return { c, 0.0, o.radius, o.radius };
  return { c, o.pose.yaw, 0.5 * o.length, 0.5 * o.width };
}

double distanceToObject(const SceneObject& o, const Vec2& p)
{
  if (o.shape == SceneObject::Shape::Disc)
    return std::max(0.0, std::hypot(p.x - o.pose.x, p.y - o.pose.y) - o.radius);
  return distanceToBox(objectBox(o), p);
}

bool objectOverlapsBox(const SceneObject& o, const OrientedBox& b)
{
  if (o.shape == SceneObject::Shape::Disc)
    return distanceToBox(b, { o.pose.x, o.pose.y }) < o.radius;
  return boxesOverlap(objectBox(o), b);
}

std::vector<SceneObject> Simulator::presentObjects() const
{
  std::vector<SceneObject> out;
  for (std::size_t i = 0; i < scenario_.objects.size(); ++i)
    if (i < object_present_.size() && object_present_[i])
      out.push_back(scenario_.objects[i]);
  return out;
}

void Simulator::updateObjects()
{
  object_present_.resize(scenario_.objects.size(), 0);
  for (std::size_t i = 0; i < scenario_.objects.size(); ++i)
  {
    const SceneObject& o = scenario_.objects[i];
    const char now = o.presentAt(time_) ? 1 : 0;
    if (now == object_present_[i])
      continue;
    object_present_[i] = now;
    Event e;
    e.time = time_;
    e.type = Event::Type::Info;
    e.body_a = "object_" + o.name;
    e.where = { o.pose.x, o.pose.y };
    std::ostringstream os;
    if (now)
    {
      os << "object " << o.name << " appears at (" << o.pose.x << ", " << o.pose.y << ") ("
         << (o.shape == SceneObject::Shape::Box ? "box" : "disc") << ", not in the map)";
      if (o.remove_time >= 0.0)
        os << " until t = " << o.remove_time << " s";
    }
    else
    {
      os << "object " << o.name << " removed from (" << o.pose.x << ", " << o.pose.y << ")";
    }
    e.description = os.str();
    events_.push_back(e);
  }
}

}  // namespace trolley_sim
