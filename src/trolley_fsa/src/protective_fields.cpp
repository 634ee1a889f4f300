#include "trolley_fsa/protective_fields.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace trolley_fsa
{
namespace
{
bool finitePose(const Pose2& p)
{
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.theta);
}

Pose2 lerp(const Pose2& a, const Pose2& b, double s)
{
  return { a.x + s * (b.x - a.x), a.y + s * (b.y - a.y),
           trolley::wrapAngle(a.theta + s * trolley::wrapAngle(b.theta - a.theta)) };
}

AssemblySample lerp(const AssemblySample& a, const AssemblySample& b, double s)
{
  return { a.t + s * (b.t - a.t), lerp(a.leader, b.leader, s), lerp(a.follower, b.follower, s) };
}

/// Exact unicycle motion over time t from pose p [m/s, rad/s, s].
Pose2 unicycle(const Pose2& p, double v, double w, double t)
{
  if (std::fabs(w) < 1e-9)
    return { p.x + v * t * std::cos(p.theta), p.y + v * t * std::sin(p.theta), p.theta };
  const double th = p.theta + w * t;
  return { p.x + v / w * (std::sin(th) - std::sin(p.theta)), p.y - v / w * (std::cos(th) - std::cos(p.theta)),
           trolley::wrapAngle(th) };
}
}  // namespace

BodyGeometry BodyGeometry::fromAssembly(const trolley::AssemblyParams& a)
{
  BodyGeometry g;
  g.robot = a.robotBox();
  g.stack_half_width = 0.5 * a.trolley_width;
  g.stack_overhang = a.stack_overhang;
  return g;
}

void BodyGeometry::validate() const
{
  const bool robot_ok = std::isfinite(robot.x_min) && std::isfinite(robot.x_max) && std::isfinite(robot.y_min) &&
                        std::isfinite(robot.y_max) && robot.x_max > robot.x_min && robot.y_max > robot.y_min;
  if (!robot_ok)
    throw std::invalid_argument("fsa body geometry: robot footprint (assembly 'robot.length', 'robot.width') must be a "
                                "finite, non-empty rectangle");
  if (!std::isfinite(stack_half_width) || stack_half_width <= 0.0)
    throw std::invalid_argument("fsa body geometry: stack half width (assembly 'trolley.width' / 2) must be > 0, got " +
                                std::to_string(stack_half_width));
  if (!std::isfinite(stack_overhang) || stack_overhang < 0.0)
    throw std::invalid_argument("fsa body geometry: assembly 'stack_overhang' must be >= 0, got " +
                                std::to_string(stack_overhang));
}

std::string bodyPartName(Body body, Part part)
{
  if (body == Body::kStack)
  {
    switch (part)
    {
      case Part::kFront:
        return "the stack's leader end";
      case Part::kRear:
        return "the stack's follower end";
      case Part::kSide:
        return "the stack's side";
    }
  }
  const std::string who = body == Body::kLeader ? "the leader's " : "the follower's ";
  switch (part)
  {
    case Part::kFront:
      return who + "front";
    case Part::kRear:
      return who + "rear";
    case Part::kSide:
      return who + "side";
  }
  return who + "body";
}

double boxDistance(const trolley::Box& box, const Pose2& pose, double px, double py, Part& part)
{
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  const double lx = c * (px - pose.x) + s * (py - pose.y);  // the point in the box's frame
  const double ly = -s * (px - pose.x) + c * (py - pose.y);
  const double ex = lx > box.x_max ? lx - box.x_max : (lx < box.x_min ? box.x_min - lx : 0.0);  // excess beyond x
  const double ey = ly > box.y_max ? ly - box.y_max : (ly < box.y_min ? box.y_min - ly : 0.0);
  if (ex == 0.0 && ey == 0.0)
  {
    // Inside: the part is the nearest edge.
    const double to_front = box.x_max - lx, to_rear = lx - box.x_min;
    const double to_side = std::min(box.y_max - ly, ly - box.y_min);
    part = to_side <= std::min(to_front, to_rear) ? Part::kSide : (to_front <= to_rear ? Part::kFront : Part::kRear);
    return 0.0;
  }
  // Outside: the edge the point lies beyond (at a corner, the larger excess).
  part = ey >= ex ? Part::kSide : (lx > box.x_max ? Part::kFront : Part::kRear);
  return std::hypot(ex, ey);
}

