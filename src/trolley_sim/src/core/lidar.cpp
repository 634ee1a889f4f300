#include "trolley_sim/lidar.h"

#include "trolley_common/assembly.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace trolley_sim
{

namespace
{
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Standard normal samples for the per-point noise, five per 64-bit draw of the engine: 12-bit
/// indices into the inverse normal CDF at (i + 0.5) / 4096 (|x| <= 3.5). A scan needs two samples per
/// point (32 k per 16-ring scan); std::normal_distribution took two engine draws, a log and a sqrt
/// per pair, about 4 % of a simulated run's CPU.
class TableNormal
{
public:
  explicit TableNormal(std::mt19937_64& rng) : rng_(rng), table_(table()) {}

  double operator()()
  {
    if (left_ == 0)
    {
      bits_ = rng_();
      left_ = 5;
    }
    const double x = table_[bits_ & (kSize - 1)];
    bits_ >>= 12;
    --left_;
    return x;
  }

private:
  static constexpr std::size_t kSize = 4096;

  static const std::array<double, kSize>& table()
  {
    static const std::array<double, kSize> t = [] {
      std::array<double, kSize> q{};
      for (std::size_t i = 0; i < kSize; ++i)
      {
        // Phi(x) = p by bisection on Phi(x) = erfc(-x / sqrt 2) / 2.
        const double p = (static_cast<double>(i) + 0.5) / kSize;
        double lo = -10.0, hi = 10.0;
        for (int k = 0; k < 80; ++k)
        {
          const double mid = 0.5 * (lo + hi);
          (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
        }
        q[i] = 0.5 * (lo + hi);
      }
      return q;
    }();
    return t;
  }

  std::mt19937_64& rng_;
  const std::array<double, kSize>& table_;  // looked up once per scan, not per sample
  uint64_t bits_{ 0 };
  int left_{ 0 };
};

/// Horizontal ray (origin o, unit direction d) against a circle: entry/exit distances [m].
bool rayCircle(double ox, double oy, double dx, double dy, const Vec2& c, double r, double& t_in, double& t_out)
{
  const double wx = c.x - ox, wy = c.y - oy;
  const double b = wx * dx + wy * dy;
  const double h2 = r * r - (wx * wx + wy * wy - b * b);
  if (h2 < 0.0)
    return false;
  const double h = std::sqrt(h2);
  t_out = b + h;
  if (t_out <= 0.0)
    return false;
  t_in = std::max(0.0, b - h);
  return true;
}

/// Horizontal ray against an oriented box (slab test).
bool rayBox(double ox, double oy, double dx, double dy, const OrientedBox& bx, double& t_in, double& t_out)
{
  const double c = std::cos(bx.yaw), s = std::sin(bx.yaw);
  const double px = c * (ox - bx.centre.x) + s * (oy - bx.centre.y);
  const double py = -s * (ox - bx.centre.x) + c * (oy - bx.centre.y);
  const double qx = c * dx + s * dy, qy = -s * dx + c * dy;
  double t0 = 0.0, t1 = kInf;
  const double p[2] = { px, py }, q[2] = { qx, qy }, h[2] = { bx.half_length, bx.half_width };
  for (int i = 0; i < 2; ++i)
  {
    if (std::fabs(q[i]) < 1e-12)
    {
      if (std::fabs(p[i]) > h[i])
        return false;
      continue;
    }
    double a = (-h[i] - p[i]) / q[i], b = (h[i] - p[i]) / q[i];
    if (a > b)
      std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    if (t0 > t1)
      return false;
  }
  t_in = t0;
  t_out = t1;
  return t1 > 0.0;
}

/// First distance in [t_in, t_out] where the ray z0 + t*tan_e lies in [z_lo, z_hi], or inf.
double verticalHit(double z0, double tan_e, double t_in, double t_out, double z_lo, double z_hi)
{
  const double z_in = z0 + t_in * tan_e;
  if (z_in >= z_lo && z_in <= z_hi)
    return t_in;
  if (z_in > z_hi && tan_e < 0.0)
  {
    const double t = (z_hi - z0) / tan_e;
    return t <= t_out ? t : kInf;
  }
  if (z_in < z_lo && tan_e > 0.0)
  {
    const double t = (z_lo - z0) / tan_e;
    return t <= t_out ? t : kInf;
  }
  return kInf;
}
}  // namespace

LidarCaster::LidarCaster(const LidarParams& p) : p_(p)
{
  const int n = std::max(1, p_.rings);
  elevation_.resize(n);
  tan_e_.resize(n);
  cos_e_.resize(n);
  sin_e_.resize(n);
  for (int k = 0; k < n; ++k)
  {
    const double e = n == 1 ? 0.0 : 0.5 * p_.vertical_fov - p_.vertical_fov * k / (n - 1);
    elevation_[k] = e;
    tan_e_[k] = std::tan(e);
    cos_e_[k] = std::cos(e);
    sin_e_[k] = std::sin(e);
  }
  const int m = std::max(1, p_.columns);
  col_cos_.resize(m);
  col_sin_.resize(m);
  for (int c = 0; c < m; ++c)
  {
    const double a = 2.0 * M_PI * c / m;
    col_cos_[c] = std::cos(a);
    col_sin_[c] = std::sin(a);
  }
  bins_.resize(m);
  best_.resize(n);
  best_mat_.resize(n);
  open_.reserve(n);
}

float LidarCaster::intensity(Material m) const
{
  switch (m)
  {
    case Material::Floor:
      return static_cast<float>(p_.intensity_floor);
    case Material::Wall:
    case Material::Object:
      return static_cast<float>(p_.intensity_wall);
    case Material::Person:
      return static_cast<float>(p_.intensity_person);
    case Material::Robot:
      return static_cast<float>(p_.intensity_robot);
    case Material::Stack:
      return static_cast<float>(p_.intensity_stack);
    case Material::Marker:
      return static_cast<float>(p_.intensity_marker);
  }
  return 0.0f;
}

void LidarCaster::scan(const World& world, const LidarPose& pose, const std::vector<LidarObject>& objects,
                       std::mt19937_64& rng, std::vector<LidarPoint>& out)
{
  out.clear();
  const int rings = static_cast<int>(elevation_.size());
  const int cols = static_cast<int>(col_cos_.size());
  const double col_step = 2.0 * M_PI / cols;
  const double z0 = pose.z;
  const double wall_h = world.wallHeight();
  const double max_h = p_.max_range;  // horizontal walk limit (3D range checked per point)
  TableNormal noise(rng);

  // Bin objects by the columns their angular extent covers.
  for (auto& b : bins_)
    b.clear();
  for (std::size_t i = 0; i < objects.size(); ++i)
  {
    const LidarObject& o = objects[i];
    const Vec2 c = o.is_circle ? o.centre : o.box.centre;
    const double rb = o.is_circle ? o.radius : std::hypot(o.box.half_length, o.box.half_width);
    const double dist = std::hypot(c.x - pose.x, c.y - pose.y);
    if (dist - rb > max_h)
      continue;
    if (dist <= rb + 1e-6)
    {
      for (auto& b : bins_)
        b.push_back(static_cast<int>(i));
      continue;
    }
    const double centre_az = trolley::wrapAngle(std::atan2(c.y - pose.y, c.x - pose.x) - pose.yaw);
    const double half = std::asin(std::min(1.0, rb / dist));
    const int c0 = static_cast<int>(std::floor((centre_az - half) / col_step));
    const int c1 = static_cast<int>(std::ceil((centre_az + half) / col_step));
    for (int k = c0; k <= c1; ++k)
      bins_[static_cast<std::size_t>(((k % cols) + cols) % cols)].push_back(static_cast<int>(i));
  }

  // Per-ring distance beyond which walls cannot be hit: floor for falling rings, wall top
  // for rising rings.
  std::vector<double> ring_limit(rings);
  for (int k = 0; k < rings; ++k)
  {
    const double t = tan_e_[k];
    if (t < 0.0)
      ring_limit[k] = z0 / -t;
    else if (t > 0.0)
      ring_limit[k] = z0 >= wall_h ? 0.0 : (wall_h - z0) / t;
    else
      ring_limit[k] = (z0 >= 0.0 && z0 <= wall_h) ? kInf : 0.0;
  }

  // Grid-local sensor position.
  const trolley::Grid& g = world.grid();
  const bool have_grid = !world.empty();
  const double res = g.resolution;
  const double gc = std::cos(g.origin_yaw), gs = std::sin(g.origin_yaw);
  const double lx = pose.x - g.origin_x, ly = pose.y - g.origin_y;
  const double gx = (gc * lx + gs * ly) / res, gy = (-gs * lx + gc * ly) / res;

  for (int col = 0; col < cols; ++col)
  {
    const double ca = std::cos(pose.yaw), sa = std::sin(pose.yaw);
    const double dx = ca * col_cos_[col] - sa * col_sin_[col];
    const double dy = sa * col_cos_[col] + ca * col_sin_[col];

    for (int k = 0; k < rings; ++k)
    {
      best_[k] = kInf;
      if (tan_e_[k] < 0.0)
      {
        best_[k] = ring_limit[k];
        best_mat_[k] = Material::Floor;
      }
    }
    // Objects.
    for (int oi : bins_[static_cast<std::size_t>(col)])
    {
      const LidarObject& o = objects[static_cast<std::size_t>(oi)];
      double t_in, t_out;
      const bool hit = o.is_circle ? rayCircle(pose.x, pose.y, dx, dy, o.centre, o.radius, t_in, t_out)
                                   : rayBox(pose.x, pose.y, dx, dy, o.box, t_in, t_out);
      if (!hit)
        continue;
      for (int k = 0; k < rings; ++k)
      {
        const double t = verticalHit(z0, tan_e_[k], t_in, t_out, o.z_min, o.z_max);
        if (t < best_[k])
        {
          best_[k] = t;
          best_mat_[k] = o.material;
        }
      }
    }
    // Walls: one DDA walk for all rings.
    if (have_grid)
    {
      open_.clear();
      double t_stop = 0.0;
      for (int k = 0; k < rings; ++k)
      {
        const double lim = std::min(best_[k], ring_limit[k]);
        if (lim > 0.0)
        {
          open_.push_back(k);
          t_stop = std::max(t_stop, lim);
        }
      }
      t_stop = std::min(t_stop, max_h);
      const double ldx = gc * dx + gs * dy, ldy = -gs * dx + gc * dy;
      int cx = static_cast<int>(std::floor(gx)), cy = static_cast<int>(std::floor(gy));
      const int step_x = ldx > 0.0 ? 1 : -1, step_y = ldy > 0.0 ? 1 : -1;
      const double adx = std::fabs(ldx), ady = std::fabs(ldy);
      double t_max_x = adx > 1e-12 ? (ldx > 0.0 ? (cx + 1 - gx) : (gx - cx)) / adx * res : kInf;
      double t_max_y = ady > 1e-12 ? (ldy > 0.0 ? (cy + 1 - gy) : (gy - cy)) / ady * res : kInf;
      const double t_dx = adx > 1e-12 ? res / adx : kInf, t_dy = ady > 1e-12 ? res / ady : kInf;
      double t = 0.0;
      const bool start_in_wall = world.wall(cx, cy);
      while (!open_.empty() && t <= t_stop)
      {
        if (world.wall(cx, cy) && !(start_in_wall && t == 0.0))
        {
          std::size_t keep = 0;
          for (std::size_t j = 0; j < open_.size(); ++j)
          {
            const int k = open_[j];
            if (best_[k] <= t || ring_limit[k] <= t)
              continue;  // resolved closer (object or floor) or passed over the walls
            const double z = z0 + t * tan_e_[k];
            if (z >= 0.0 && z <= wall_h)
            {
              best_[k] = t;
              best_mat_[k] = Material::Wall;
              continue;
            }
            open_[keep++] = k;  // above the wall top, still descending
          }
          open_.resize(keep);
          if (!g.inside(cx, cy))
            break;  // outside the map: everything ends here
        }
        if (t_max_x < t_max_y)
        {
          t = t_max_x;
          t_max_x += t_dx;
          cx += step_x;
        }
        else
        {
          t = t_max_y;
          t_max_y += t_dy;
          cy += step_y;
        }
      }
    }
    // Emit.
    for (int k = 0; k < rings; ++k)
    {
      if (!std::isfinite(best_[k]))
        continue;
      if (best_mat_[k] == Material::Floor && !p_.ground_returns)
        continue;
      const double r = best_[k] / cos_e_[k] + p_.range_sigma * noise();
      if (r < p_.min_range || r > p_.max_range)
        continue;
      const double rh = r * cos_e_[k];
      LidarPoint pt;
      pt.x = static_cast<float>(rh * col_cos_[col]);
      pt.y = static_cast<float>(rh * col_sin_[col]);
      pt.z = static_cast<float>(r * sin_e_[k]);
      pt.intensity = static_cast<float>(std::max(0.0, intensity(best_mat_[k]) * (1.0 + p_.intensity_sigma * noise())));
      pt.ring = static_cast<uint16_t>(k);
      pt.material = best_mat_[k];
      out.push_back(pt);
    }
  }
}

}  // namespace trolley_sim
