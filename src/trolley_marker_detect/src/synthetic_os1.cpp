#include "trolley_marker_detect/synthetic_os1.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace trolley_marker_detect
{
namespace
{
/// One primitive crossed by a column's ray in the horizontal plane.
struct Hit
{
  double t;  ///< horizontal distance from the LiDAR [m]
  double z_min;
  double z_max;
  float intensity;
};

void writePoint(uint8_t* p, float x, float y, float z, float intensity, uint16_t ring)
{
  std::memcpy(p + 0, &x, 4);
  std::memcpy(p + 4, &y, 4);
  std::memcpy(p + 8, &z, 4);
  std::memcpy(p + 16, &intensity, 4);
  std::memcpy(p + 20, &ring, 2);
}

void addBox(Scene& scene, double cx, double cy, double yaw, double half_len, double half_wid, double z_max,
            float intensity)
{
  const double c = std::cos(yaw), s = std::sin(yaw);
  double px[4], py[4];
  const double lx[4] = { half_len, -half_len, -half_len, half_len };
  const double ly[4] = { half_wid, half_wid, -half_wid, -half_wid };
  for (int i = 0; i < 4; ++i)
  {
    px[i] = cx + c * lx[i] - s * ly[i];
    py[i] = cy + s * lx[i] + c * ly[i];
  }
  for (int i = 0; i < 4; ++i)
    scene.plates.push_back({ px[i], py[i], px[(i + 1) % 4], py[(i + 1) % 4], 0.0, z_max, intensity });
}
}  // namespace

CloudView SyntheticFrame::view() const
{
  return makeCloudView(data.data(), data.size(), width, height, point_step, row_step, false, fields);
}

SyntheticFrame renderOs1(const Scene& scene, const Os1Config& cfg, std::mt19937& rng)
{
  SyntheticFrame frame;
  frame.point_step = 32;
  frame.fields = { { "x", 0, trolley::kFloat32, 1 },
                   { "y", 4, trolley::kFloat32, 1 },
                   { "z", 8, trolley::kFloat32, 1 },
                   { "intensity", 16, trolley::kFloat32, 1 },
                   { "ring", 20, trolley::kUint16, 1 } };
  const int cols = std::max(1, cfg.columns), rings = std::max(1, cfg.rings);
  std::normal_distribution<double> noise(0.0, 1.0);

  std::vector<double> tan_el(rings), cos_el(rings), sin_el(rings);
  for (int r = 0; r < rings; ++r)
  {
    // Ring 0 is the top beam, as in the Ouster driver.
    const double el = rings > 1 ? 0.5 * cfg.vertical_fov - cfg.vertical_fov * r / (rings - 1) : 0.0;
    tan_el[r] = std::tan(el);
    cos_el[r] = std::cos(el);
    sin_el[r] = std::sin(el);
  }

  // Organised: every (ring, column) slot; unorganised: returns only, appended in column order.
  std::vector<uint8_t>& out = frame.data;
  if (cfg.organised)
    out.assign(static_cast<std::size_t>(cols) * rings * frame.point_step, 0);
  else
    out.reserve(static_cast<std::size_t>(cols) * rings * frame.point_step);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::size_t n_out = 0;

  std::vector<Hit> hits;
  for (int c = 0; c < cols; ++c)
  {
    const double az = -M_PI + 2.0 * M_PI * (c + 0.5) / cols;
    const double dx = std::cos(az), dy = std::sin(az);
    hits.clear();
    for (const Cylinder& cy : scene.cylinders)
    {
      // |L + t d - C|^2 = R^2 with |d| = 1: t^2 + 2 b t + q = 0.
      const double ox = cfg.lidar_x - cy.x, oy = cfg.lidar_y - cy.y;
      const double b = ox * dx + oy * dy;
      const double q = ox * ox + oy * oy - cy.radius * cy.radius;
      const double disc = b * b - q;
      if (q <= 0.0 || disc < 0.0)
        continue;
      const double t = -b - std::sqrt(disc);
      if (t > 0.0)
        hits.push_back({ t, cy.z_min, cy.z_max, cy.intensity });
    }
    for (const Plate& p : scene.plates)
    {
      // L + t d = P0 + u (P1 - P0), u in [0, 1].
      const double ex = p.x1 - p.x0, ey = p.y1 - p.y0;
      const double den = dx * (-ey) - dy * (-ex);
      if (std::fabs(den) < 1e-12)
        continue;
      const double rx = p.x0 - cfg.lidar_x, ry = p.y0 - cfg.lidar_y;
      const double t = (rx * (-ey) - ry * (-ex)) / den;
      const double u = (dx * ry - dy * rx) / den;
      if (t > 0.0 && u >= 0.0 && u <= 1.0)
        hits.push_back({ t, p.z_min, p.z_max, p.intensity });
    }
    std::sort(hits.begin(), hits.end(), [](const Hit& a, const Hit& b) { return a.t < b.t; });

    for (int r = 0; r < rings; ++r)
    {
      double t_best = std::numeric_limits<double>::infinity();
      float inten = 0.0f;
      if (scene.floor && tan_el[r] < -1e-9)
      {
        t_best = -cfg.lidar_z / tan_el[r];
        inten = scene.floor_intensity;
      }
      for (const Hit& h : hits)
      {
        if (h.t >= t_best)
          break;
        const double z = cfg.lidar_z + h.t * tan_el[r];
        if (z >= h.z_min && z <= h.z_max)
        {
          t_best = h.t;
          inten = h.intensity;
          break;
        }
      }
      double range = t_best / cos_el[r];
      const bool hit = std::isfinite(range) && range <= cfg.max_range;
      if (hit)
        range += cfg.range_noise * noise(rng);
      const bool valid = hit && range >= cfg.min_range;
      if (!valid && !cfg.organised)
        continue;
      uint8_t* p;
      if (cfg.organised)
        p = out.data() + (static_cast<std::size_t>(r) * cols + c) * frame.point_step;
      else
      {
        out.resize(out.size() + frame.point_step, 0);
        p = out.data() + n_out * frame.point_step;
      }
      ++n_out;
      if (!valid)
      {
        writePoint(p, nan, nan, nan, 0.0f, static_cast<uint16_t>(r));
        continue;
      }
      const float i_noisy = static_cast<float>(std::max(0.0, inten * (1.0 + cfg.intensity_noise * noise(rng))));
      writePoint(p, static_cast<float>(range * cos_el[r] * dx), static_cast<float>(range * cos_el[r] * dy),
                 static_cast<float>(range * sin_el[r]), i_noisy, static_cast<uint16_t>(r));
    }
  }
  if (cfg.organised)
  {
    frame.width = static_cast<uint32_t>(cols);
    frame.height = static_cast<uint32_t>(rings);
  }
  else
  {
    frame.width = static_cast<uint32_t>(n_out);
    frame.height = 1;
  }
  frame.row_step = frame.width * frame.point_step;
  return frame;
}

Scenario makeScenario(const ScenarioOptions& o, uint32_t seed)
{
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  auto U = [&](double a, double b) { return a + (b - a) * uni(rng); };
  Scenario sc;
  Scene& s = sc.scene;
  const double d = o.marker_range, b = o.marker_bearing;
  const double mx = d * std::cos(b), my = d * std::sin(b);

  // Room: walls 3 m high at random distances beyond the leader, low reflectivity.
  const double x_fwd = std::max(mx, 0.0) + U(2.0, 6.0), x_back = -U(2.0, 5.0);
  const double y_left = std::max(my, 0.0) + U(2.0, 5.0), y_right = std::min(my, 0.0) - U(2.0, 5.0);
  const double wx[4] = { x_fwd, x_back, x_back, x_fwd }, wy[4] = { y_left, y_left, y_right, y_right };
  for (int i = 0; i < 4; ++i)
    s.plates.push_back({ wx[i], wy[i], wx[(i + 1) % 4], wy[(i + 1) % 4], 0.0, 3.0, static_cast<float>(U(15.0, 70.0)) });

  // The trolley stack between the rotation centres (box up to 1 m) and the leader's chassis.
  addBox(s, 0.5 * mx, 0.5 * my, b, 0.5 * d + 0.1, 0.5 * o.stack_width, 1.0, 35.0f);
  if (o.marker)
  {
    const double heading = b + U(-0.6, 0.6);
    addBox(s, mx, my, heading, 0.30, 0.25, 0.40, 25.0f);
    s.cylinders.push_back({ mx, my, o.marker_radius, o.marker_z_min, o.marker_z_max, o.marker_intensity });
    sc.has_marker = true;
    sc.marker_x = mx;
    sc.marker_y = my;
  }

  // Keeps generated objects away from the marker, the stack and the follower.
  auto clear_of_assembly = [&](double x, double y, double clearance) {
    if (std::hypot(x - mx, y - my) < clearance + 0.35 || std::hypot(x, y) < clearance + 0.5)
      return false;
    // Distance to the stack axis segment from the follower to the leader.
    const double t = std::clamp((x * mx + y * my) / (d * d), 0.0, 1.0);
    return std::hypot(x - t * mx, y - t * my) > clearance + 0.5 * o.stack_width;
  };
  auto random_place = [&](double clearance, double& x, double& y) {
    for (int k = 0; k < 100; ++k)
    {
      x = U(x_back + 0.5, x_fwd - 0.5);
      y = U(y_right + 0.5, y_left - 0.5);
      if (clear_of_assembly(x, y, clearance))
        return;
    }
  };
  // A place inside the detector's crop (near the stack's range, ahead) but clear of the marker.
  auto crop_place = [&](double clearance, double& x, double& y) {
    for (int k = 0; k < 100; ++k)
    {
      const double rr = d + U(-0.3, 0.3), bb = U(-0.9, 0.9);
      x = rr * std::cos(bb);
      y = rr * std::sin(bb);
      if (clear_of_assembly(x, y, clearance))
        return;
    }
    random_place(clearance, x, y);
  };

  for (int i = 0; i < o.people; ++i)
  {
    const double r = U(0.18, 0.25), h = U(1.55, 1.90);
    double x, y;
    if (i % 2 == 0)
      crop_place(r, x, y);
    else
      random_place(r, x, y);
    s.cylinders.push_back({ x, y, r, 0.0, h, static_cast<float>(U(10.0, 45.0)) });
    if (i % 2 == 1 || i == 0)  // a safety vest: retroreflective band over the torso
      s.cylinders.push_back({ x, y, r + 0.01, 1.00, 1.40, static_cast<float>(U(150.0, 250.0)) });
  }

  for (int i = 0; i < o.decoys; ++i)
  {
    double x, y;
    const float inten = static_cast<float>(U(180.0, 255.0));
    switch (i % 5)
    {
      case 0:  // thin reflective pole (cable guard, tape on a post) in the marker band
        crop_place(0.1, x, y);
        s.cylinders.push_back({ x, y, U(0.012, 0.025), 0.6, 1.8, inten });
        break;
      case 1:  // thick reflective pillar wrap
        crop_place(0.3, x, y);
        s.cylinders.push_back({ x, y, U(0.10, 0.16), 0.9, 1.7, inten });
        break;
      case 2:  // flat sign 0.3 .. 0.6 m wide, facing roughly toward the follower
      {
        crop_place(0.4, x, y);
        const double w = U(0.30, 0.60), yaw = std::atan2(y, x) + M_PI / 2 + U(-0.5, 0.5);
        const double z0 = U(0.9, 1.3);
        s.plates.push_back({ x - 0.5 * w * std::cos(yaw), y - 0.5 * w * std::sin(yaw), x + 0.5 * w * std::cos(yaw),
                             y + 0.5 * w * std::sin(yaw), z0, z0 + U(0.2, 0.4), inten });
        break;
      }
      case 3:  // a marker-sized reflector, but low (below the marker band)
        crop_place(0.1, x, y);
        s.cylinders.push_back({ x, y, o.marker_radius, 0.15, U(0.5, 0.9), inten });
        break;
      default:  // a marker-sized reflector in the band but out of the stack's reach
      {
        const double rr = d + (uni(rng) < 0.5 ? -1.0 : 1.0) * U(0.9, 2.0), bb = U(-1.2, 1.2);
        x = std::max(0.6, rr) * std::cos(bb);
        y = std::max(0.6, rr) * std::sin(bb);
        for (int k = 0; k < 100 && (!clear_of_assembly(x, y, 0.1) || std::fabs(std::hypot(x, y) - d) < 0.8); ++k)
          random_place(0.1, x, y);
        if (std::fabs(std::hypot(x, y) - d) < 0.8)
          break;  // no place out of the stack's reach in this room: leave this decoy out
        s.cylinders.push_back({ x, y, o.marker_radius, o.marker_z_min, o.marker_z_max, inten });
        break;
      }
    }
  }

  if (o.marker && o.occluded_fraction > 0.0)
  {
    // A person between the sensor and the marker whose silhouette covers `occluded_fraction` of
    // the marker's angular width (from the +bearing side) as seen from the LiDAR.
    const double lx = mx - 0.2, ly = my;  // LiDAR at x = 0.2 (default mount)
    const double dm = std::hypot(lx, ly), am = std::atan2(ly, lx);
    const double rp = 0.22, sp = 0.6 * dm;
    const double half_m = std::asin(std::min(1.0, o.marker_radius / dm)), half_p = std::asin(rp / sp);
    const double f = std::min(1.0, o.occluded_fraction);
    const double ap = am + half_m - 2.0 * half_m * f + half_p;
    s.cylinders.push_back({ 0.2 + sp * std::cos(ap), sp * std::sin(ap), rp, 0.0, 1.8, 30.0f });
  }
  return sc;
}

}  // namespace trolley_marker_detect
