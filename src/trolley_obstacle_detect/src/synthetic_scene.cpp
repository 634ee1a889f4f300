#include "trolley_obstacle_detect/synthetic_scene.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace trolley_obstacle_detect
{
namespace synthetic
{
namespace
{
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Ray (origin o, unit direction d in 3D) against an upright cylinder; returns the distance or inf.
double hitCylinder(const double o[3], const double d[3], double cx, double cy, double r, double z0, double z1)
{
  const double ox = o[0] - cx, oy = o[1] - cy;
  const double a = d[0] * d[0] + d[1] * d[1];
  if (a < 1e-12)
    return kInf;
  const double b = 2.0 * (ox * d[0] + oy * d[1]);
  const double c = ox * ox + oy * oy - r * r;
  const double disc = b * b - 4.0 * a * c;
  if (disc < 0.0)
    return kInf;
  const double sq = std::sqrt(disc);
  for (double t : { (-b - sq) / (2.0 * a), (-b + sq) / (2.0 * a) })
  {
    if (t <= 1e-6)
      continue;
    const double z = o[2] + t * d[2];
    if (z >= z0 && z <= z1)
      return t;
  }
  return kInf;
}

/// Ray against a vertical wall segment of height h.
double hitWall(const double o[3], const double d[3], const Wall& w, double h)
{
  const double ex = w.x1 - w.x0, ey = w.y1 - w.y0;
  const double den = d[0] * ey - d[1] * ex;
  if (std::fabs(den) < 1e-12)
    return kInf;
  const double wx = w.x0 - o[0], wy = w.y0 - o[1];
  const double t = (wx * ey - wy * ex) / den;      // along the ray
  const double s = (wx * d[1] - wy * d[0]) / den;  // along the segment
  if (t <= 1e-6 || s < 0.0 || s > 1.0)
    return kInf;
  const double z = o[2] + t * d[2];
  return z >= 0.0 && z <= h ? t : kInf;
}

/// Ray against an upright box (slab test in the box frame).
double hitBox(const double o[3], const double d[3], const Box3& b)
{
  const double c = std::cos(b.theta), s = std::sin(b.theta);
  const double lo[3] = { c * (o[0] - b.x) + s * (o[1] - b.y), -s * (o[0] - b.x) + c * (o[1] - b.y), o[2] };
  const double ld[3] = { c * d[0] + s * d[1], -s * d[0] + c * d[1], d[2] };
  const double mn[3] = { -b.half_length, -b.half_width, b.z_min }, mx[3] = { b.half_length, b.half_width, b.z_max };
  double t0 = 0.0, t1 = kInf;
  for (int k = 0; k < 3; ++k)
  {
    if (std::fabs(ld[k]) < 1e-12)
    {
      if (lo[k] < mn[k] || lo[k] > mx[k])
        return kInf;
      continue;
    }
    double ta = (mn[k] - lo[k]) / ld[k], tb = (mx[k] - lo[k]) / ld[k];
    if (ta > tb)
      std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1)
      return kInf;
  }
  return t0 > 1e-6 ? t0 : kInf;  // sensor inside the box: no return from it
}
}  // namespace

void Scene::setAssembly(const trolley::AssemblyParams& assembly, const Pose2& leader, const Pose2& follower)
{
  boxes.clear();
  markers.clear();
  const trolley::Box rb = assembly.robotBox();
  for (const Pose2& p : { leader, follower })
  {
    Box3 b;
    b.x = p.x;
    b.y = p.y;
    b.theta = p.theta;
    b.half_length = 0.5 * (rb.x_max - rb.x_min);
    b.half_width = 0.5 * (rb.y_max - rb.y_min);
    b.z_min = 0.0;
    b.z_max = 0.5;
    boxes.push_back(b);
  }
  const trolley::Box sb = assembly.stackBox();
  Box3 st;
  st.x = 0.5 * (leader.x + follower.x);
  st.y = 0.5 * (leader.y + follower.y);
  st.theta = std::atan2(leader.y - follower.y, leader.x - follower.x);
  st.half_length = 0.5 * (sb.x_max - sb.x_min);
  st.half_width = 0.5 * (sb.y_max - sb.y_min);
  st.z_min = 0.2;  // trolley baskets on wheels: the lower part is open
  st.z_max = assembly.trolley_height;
  boxes.push_back(st);
  markers.push_back({ leader.x, leader.y, assembly.marker_radius, assembly.marker_z_min, assembly.marker_z_max });
}

void Scene::step(double dt)
{
  for (Person& p : people)
  {
    p.x += p.vx * dt;
    p.y += p.vy * dt;
    if (bounce_x > 0.0 && std::fabs(p.x) > bounce_x && p.x * p.vx > 0.0)
      p.vx = -p.vx;
    if (bounce_y > 0.0 && std::fabs(p.y) > bounce_y && p.y * p.vy > 0.0)
      p.vy = -p.vy;
  }
}

trolley::Grid Scene::rasterize(double x0, double y0, double w, double h, double resolution, double thickness) const
{
  trolley::Grid g;
  g.resolution = resolution;
  g.origin_x = x0;
  g.origin_y = y0;
  g.width = static_cast<int>(std::ceil(w / resolution));
  g.height = static_cast<int>(std::ceil(h / resolution));
  g.data.assign(static_cast<std::size_t>(g.width) * g.height, 0);
  for (int cy = 0; cy < g.height; ++cy)
    for (int cx = 0; cx < g.width; ++cx)
    {
      double px = 0.0, py = 0.0;
      g.cellToWorld(cx, cy, px, py);
      for (const Wall& wl : walls)
      {
        const double ex = wl.x1 - wl.x0, ey = wl.y1 - wl.y0;
        const double len2 = ex * ex + ey * ey;
        double s = len2 > 0.0 ? ((px - wl.x0) * ex + (py - wl.y0) * ey) / len2 : 0.0;
        s = std::clamp(s, 0.0, 1.0);
        if (std::hypot(px - (wl.x0 + s * ex), py - (wl.y0 + s * ey)) <= 0.5 * thickness + 0.5 * resolution)
        {
          g.data[static_cast<std::size_t>(cy) * g.width + cx] = 100;
          break;
        }
      }
    }
  return g;
}

std::vector<ScanPoint> Scene::scan(double x, double y, double z, double yaw, const LidarModel& m,
                                   std::mt19937& rng) const
{
  std::normal_distribution<double> noise(0.0, m.range_sigma);
  std::vector<ScanPoint> out;
  out.reserve(static_cast<std::size_t>(m.columns) * m.rings);
  const double o[3] = { x, y, z };
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<double> ring_elev(static_cast<std::size_t>(m.rings)), ring_c(ring_elev.size()), ring_s(ring_elev.size());
  for (int r = 0; r < m.rings; ++r)
  {
    ring_elev[r] = m.rings > 1 ? m.fov_down + (m.fov_up - m.fov_down) * r / (m.rings - 1) : 0.0;
    ring_c[r] = std::cos(ring_elev[r]);
    ring_s[r] = std::sin(ring_elev[r]);
  }
  for (int r = 0; r < m.rings; ++r)
    for (int col = 0; col < m.columns; ++col)
    {
      const double az = 2.0 * M_PI * col / m.columns;  // sensor frame
      const double saz = std::sin(az + yaw), caz = std::cos(az + yaw);
      const double d[3] = { ring_c[r] * caz, ring_c[r] * saz, ring_s[r] };
      double best = m.max_range;
      int label = -1;
      if (d[2] < 0.0)
      {
        const double t = -o[2] / d[2];
        if (t < best)
        {
          best = t;
          label = 0;
        }
      }
      for (const Wall& w : walls)
      {
        const double t = hitWall(o, d, w, wall_height);
        if (t < best)
        {
          best = t;
          label = 1;
        }
      }
      for (const Box3& b : boxes)
      {
        const double t = hitBox(o, d, b);
        if (t < best)
        {
          best = t;
          label = 2;
        }
      }
      for (const Cylinder& c : markers)
      {
        const double t = hitCylinder(o, d, c.x, c.y, c.radius, c.z_min, c.z_max);
        if (t < best)
        {
          best = t;
          label = 2;
        }
      }
      for (std::size_t i = 0; i < people.size(); ++i)
      {
        const Person& p = people[i];
        const double t = hitCylinder(o, d, p.x, p.y, p.radius, 0.0, p.height);
        if (t < best)
        {
          best = t;
          label = 100 + static_cast<int>(i);
        }
      }
      ScanPoint sp;
      sp.ring = static_cast<std::uint16_t>(r);
      sp.label = label;
      if (label < 0)
      {
        sp.x = sp.y = sp.z = nan;
        sp.intensity = 0.0f;
      }
      else
      {
        const double range = best + noise(rng);
        const double lx = ring_c[r] * std::cos(az), ly = ring_c[r] * std::sin(az);
        sp.x = static_cast<float>(range * lx);
        sp.y = static_cast<float>(range * ly);
        sp.z = static_cast<float>(range * ring_s[r]);
        sp.intensity = label == 2 ? 200.0f : 50.0f;
      }
      out.push_back(sp);
    }
  return out;
}

void countHits(const std::vector<ScanPoint>& scan, std::vector<int>& hits)
{
  for (const ScanPoint& p : scan)
    if (p.label >= 100 && static_cast<std::size_t>(p.label - 100) < hits.size())
      ++hits[static_cast<std::size_t>(p.label - 100)];
}

Score score(const Scene& scene, const Pose2& leader, const std::vector<Track>& tracks, const std::vector<int>& hits,
            double radius, double match, int min_points)
{
  Score sc;
  auto wallDistance = [&](double x, double y) {
    double best = kInf;
    for (const Wall& w : scene.walls)
    {
      const double ex = w.x1 - w.x0, ey = w.y1 - w.y0, len2 = ex * ex + ey * ey;
      const double s = len2 > 0.0 ? std::clamp(((x - w.x0) * ex + (y - w.y0) * ey) / len2, 0.0, 1.0) : 0.0;
      best = std::min(best, std::hypot(x - (w.x0 + s * ex), y - (w.y0 + s * ey)));
    }
    return best;
  };
  auto boxDistance = [&](double x, double y) {
    double best = kInf;
    for (const Box3& b : scene.boxes)
    {
      const double c = std::cos(b.theta), s = std::sin(b.theta);
      const double lx = c * (x - b.x) + s * (y - b.y), ly = -s * (x - b.x) + c * (y - b.y);
      const double dx = std::max(0.0, std::fabs(lx) - b.half_length), dy = std::max(0.0, std::fabs(ly) - b.half_width);
      best = std::min(best, std::hypot(dx, dy));
    }
    return best;
  };
  for (std::size_t i = 0; i < scene.people.size(); ++i)
  {
    const Person& p = scene.people[i];
    if (std::hypot(p.x - leader.x, p.y - leader.y) > radius || hits[i] < min_points ||
        wallDistance(p.x, p.y) < p.radius + 0.35 || boxDistance(p.x, p.y) < p.radius + 0.3)
      continue;
    ++sc.eligible;
    for (const Track& t : tracks)
      if (std::hypot(t.x - p.x, t.y - p.y) <= match)
      {
        ++sc.detected;
        break;
      }
  }
  for (const Track& t : tracks)
  {
    bool near = false;
    for (const Person& p : scene.people)
      near = near || std::hypot(t.x - p.x, t.y - p.y) <= match;
    sc.false_tracks += near ? 0 : 1;
  }
  return sc;
}

Scene makeRoom(const trolley::AssemblyParams& assembly, const Pose2& leader, const Pose2& follower, int n_people,
               unsigned seed)
{
  Scene s;
  // Room [-5, 5] x [-4, 4] with two pillars (short wall pieces).
  s.walls = { { -5, -4, 5, -4 }, { 5, -4, 5, 4 },        { 5, 4, -5, 4 },
              { -5, 4, -5, -4 }, { 3.0, 2.5, 3.4, 2.5 }, { -3.5, -2.8, -3.5, -2.2 } };
  s.setAssembly(assembly, leader, follower);
  s.bounce_x = 4.3;
  s.bounce_y = 3.3;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(-4.2, 4.2), uy(-3.2, 3.2), uang(-M_PI, M_PI), uspeed(0.5, 1.4);
  int placed = 0;
  for (int tries = 0; placed < n_people && tries < 1000; ++tries)
  {
    Person p;
    p.id = placed;
    p.x = ux(rng);
    p.y = uy(rng);
    // Keep clear of the assembly (1 m) and of other people (1 m) at the start.
    const double mx = 0.5 * (leader.x + follower.x), my = 0.5 * (leader.y + follower.y);
    const double th = std::atan2(leader.y - follower.y, leader.x - follower.x);
    const double lx = std::cos(th) * (p.x - mx) + std::sin(th) * (p.y - my);
    const double ly = -std::sin(th) * (p.x - mx) + std::cos(th) * (p.y - my);
    if (std::fabs(lx) < 0.5 * assembly.stackLength() + 1.3 && std::fabs(ly) < 1.3)
      continue;
    bool close = false;
    for (const Person& q : s.people)
      close = close || std::hypot(p.x - q.x, p.y - q.y) < 1.0;
    if (close)
      continue;
    const double a = uang(rng), v = uspeed(rng);
    p.vx = v * std::cos(a);
    p.vy = v * std::sin(a);
    s.people.push_back(p);
    ++placed;
  }
  return s;
}

}  // namespace synthetic
}  // namespace trolley_obstacle_detect
