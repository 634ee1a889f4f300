#include "trolley_sim/people.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace trolley_sim
{

namespace
{
/// A body slower than this is standing still for the people [m/s].
constexpr double kStillBodySpeed = 0.05;

/// Time of the closest approach of two bodies at relative position d and relative velocity rv
/// (both keeping their velocities), clamped to [0, horizon]; 0 when they do not move relative to
/// each other [s].
double closestApproachTime(const Vec2& d, const Vec2& rv, double horizon)
{
  const double rv2 = rv.x * rv.x + rv.y * rv.y;
  return rv2 > 1e-9 ? std::clamp(-(d.x * rv.x + d.y * rv.y) / rv2, 0.0, horizon) : 0.0;
}

/// Half extent of a box along the unit direction u (its support function) [m].
double halfExtent(const OrientedBox& b, const Vec2& u)
{
  const double c = std::cos(b.yaw), s = std::sin(b.yaw);
  return std::fabs(u.x * c + u.y * s) * b.half_length + std::fabs(-u.x * s + u.y * c) * b.half_width;
}
}  // namespace

void Crowd::add(const Vec2& position, const std::vector<Vec2>& route, double speed, std::size_t next, bool loop,
                double start_time)
{
  Person p;
  p.id = static_cast<int>(people_.size());
  p.position = position;
  p.desired_speed = speed;
  p.route = route;
  p.next = route.empty() ? 0 : next % route.size();
  p.loop = loop;
  p.start_time = start_time;
  p.home = position;
  if (!loop && start_time > 0.0)
    park(p);
  people_.push_back(p);
}

void Crowd::park(Person& p)
{
  p.gone = true;
  p.position = { -1.0e4 - 10.0 * p.id, -1.0e4 };
  p.velocity = Vec2{};
}

void Crowd::spawn(const std::vector<PersonGroup>& groups, std::mt19937_64& rng)
{
  std::normal_distribution<double> normal(0.0, 1.0);
  for (const PersonGroup& g : groups)
  {
    if (g.route.size() < 2 || g.count <= 0)
      continue;
    // Closed route: segment i goes from route[i] to route[(i + 1) % n].
    const std::size_t n = g.route.size();
    std::vector<double> seg(n);
    double total = 0.0;
    for (std::size_t i = 0; i < n; ++i)
    {
      const Vec2 &a = g.route[i], &b = g.route[(i + 1) % n];
      seg[i] = std::hypot(b.x - a.x, b.y - a.y);
      total += seg[i];
    }
    for (int k = 0; k < g.count; ++k)
    {
      double s = total > 0.0 ? std::fmod(g.start_offset + k * g.spacing, total) : 0.0;
      if (s < 0.0)
        s += total;
      std::size_t i = 0;
      while (i + 1 < n && s > seg[i])
        s -= seg[i++];
      const Vec2 &a = g.route[i], &b = g.route[(i + 1) % n];
      const double f = seg[i] > 0.0 ? std::min(1.0, s / seg[i]) : 0.0;
      const Vec2 pos{ a.x + f * (b.x - a.x), a.y + f * (b.y - a.y) };
      const double v = std::clamp(g.speed + g.speed_sigma * normal(rng), 0.2 * g.speed, 2.0 * g.speed);
      add(pos, g.route, v, (i + 1) % n, g.loop, g.start_time);
    }
  }
}

void Crowd::addRepulsion(Vec2& f, double a, const Vec2& n, const Vec2& from_centre, const Vec2& heading,
                         double deflection) const
{
  // Anisotropy: obstacles behind matter less (lambda + (1 - lambda)(1 + cos phi) / 2).
  const double cos_phi = -(n.x * heading.x + n.y * heading.y);
  const double w = p_.anisotropy + (1.0 - p_.anisotropy) * 0.5 * (1.0 + cos_phi);
  // Deflection: a tangential share pushing the person further to the side of the obstacle it is
  // already on (seen along its walking direction; the right when exactly head-on), so that people
  // walk around obstacles instead of stalling in front of them.
  const Vec2 t{ -n.y, n.x };
  const Vec2 left{ -heading.y, heading.x };
  double desired = from_centre.x * left.x + from_centre.y * left.y;  // > 0: left of the obstacle
  if (std::fabs(desired) < 1e-6)
    desired = -1.0;
  const double sgn = (t.x * left.x + t.y * left.y) * desired >= 0.0 ? 1.0 : -1.0;
  f.x += a * w * (n.x + deflection * sgn * t.x);
  f.y += a * w * (n.y + deflection * sgn * t.y);
}

void Crowd::turnRound(Person& me)
{
  const std::size_t n = me.route.size();
  if (n < 2 && me.loop)
    return;
  if (me.loop)
  {
    // Heading for route[j] from route[j-1]: the reversed loop heads for that previous waypoint.
    const std::size_t j = me.next;
    std::reverse(me.route.begin(), me.route.end());
    me.next = (n - j) % n;
    return;
  }
  // One way: back over the waypoints already passed, then out through the door they came in by.
  std::vector<Vec2> back;
  for (std::size_t i = me.next; i-- > 0;)
    back.push_back(me.route[i]);
  back.push_back(me.home);
  me.route = back;
  me.next = 0;
}

double Crowd::queueSpeed(const Person& me, const Vec2& heading, const World& world,
                         const std::vector<OrientedBox>& bodies, const std::vector<Vec2>& velocities)
{
  const double R = p_.radius;
  const Vec2 lateral{ -heading.y, heading.x };
  double speed = me.desired_speed;
  for (std::size_t k = 0; k < bodies.size(); ++k)
  {
    const OrientedBox& b = bodies[k];
    const Vec2 vb = velocities.empty() ? Vec2{} : velocities[k];
    const double v_along = vb.x * heading.x + vb.y * heading.y;
    if (v_along < -0.05)
      continue;  // coming toward the person: the repulsion handles it
    const Vec2 d{ b.centre.x - me.position.x, b.centre.y - me.position.y };
    const double ahead = d.x * heading.x + d.y * heading.y;
    const double gap = ahead - halfExtent(b, heading) - R;  // person's front to the body's back
    const double lat = d.x * lateral.x + d.y * lateral.y;
    const double h_lat = halfExtent(b, lateral);
    if (ahead <= 0.0 || gap > p_.follow_lookahead || std::fabs(lat) >= h_lat + R + p_.pass_clearance)
      continue;  // behind the person, far ahead, or beside their way
    // Room to pass on the person's side of the body: now, half-way and when drawing level.
    const Vec2 side{ lat > 0.0 ? -lateral.x : lateral.x, lat > 0.0 ? -lateral.y : lateral.y };
    const double closing = std::max(me.desired_speed - v_along, 0.1);
    const double t_level = std::min(ahead, 2.0 * p_.follow_lookahead) / closing;
    const double offset = h_lat + R + p_.pass_clearance;
    bool room = true;
    for (double f : { 0.0, 0.5, 1.0 })
    {
      const Vec2 q{ b.centre.x + vb.x * f * t_level + side.x * offset,
                    b.centre.y + vb.y * f * t_level + side.y * offset };
      room = room && !world.discHitsWall(q, R + p_.pass_clearance);
    }
    if (!room)
    {
      queued_[k] = 1;
      queued_at_still_ = queued_at_still_ || std::hypot(vb.x, vb.y) < kStillBodySpeed;
      speed = std::min(speed, std::max(0.0, std::max(v_along, 0.0) + (gap - p_.follow_gap) / p_.follow_time));
    }
  }
  return speed;
}

void Crowd::step(double dt, const World& world, const std::vector<OrientedBox>& bodies,
                 const std::vector<Vec2>& velocities)
{
  if (!velocities.empty() && velocities.size() != bodies.size())
    throw std::invalid_argument("Crowd::step: " + std::to_string(velocities.size()) + " velocities for " +
                                std::to_string(bodies.size()) + " bodies");
  const double R = p_.radius;
  const double cut = p_.interaction_distance;
  forces_.assign(people_.size(), Vec2{});
  for (std::size_t i = 0; i < people_.size(); ++i)
  {
    Person& me = people_[i];
    Vec2 f;
    Vec2 heading;  // unit vector toward the next waypoint
    queued_.assign(bodies.size(), 0);
    queued_at_still_ = false;
    if (me.gone)
    {
      if (me.route.empty() || time_ < me.start_time)
        continue;
      // Enters the scene, through a door at `home`, once nobody and nothing stands in it.
      bool blocked = false;
      Vec2 unused;
      for (const OrientedBox& b : bodies)
        blocked = blocked || distanceToBox(b, me.home, &unused) < R + p_.entry_clearance;
      for (const Person& other : people_)
        blocked = blocked || (!other.gone && &other != &me &&
                              std::hypot(other.position.x - me.home.x, other.position.y - me.home.y) < 2.0 * R);
      if (blocked)
        continue;
      me.gone = false;
      me.position = me.home;
    }
    // A one-way route that has been walked: the person leaves the scene.
    if (!me.route.empty() && !me.loop && me.next == 0 &&
        std::hypot(me.route.back().x - me.position.x, me.route.back().y - me.position.y) < p_.waypoint_tolerance)
    {
      me.route.clear();
      park(me);
      continue;
    }
    // Driving force toward the next waypoint (none before start_time).
    if (!me.route.empty() && time_ >= me.start_time)
    {
      Vec2 goal = me.route[me.next];
      double dx = goal.x - me.position.x, dy = goal.y - me.position.y;
      double d = std::hypot(dx, dy);
      if (d < p_.waypoint_tolerance)
      {
        me.next = (me.next + 1) % me.route.size();
        goal = me.route[me.next];
        dx = goal.x - me.position.x;
        dy = goal.y - me.position.y;
        d = std::hypot(dx, dy);
      }
      const double ex = d > 1e-9 ? dx / d : 0.0, ey = d > 1e-9 ? dy / d : 0.0;
      heading = { ex, ey };
      const double v0 = queueSpeed(me, heading, world, bodies, velocities);
      // Waiting behind a body that stands still and leaves no room: a person gives up after
      // queue_patience and walks back (the assembly may itself be waiting for them to go).
      // Stuck: queued behind it, or held in place before it by the forces (walking speed below a
      // fifth of their own within 1 m of a body standing still).
      bool held = false;
      if (std::hypot(me.velocity.x, me.velocity.y) < 0.2 * me.desired_speed)
        for (std::size_t k = 0; k < bodies.size() && !held; ++k)
        {
          const Vec2 vb = velocities.empty() ? Vec2{} : velocities[k];
          held = std::hypot(vb.x, vb.y) < kStillBodySpeed && distanceToBox(bodies[k], me.position) < 1.0;
        }
      me.stuck_for = queued_at_still_ || held ? me.stuck_for + dt : 0.0;
      if (me.stuck_for > p_.queue_patience)
      {
        turnRound(me);
        me.stuck_for = 0.0;
      }
      f.x += (v0 * ex - me.velocity.x) / p_.relaxation_time;
      f.y += (v0 * ey - me.velocity.y) / p_.relaxation_time;
    }
    else
    {
      f.x -= me.velocity.x / p_.relaxation_time;
      f.y -= me.velocity.y / p_.relaxation_time;
    }
    // Other people.
    for (std::size_t j = 0; j < people_.size(); ++j)
    {
      if (j == i)
        continue;
      double dx = me.position.x - people_[j].position.x, dy = me.position.y - people_[j].position.y;
      const double d_now = std::hypot(dx, dy);
      if (d_now > cut)
        continue;
      // Anticipation: the separation at the closest approach within anticipation_time, with
      // both keeping their velocities (people start to evade before they are close).
      const double rvx = me.velocity.x - people_[j].velocity.x, rvy = me.velocity.y - people_[j].velocity.y;
      const double t_ca = closestApproachTime({ dx, dy }, { rvx, rvy }, p_.anticipation_time);
      dx += rvx * t_ca;
      dy += rvy * t_ca;
      const double d = std::hypot(dx, dy);
      const double nx = d > 1e-9 ? dx / d : (i < j ? 1.0 : -1.0), ny = d > 1e-9 ? dy / d : 0.0;
      const double a = p_.person_strength * std::exp((2.0 * R - d) / p_.person_range) / (1.0 + t_ca);
      addRepulsion(f, a, { nx, ny }, { nx, ny }, heading, p_.deflection);
    }
    // Nearest wall.
    Vec2 away;
    const double dw = world.wallDistance(me.position, &away);
    if (dw < cut)
    {
      const double a = p_.wall_strength * std::exp((R - dw) / p_.wall_range);
      f.x += a * away.x;
      f.y += a * away.y;
    }
    // The assembly's bodies, at the predicted closest approach (relative to the body's centre, both
    // keeping their velocities) within anticipation_time, or now when the person is in contact
    // range or moving away.
    for (std::size_t k = 0; k < bodies.size(); ++k)
    {
      const OrientedBox& b = bodies[k];
      const double d_now = distanceToBox(b, me.position, &away);
      if (d_now > cut)
        continue;
      // Queued behind it: no sideways push into the gap that is too narrow.
      const double deflection = queued_[k] ? 0.0 : p_.deflection;
      Vec2 seen = me.position;
      double t_ca = 0.0;
      if (!velocities.empty() && d_now > 0.0)
      {
        const double rvx = me.velocity.x - velocities[k].x, rvy = me.velocity.y - velocities[k].y;
        t_ca = closestApproachTime({ me.position.x - b.centre.x, me.position.y - b.centre.y }, { rvx, rvy },
                                   p_.anticipation_time);
        seen = { me.position.x + rvx * t_ca, me.position.y + rvy * t_ca };
      }
      Vec2 away_seen;
      const double d_seen = t_ca > 0.0 ? distanceToBox(b, seen, &away_seen) : d_now;
      if (t_ca > 0.0 && d_seen < d_now)
      {
        const double a = p_.robot_strength * std::exp((R - d_seen) / p_.robot_range) / (1.0 + t_ca);
        addRepulsion(f, a, away_seen, { seen.x - b.centre.x, seen.y - b.centre.y }, heading, deflection);
      }
      const double a = p_.robot_strength * std::exp((R - d_now) / p_.robot_range);
      addRepulsion(f, a, away, { me.position.x - b.centre.x, me.position.y - b.centre.y }, heading, deflection);
    }
    forces_[i] = f;
  }
  // Integrate (semi-implicit Euler), cap the speed, keep out of walls.
  for (std::size_t i = 0; i < people_.size(); ++i)
  {
    Person& me = people_[i];
    if (me.gone)
      continue;
    me.velocity.x += forces_[i].x * dt;
    me.velocity.y += forces_[i].y * dt;
    const double vmax = p_.max_speed_factor * me.desired_speed;
    const double v = std::hypot(me.velocity.x, me.velocity.y);
    if (v > vmax && v > 0.0)
    {
      me.velocity.x *= vmax / v;
      me.velocity.y *= vmax / v;
    }
    // Nobody walks into a body standing still: the part of the velocity that would bring the
    // person's disc into contact with it (closer than R) is taken away, so they stop at it or
    // slide along it. (A moving body can still run into a person: that is the assembly's doing.)
    for (std::size_t k = 0; k < bodies.size(); ++k)
    {
      const Vec2 vb = velocities.empty() ? Vec2{} : velocities[k];
      if (std::hypot(vb.x, vb.y) >= kStillBodySpeed)
        continue;
      const Vec2 ahead{ me.position.x + me.velocity.x * dt, me.position.y + me.velocity.y * dt };
      Vec2 n;
      const double d_next = distanceToBox(bodies[k], ahead, &n);
      if (d_next >= R || d_next >= distanceToBox(bodies[k], me.position))
        continue;
      const double toward = me.velocity.x * n.x + me.velocity.y * n.y;  // < 0: into the body
      if (toward < 0.0)
      {
        me.velocity.x -= toward * n.x;
        me.velocity.y -= toward * n.y;
      }
      // At a corner sliding along the side still cuts in: stop there.
      const Vec2 slid{ me.position.x + me.velocity.x * dt, me.position.y + me.velocity.y * dt };
      const double d_slid = distanceToBox(bodies[k], slid);
      if (d_slid < R && d_slid < distanceToBox(bodies[k], me.position))
        me.velocity = Vec2{};
    }
    const Vec2 next{ me.position.x + me.velocity.x * dt, me.position.y + me.velocity.y * dt };
    // A person spawned overlapping a wall may walk out of it.
    if (!world.discHitsWall(next, R) || world.discHitsWall(me.position, R))
    {
      me.position = next;
      continue;
    }
    // Slide along the wall: try each axis alone, else stop.
    const Vec2 nx{ next.x, me.position.y }, ny{ me.position.x, next.y };
    if (!world.discHitsWall(nx, R))
    {
      me.position = nx;
      me.velocity.y = 0.0;
    }
    else if (!world.discHitsWall(ny, R))
    {
      me.position = ny;
      me.velocity.x = 0.0;
    }
    else
    {
      me.velocity = Vec2{};
    }
  }
  time_ += dt;
}

}  // namespace trolley_sim