std::vector<AssemblySample> densify(const std::vector<AssemblySample>& samples, double max_step, double max_turn)
{
  std::vector<AssemblySample> out;
  if (samples.empty())
    return out;
  out.reserve(samples.size());
  out.push_back(samples.front());
  for (std::size_t i = 1; i < samples.size(); ++i)
  {
    const AssemblySample& a = samples[i - 1];
    const AssemblySample& b = samples[i];
    const double move = std::max(std::hypot(b.leader.x - a.leader.x, b.leader.y - a.leader.y),
                                 std::hypot(b.follower.x - a.follower.x, b.follower.y - a.follower.y));
    const double turn = std::max(std::fabs(trolley::wrapAngle(b.leader.theta - a.leader.theta)),
                                 std::fabs(trolley::wrapAngle(b.follower.theta - a.follower.theta)));
    const double pieces = std::max(move / max_step, turn / max_turn);
    // Bounded so a wild plan cannot blow up the sample count (1000 pieces = 50 m at 5 cm).
    const int n = std::isfinite(pieces) ? std::clamp(static_cast<int>(std::ceil(pieces)), 1, 1000) : 1;
    for (int k = 1; k <= n; ++k)
      out.push_back(lerp(a, b, static_cast<double>(k) / n));
  }
  return out;
}

std::vector<AssemblySample> sweepFromPlan(const AssemblySample& current, const std::vector<Pose2>& leader_plan,
                                          const std::vector<Pose2>& follower_plan, const std::vector<double>& times,
                                          double age, double horizon, double max_step, double max_turn)
{
  std::vector<AssemblySample> raw{ current };
  const std::size_t n = std::min({ leader_plan.size(), follower_plan.size(), times.size() });
  const double t_end = age + horizon;
  for (std::size_t k = 0; k < n; ++k)
  {
    const AssemblySample here{ times[k] - age, leader_plan[k], follower_plan[k] };
    if (!std::isfinite(times[k]) || !finitePose(here.leader) || !finitePose(here.follower))
      break;  // a broken plan ends the sweep (the caller checks plans before using them)
    if (k > 0 && times[k] > age && times[k - 1] < age)  // enters the window: interpolate its start
    {
      const AssemblySample prev{ times[k - 1] - age, leader_plan[k - 1], follower_plan[k - 1] };
      raw.push_back(lerp(prev, here, (age - times[k - 1]) / (times[k] - times[k - 1])));
    }
    if (times[k] >= age && times[k] <= t_end)
      raw.push_back(here);
    if (times[k] > t_end)  // leaves the window: interpolate its end and stop
    {
      if (k > 0 && times[k - 1] < t_end)
      {
        const AssemblySample prev{ times[k - 1] - age, leader_plan[k - 1], follower_plan[k - 1] };
        raw.push_back(lerp(prev, here, (t_end - times[k - 1]) / (times[k] - times[k - 1])));
      }
      break;
    }
  }
  return densify(raw, max_step, max_turn);
}

std::vector<AssemblySample> sweepFromVelocity(const AssemblySample& current, double v_leader, double omega_leader,
                                              double v_follower, double omega_follower, double horizon, double max_step,
                                              double max_turn)
{
  std::vector<AssemblySample> raw{ current };
  const bool finite_v = std::isfinite(v_leader) && std::isfinite(omega_leader) && std::isfinite(v_follower) &&
                        std::isfinite(omega_follower);
  if (finite_v && horizon > 0.0)
  {
    // Exact unicycle arcs at 10 steps; densify() then bounds the gaps between them.
    const int steps = 10;
    for (int k = 1; k <= steps; ++k)
    {
      const double t = horizon * k / steps;
      raw.push_back({ t, unicycle(current.leader, v_leader, omega_leader, t),
                      unicycle(current.follower, v_follower, omega_follower, t) });
    }
  }
  return densify(raw, max_step, max_turn);
}

