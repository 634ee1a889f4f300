#include "trolley_hybrid_astar/path_validator.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>

#include "trolley_hybrid_astar/angles.h"

namespace trolley_hybrid_astar
{

namespace
{
struct V
{
  double x, y;
};
using Quad = std::array<V, 4>;

/// True when the convex quads overlap with positive area (separating axis theorem).
bool overlap(const Quad& a, const Quad& b)
{
  for (const Quad* q : { &a, &b })
    for (int e = 0; e < 4; ++e)
    {
      const V& p0 = (*q)[e];
      const V& p1 = (*q)[(e + 1) % 4];
      const V n{ -(p1.y - p0.y), p1.x - p0.x };
      double amin = std::numeric_limits<double>::infinity(), amax = -amin, bmin = amin, bmax = -amin;
      for (const V& v : a)
      {
        const double d = n.x * v.x + n.y * v.y;
        amin = std::min(amin, d);
        amax = std::max(amax, d);
      }
      for (const V& v : b)
      {
        const double d = n.x * v.x + n.y * v.y;
        bmin = std::min(bmin, d);
        bmax = std::max(bmax, d);
      }
      const double tol = 1e-12 * (std::fabs(amax) + std::fabs(bmax) + 1.0);
      if (amax <= bmin + tol || bmax <= amin + tol)
        return false;
    }
  return true;
}

double pointSegment(const V& p, const V& a, const V& b)
{
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double len2 = dx * dx + dy * dy;
  double t = len2 > 0.0 ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(p.x - (a.x + t * dx), p.y - (a.y + t * dy));
}

double quadDistance(const Quad& a, const Quad& b)
{
  if (overlap(a, b))
    return 0.0;
  double d = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 4; ++i)
    for (int e = 0; e < 4; ++e)
    {
      d = std::min(d, pointSegment(a[i], b[e], b[(e + 1) % 4]));
      d = std::min(d, pointSegment(b[i], a[e], a[(e + 1) % 4]));
    }
  return d;
}

/// The physical footprint (no margin): stack and both robots, aligned, in the assembly frame.
std::array<trolley::Box, 3> physicalBoxes(const trolley::AssemblyParams& a)
{
  const double l = a.stackLength();
  const double hs = 0.5 * l + a.stack_overhang, hw = 0.5 * a.trolley_width;
  const double rl = 0.5 * a.robot_length, rw = 0.5 * a.robot_width;
  return { trolley::Box{ -hs, hs, -hw, hw }, trolley::Box{ 0.5 * l - rl, 0.5 * l + rl, -rw, rw },
           trolley::Box{ -0.5 * l - rl, -0.5 * l + rl, -rw, rw } };
}

Quad place(const trolley::Box& b, const Pose2& p)
{
  const double c = std::cos(p.theta), s = std::sin(p.theta);
  auto t = [&](double x, double y) { return V{ p.x + c * x - s * y, p.y + s * x + c * y }; };
  return { t(b.x_min, b.y_min), t(b.x_max, b.y_min), t(b.x_max, b.y_max), t(b.x_min, b.y_max) };
}

std::string fmt(const char* f, double a, double b, double c)
{
  char buf[256];
  std::snprintf(buf, sizeof(buf), f, a, b, c);
  return buf;
}
}  // namespace

bool recoverSteers(const Pose2& a, const Pose2& b, double l, bool allow_reverse, double& phi_leader,
                   double& phi_follower)
{
  const double chord = std::hypot(b.x - a.x, b.y - a.y);
  const double dth = normalizeYaw(b.theta - a.theta);
  phi_leader = phi_follower = 0.0;
  if (chord < 1e-9)
    return std::fabs(dth) < 1e-9;  // turning on the spot is impossible for the virtual vehicle
  const double mid = a.theta + 0.5 * dth;
  double beta = normalizeYaw(std::atan2(b.y - a.y, b.x - a.x) - mid);
  double sign = 1.0;
  if (std::fabs(beta) > 0.5 * M_PI)
  {
    if (!allow_reverse)
      return false;
    beta = normalizeYaw(beta + M_PI);
    sign = -1.0;
  }
  if (std::fabs(beta) >= 0.5 * M_PI - 1e-9)
    return false;
  // Arc length from the chord of a circular arc that turns by dth.
  const double half = 0.5 * std::fabs(dth);
  const double arc = half > 1e-9 ? chord * half / std::sin(half) : chord;
  const double kappa = dth / (sign * arc);
  // tanL + tanF = 2 tan(beta); tanL - tanF = l kappa / cos(beta).
  const double sum = 2.0 * std::tan(beta), diff = l * kappa / std::cos(beta);
  phi_leader = std::atan(0.5 * (sum + diff));
  phi_follower = std::atan(0.5 * (sum - diff));
  return true;
}

