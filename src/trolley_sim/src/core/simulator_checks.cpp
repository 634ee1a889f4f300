/// @file simulator_checks.cpp
/// Simulator's supervision after each step: scenario faults announced, runaway robots (moving
/// without a controller), stack detachment and collisions, each as an Event.

#include "trolley_sim/simulator.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace trolley_sim
{

void Simulator::announceFaults()
{
  for (std::size_t i = 0; i < scenario_.faults.size(); ++i)
  {
    const Fault& f = scenario_.faults[i];
    FaultPhase& phase = fault_phase_[i];
    const bool start = phase == FaultPhase::Pending && reached(f.time);
    const bool end = phase != FaultPhase::Ended && f.duration > 0.0 && reached(f.time + f.duration);
    if (!start && !end)
      continue;
    const RobotState& r = robots_[f.robot == "leader" ? 0 : 1];
    Event e;
    e.time = time_;
    e.type = Event::Type::FaultInjected;
    e.body_a = f.robot;
    e.body_b = faultTypeName(f.type);
    e.where = { r.pose.x, r.pose.y };
    e.value = f.duration;
    std::ostringstream os;
    if (start)
    {
      os << "fault start: " << faultTypeName(f.type) << " on " << f.robot << " for ";
      if (f.duration > 0.0)
        os << f.duration << " s";
      else
        os << "the rest of the run";
      if (f.type == Fault::Type::LocalizationJump)
        os << " (dx " << f.dx << " m, dy " << f.dy << " m, dyaw " << f.dyaw << " rad)";
      else if (f.type == Fault::Type::SlipBurst)
        os << " (slip x " << f.factor << ")";
      e.description = os.str();
      events_.push_back(e);
      phase = FaultPhase::Active;
    }
    if (end)  // (a fault of a duration shorter than dt starts and ends in the same step)
    {
      os.str("");
      os << "fault end: " << faultTypeName(f.type) << " on " << f.robot << " after " << f.duration << " s";
      e.description = os.str();
      events_.push_back(e);
      phase = FaultPhase::Ended;
    }
  }
}
void Simulator::checkRunaway()
{
  const RunawayParams& q = p_.runaway;
  for (std::size_t i = 0; i < 2; ++i)
  {
    RobotState& s = robots_[i];
    Drive& d = drives_[i];
    const double cmd_age = time_ - d.cmd_vel_heard, odom_age = time_ - d.odom_heard;
    const bool no_planner = cmd_age > q.controller_timeout;
    const bool no_driver = mode_ == ActuationMode::Driver && odom_age > q.controller_timeout;
    const bool moving = std::fabs(s.v) > q.speed || std::fabs(s.omega) > q.yaw_rate;
    const std::string name = robotName(static_cast<RobotId>(i));
    if (moving && (no_planner || no_driver))
    {
      if (d.uncontrolled_since < 0.0)
        d.uncontrolled_since = time_;
      if (!s.runaway && time_ - d.uncontrolled_since >= q.time - 1e-9)
      {
        s.runaway = true;
        Event e;
        e.time = time_;
        e.type = Event::Type::Runaway;
        e.body_a = name;
        e.where = { s.pose.x, s.pose.y };
        e.value = std::fabs(s.v);
        std::ostringstream os;
        os << "runaway: the " << name << " moves (v " << s.v << " m/s, omega " << s.omega << " rad/s) for "
           << time_ - d.uncontrolled_since << " s without a controller (";
        if (no_planner)
          os << (d.cmd_vel_heard < -1e8 ? std::string("no cmd_vel ever")
                                        : "last cmd_vel " + std::to_string(cmd_age) + " s ago");
        if (no_planner && no_driver)
          os << ", ";
        if (no_driver)
          os << (d.odom_heard < -1e8 ? std::string("no base driver odom ever")
                                     : "last base driver odom " + std::to_string(odom_age) + " s ago");
        os << ")";
        e.description = os.str();
        events_.push_back(e);
      }
      continue;
    }
    if (s.runaway)
    {
      Event e;
      e.time = time_;
      e.type = Event::Type::Info;
      e.body_a = name;
      e.where = { s.pose.x, s.pose.y };
      e.value = time_ - d.uncontrolled_since;
      e.description = "runaway of the " + name + " ended after " + std::to_string(e.value) + " s (" +
                      (moving ? "its controller is back" : "it stopped") + ")";
      events_.push_back(e);
    }
    s.runaway = false;
    d.uncontrolled_since = -1.0;
  }
}

void Simulator::checkDetachment()
{
  if (!p_.stack.enabled || !stack_.attached)
    return;
  const double phis[2] = { stack_.phi_leader, stack_.phi_follower };
  std::string why;
  double value = 0.0;
  if (std::fabs(stack_.e_p) > p_.stack.detach_distance)
  {
    value = stack_.e_p;
    why = "|e_p| = " + std::to_string(std::fabs(stack_.e_p)) + " m exceeds " +
          std::to_string(p_.stack.detach_distance) + " m";
  }
  else
  {
    for (int i = 0; i < 2; ++i)
      if (std::fabs(phis[i]) > p_.stack.detach_bearing)
      {
        value = phis[i];
        why = std::string("bearing of the ") + robotName(static_cast<RobotId>(i)) + " " + std::to_string(phis[i]) +
              " rad exceeds " + std::to_string(p_.stack.detach_bearing) + " rad";
        break;
      }
  }
  if (why.empty())
    return;
  stack_.attached = false;
  Event e;
  e.time = time_;
  e.type = Event::Type::Detached;
  e.body_a = "stack";
  e.body_b = std::fabs(stack_.e_p) > p_.stack.detach_distance
                 ? ""
                 : (std::fabs(phis[0]) > p_.stack.detach_bearing ? "leader" : "follower");
  e.where = stack_.body.centre;
  e.value = value;
  e.description = "stack detached: " + why;
  events_.push_back(e);
}

void Simulator::contact(const std::string& a, const std::string& b, const Vec2& where, std::set<std::string>& now)
{
  const std::string key = a + "|" + b;
  now.insert(key);
  if (contacts_.count(key))
    return;
  Event e;
  e.time = time_;
  e.type = Event::Type::Collision;
  e.body_a = a;
  e.body_b = b;
  e.where = where;
  e.description = a + " collides with " + b;
  events_.push_back(e);
}

void Simulator::checkCollisions()
{
  std::set<std::string> now;
  const OrientedBox bodies[3] = { robotBody(RobotId::Leader), robotBody(RobotId::Follower), stack_.body };
  const char* names[3] = { "leader", "follower", "stack" };
  const int nbodies = p_.stack.enabled ? 3 : 2;
  const double res = world_.empty() ? 0.0 : world_.grid().resolution;
  for (int i = 0; i < nbodies; ++i)
  {
    const double bound = std::hypot(bodies[i].half_length, bodies[i].half_width) + res;
    if (world_.wallDistance(bodies[i].centre) <= bound)
    {
      Vec2 where;
      if (world_.boxHitsWall(bodies[i], &where))
        contact(names[i], "wall", where, now);
    }
  }
  if (boxesOverlap(bodies[0], bodies[1]))
    contact("leader", "follower",
            { 0.5 * (bodies[0].centre.x + bodies[1].centre.x), 0.5 * (bodies[0].centre.y + bodies[1].centre.y) }, now);
  const std::vector<SceneObject> objects = presentObjects();
  for (const SceneObject& o : objects)
    for (int i = 0; i < nbodies; ++i)
      if (objectOverlapsBox(o, bodies[i]))
        contact(names[i], "object_" + o.name, { o.pose.x, o.pose.y }, now);
  const double R = p_.people.radius;
  const auto& people = crowd_.people();
  for (std::size_t k = 0; k < people.size(); ++k)
  {
    const Person& pk = people[k];
    if (pk.gone)
      continue;  // not in the scene (parked outside the map before entering / after leaving)
    const std::string name = "person_" + std::to_string(pk.id);
    for (int i = 0; i < nbodies; ++i)
      if (distanceToBox(bodies[i], pk.position) < R)
        contact(names[i], name, pk.position, now);
    for (const SceneObject& o : objects)
      if (distanceToObject(o, pk.position) < R)
        contact(name, "object_" + o.name, pk.position, now);
    Vec2 where;
    if (world_.wallDistance(pk.position) <= R + res && world_.discHitsWall(pk.position, R, &where))
      contact(name, "wall", where, now);
    for (std::size_t j = k + 1; j < people.size(); ++j)
    {
      const Person& pj = people[j];
      if (!pj.gone && std::hypot(pk.position.x - pj.position.x, pk.position.y - pj.position.y) < 2.0 * R)
        contact(name, "person_" + std::to_string(pj.id),
                { 0.5 * (pk.position.x + pj.position.x), 0.5 * (pk.position.y + pj.position.y) }, now);
    }
  }
  contacts_.swap(now);
}

std::vector<Event> Simulator::takeEvents()
{
  std::vector<Event> out;
  out.swap(events_);
  return out;
}

}  // namespace trolley_sim