BodyDistance distanceToSweep(const BodyGeometry& g, const std::vector<AssemblySample>& sweep, double px, double py,
                             double radius, double vx, double vy)
{
  BodyDistance best;
  best.distance = std::numeric_limits<double>::infinity();
  if (!std::isfinite(px) || !std::isfinite(py))
    return best;
  const double r = std::isfinite(radius) ? std::max(0.0, radius) : 0.0;
  if (!std::isfinite(vx) || !std::isfinite(vy))
    vx = vy = 0.0;
  constexpr double kMaxSpeed = 2.5;  // [m/s] faster is a tracker's spike, not a walker
  const double speed = std::hypot(vx, vy);
  if (speed > kMaxSpeed)
  {
    vx *= kMaxSpeed / speed;
    vy *= kMaxSpeed / speed;
  }
  const bool moving = speed > 1e-9;
  for (const AssemblySample& s : sweep)
  {
    if (!finitePose(s.leader) || !finitePose(s.follower))
      continue;
    // The stack: a rigid body between the two rotation centres, x toward the leader.
    const double dx = s.leader.x - s.follower.x, dy = s.leader.y - s.follower.y;
    const double len = std::hypot(dx, dy);
    const Pose2 mid{ 0.5 * (s.leader.x + s.follower.x), 0.5 * (s.leader.y + s.follower.y),
                     len > 1e-9 ? std::atan2(dy, dx) : s.leader.theta };
    const double half = 0.5 * len + g.stack_overhang;
    const trolley::Box stack{ -half, half, -g.stack_half_width, g.stack_half_width };
    // The disc where it is now, and where it will be at this sample's time.
    for (int k = 0; k < (moving ? 2 : 1); ++k)
    {
      const double x = k == 0 ? px : px + vx * s.t, y = k == 0 ? py : py + vy * s.t;
      Part part = Part::kSide;
      auto consider = [&](double d, Body body) {
        d = std::max(0.0, d - r);
        if (d < best.distance)
        {
          best.distance = d;
          best.body = body;
          best.part = part;
          best.t = s.t;
          best.valid = true;
        }
      };
      consider(boxDistance(g.robot, s.leader, x, y, part), Body::kLeader);
      consider(boxDistance(g.robot, s.follower, x, y, part), Body::kFollower);
      consider(boxDistance(stack, mid, x, y, part), Body::kStack);
    }
  }
  return best;
}

bool behindTheTail(const BodyDistance& d)
{
  return d.valid && d.t <= 0.0 && d.part == Part::kRear && (d.body == Body::kFollower || d.body == Body::kStack);
}

const char* fieldName(Field f)
{
  switch (f)
  {
    case Field::kNone:
      return "no field";
    case Field::kWarning:
      return "warning field";
    case Field::kProtective:
      return "protective field";
  }
  return "?";
}

Field classifyField(double d, Field previous, const FieldLimits& limits)
{
  if (!std::isfinite(d))
    return Field::kNone;
  const double h_protective = previous == Field::kProtective ? limits.hysteresis : 0.0;
  if (d < limits.protective + h_protective)
    return Field::kProtective;
  const double h_warning = previous != Field::kNone ? limits.hysteresis : 0.0;
  return d < limits.warning + h_warning ? Field::kWarning : Field::kNone;
}

double warningSpeedScale(double d, const FieldLimits& limits)
{
  const double span = limits.warning - limits.protective;
  const double s = span > 0.0 ? (d - limits.protective) / span : 1.0;
  const double lo = limits.min_speed_scale;
  return std::clamp(lo + (1.0 - lo) * s, lo, 1.0);
}

}  // namespace trolley_fsa