ValidationReport validatePath(const trolley::Grid& grid, const trolley::AssemblyParams& assembly,
                              const std::vector<Pose2>& path, const ValidationOptions& o)
{
  ValidationReport rep;
  rep.min_clearance_m = o.clearance_cap;
  if (path.empty())
  {
    rep.reason = "empty path";
    return rep;
  }
  if (grid.empty() || static_cast<std::size_t>(grid.width) * grid.height != grid.data.size())
  {
    rep.reason = "malformed grid";
    return rep;
  }
  for (const auto& p : path)
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.theta))
    {
      rep.reason = "non-finite waypoint";
      return rep;
    }
  const double res = grid.resolution;
  const double cy = std::cos(grid.origin_yaw), sy = std::sin(grid.origin_yaw);
  // Obstacle cells as squares in the map frame, bucketed by grid-local 1 m tiles.
  const int tile = std::max(1, static_cast<int>(std::round(1.0 / res)));
  const int tw = (grid.width + tile - 1) / tile, th = (grid.height + tile - 1) / tile;
  std::vector<std::vector<int>> buckets(static_cast<std::size_t>(tw) * th);
  for (int y = 0; y < grid.height; ++y)
    for (int x = 0; x < grid.width; ++x)
    {
      const int8_t v = grid.data[static_cast<std::size_t>(y) * grid.width + x];
      const bool occ = v < 0 ? o.unknown_is_occupied : v >= o.occupied_threshold;
      if (occ)
        buckets[static_cast<std::size_t>(y / tile) * tw + x / tile].push_back(y * grid.width + x);
    }
  auto cellQuad = [&](int idx) {
    const int x = idx % grid.width, y = idx / grid.width;
    auto t = [&](double lx, double ly) {
      return V{ grid.origin_x + cy * lx - sy * ly, grid.origin_y + sy * lx + cy * ly };
    };
    return Quad{ t(x * res, y * res), t((x + 1) * res, y * res), t((x + 1) * res, (y + 1) * res),
                 t(x * res, (y + 1) * res) };
  };
  auto toLocal = [&](const V& p) {
    const double dx = p.x - grid.origin_x, dy = p.y - grid.origin_y;
    return V{ cy * dx + sy * dy, -sy * dx + cy * dy };
  };

  const auto boxes = physicalBoxes(assembly);
  double reach = 0.0;
  for (const auto& b : boxes)
    for (double x : { b.x_min, b.x_max })
      for (double y : { b.y_min, b.y_max })
        reach = std::max(reach, std::hypot(x, y));
  const double search = std::max(o.clearance_cap, o.min_clearance) + res;

  auto checkPose = [&](const Pose2& p, std::string& why) {
    ++rep.poses_checked;
    for (std::size_t bi = 0; bi < boxes.size(); ++bi)
    {
      const Quad q = place(boxes[bi], p);
      double lxmin = 1e18, lxmax = -1e18, lymin = 1e18, lymax = -1e18;
      for (const V& v : q)
      {
        const V l = toLocal(v);
        lxmin = std::min(lxmin, l.x);
        lxmax = std::max(lxmax, l.x);
        lymin = std::min(lymin, l.y);
        lymax = std::max(lymax, l.y);
      }
      if (lxmin < 0.0 || lymin < 0.0 || lxmax > grid.width * res || lymax > grid.height * res)
      {
        why = fmt("footprint leaves the map at (%.2f, %.2f, %.2f)", p.x, p.y, p.theta);
        return false;
      }
      const int tx0 = std::max(0, static_cast<int>((lxmin - search) / (tile * res)));
      const int tx1 = std::min(tw - 1, static_cast<int>((lxmax + search) / (tile * res)));
      const int ty0 = std::max(0, static_cast<int>((lymin - search) / (tile * res)));
      const int ty1 = std::min(th - 1, static_cast<int>((lymax + search) / (tile * res)));
      for (int ty = ty0; ty <= ty1; ++ty)
        for (int tx = tx0; tx <= tx1; ++tx)
          for (int idx : buckets[static_cast<std::size_t>(ty) * tw + tx])
          {
            const double ccx = (idx % grid.width + 0.5) * res, ccy = (idx / grid.width + 0.5) * res;
            if (ccx < lxmin - search || ccx > lxmax + search || ccy < lymin - search || ccy > lymax + search)
              continue;
            const double d = quadDistance(q, cellQuad(idx));
            rep.min_clearance_m = std::min(rep.min_clearance_m, d);
            if (d < o.min_clearance)
            {
              why = fmt("footprint within %.3f m of an obstacle at (%.2f, %.2f)", d, p.x, p.y) +
                    fmt(", heading %.2f rad", p.theta, 0.0, 0.0);
              return false;
            }
          }
    }
    return true;
  };

  std::string why;
  if (!checkPose(path.front(), why))
  {
    rep.reason = why;
    return rep;
  }
  for (std::size_t k = 1; k < path.size(); ++k)
  {
    const Pose2& a = path[k - 1];
    const Pose2& b = path[k];
    double pl, pf;
    if (!recoverSteers(a, b, assembly.stackLength(), o.allow_reverse, pl, pf))
    {
      rep.reason = fmt("waypoint %.0f: motion not feasible for the virtual vehicle (from x %.2f y %.2f)",
                       static_cast<double>(k), a.x, a.y);
      return rep;
    }
    rep.max_steer_rad = std::max({ rep.max_steer_rad, std::fabs(pl), std::fabs(pf) });
    if (std::max(std::fabs(pl), std::fabs(pf)) > o.max_steer + o.steer_tolerance)
    {
      rep.reason = fmt("steer %.1f deg beyond the limit at (%.2f, %.2f)",
                       std::max(std::fabs(pl), std::fabs(pf)) * 180.0 / M_PI, a.x, a.y);
      return rep;
    }
    const double dth = normalizeYaw(b.theta - a.theta);
    const double move = std::hypot(b.x - a.x, b.y - a.y) + reach * std::fabs(dth);
    const int n = std::max(1, static_cast<int>(std::ceil(move / o.sample_step)));
    for (int i = 1; i <= n; ++i)
    {
      const double t = static_cast<double>(i) / n;
      const Pose2 p{ a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), a.theta + t * dth };
      if (!checkPose(p, why))
      {
        rep.reason = why;
        return rep;
      }
    }
  }
  rep.valid = true;
  return rep;
}

}  // namespace trolley_hybrid_astar
