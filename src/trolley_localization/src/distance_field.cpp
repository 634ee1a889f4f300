#include "trolley_localization/distance_field.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace trolley
{
namespace localization
{

namespace
{
constexpr double kInf = 1e20;

/// 1D squared distance transform of f (n samples, kInf where there is no site) into d: the lower
/// envelope of the parabolas (q - p)^2 + f[p]; v (n) and z (n + 1) are scratch.
void dt1d(const double* f, int n, double* d, int* v, double* z)
{
  int k = 0;
  v[0] = 0;
  z[0] = -kInf;
  z[1] = kInf;
  for (int q = 1; q < n; ++q)
  {
    double s = 0.0;
    while (true)
    {
      const int p = v[k];
      s = ((f[q] + static_cast<double>(q) * q) - (f[p] + static_cast<double>(p) * p)) / (2.0 * (q - p));
      if (s > z[k] || k == 0)
        break;
      --k;
    }
    if (s <= z[k])
    {  // k == 0 and the new parabola is below the first one everywhere
      v[0] = q;
      z[0] = -kInf;
      z[1] = kInf;
      continue;
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = kInf;
  }
  k = 0;
  for (int q = 0; q < n; ++q)
  {
    while (z[k + 1] < q)
      ++k;
    const int p = v[k];
    d[q] = std::min(kInf, static_cast<double>(q - p) * (q - p) + f[p]);
  }
}

/// Distance [cells] along each column from every cell to the nearest site of its column (a nonzero cell,
/// or with `zero_sites` a zero one), saturated at `cap` (cap = farther than cap - 1, or none). Two
/// row-major sweeps (down, up).
std::vector<uint16_t> columnDistances(const std::vector<uint8_t>& site, int width, int height, uint16_t cap,
                                      bool zero_sites = false)
{
  std::vector<uint16_t> g(static_cast<std::size_t>(width) * height);
  std::vector<uint16_t> run(static_cast<std::size_t>(width), cap);
  for (int y = 0; y < height; ++y)
  {
    const std::size_t row = static_cast<std::size_t>(y) * width;
    for (int x = 0; x < width; ++x)
    {
      run[x] = (site[row + x] == 0) == zero_sites ? 0 : static_cast<uint16_t>(std::min<int>(cap, run[x] + 1));
      g[row + x] = run[x];
    }
  }
  std::fill(run.begin(), run.end(), cap);
  for (int y = height - 1; y >= 0; --y)
  {
    const std::size_t row = static_cast<std::size_t>(y) * width;
    for (int x = 0; x < width; ++x)
    {
      run[x] = (site[row + x] == 0) == zero_sites ? 0 : static_cast<uint16_t>(std::min<int>(cap, run[x] + 1));
      g[row + x] = std::min(g[row + x], run[x]);
    }
  }
  return g;
}

/// Largest useful truncation: every distance inside a width x height grid is below width + height.
int fullRange(int width, int height)
{
  return std::min(width + height, 65534);
}
}  // namespace

std::vector<double> squaredDistanceTransform(const std::vector<uint8_t>& site, int width, int height, int max_cells)
{
  const std::size_t cells = static_cast<std::size_t>(std::max(width, 0)) * std::max(height, 0);
  std::vector<double> out(cells, kInf);
  if (width <= 0 || height <= 0 || site.size() != cells)
    return out;
  const int t = max_cells < 0 ? fullRange(width, height) : std::min(max_cells, fullRange(width, height));
  const double t2 = static_cast<double>(t) * t;
  // Columns: the distance to the nearest site of the column. A site farther than t along its
  // column is farther than t from the cell, so the saturated sweeps lose nothing within t.
  const std::vector<uint16_t> g = columnDistances(site, width, height, static_cast<uint16_t>(t + 1));
  // Rows: the lower envelope of the parabolas (x - x')^2 + g(x')^2 (Felzenszwalb-Huttenlocher).
  std::vector<double> f(static_cast<std::size_t>(width)), z(static_cast<std::size_t>(width) + 1);
  std::vector<int> v(static_cast<std::size_t>(width));
  for (int y = 0; y < height; ++y)
  {
    const std::size_t row = static_cast<std::size_t>(y) * width;
    bool any = false;
    for (int x = 0; x < width; ++x)
    {
      const uint16_t gx = g[row + x];
      any = any || gx <= t;
      f[x] = gx <= t ? static_cast<double>(gx) * gx : kInf;
    }
    if (!any)
      continue;  // no site within t of this row
    dt1d(f.data(), width, out.data() + row, v.data(), z.data());
    for (int x = 0; x < width; ++x)
      if (out[row + x] > t2)
        out[row + x] = kInf;
  }
  return out;
}

void DistanceFieldParams::validate() const
{
  if (!std::isfinite(max_distance) || max_distance <= 0.0)
    throw std::invalid_argument("distance field parameter 'max_distance' must be > 0, got " +
                                std::to_string(max_distance));
  if (occupied_threshold < 1 || occupied_threshold > 100)
    throw std::invalid_argument("distance field parameter 'occupied_threshold' must be in [1, 100], got " +
                                std::to_string(occupied_threshold));
}

DistanceField::DistanceField(const Grid& grid, const DistanceFieldParams& params) : grid_(grid), params_(params)
{
  params_.validate();
  if (grid.width <= 0 || grid.height <= 0)
    throw std::invalid_argument("map is empty (" + std::to_string(grid.width) + " x " + std::to_string(grid.height) +
                                " cells)");
  if (grid.data.size() != static_cast<std::size_t>(grid.width) * grid.height)
    throw std::invalid_argument("map data has " + std::to_string(grid.data.size()) + " cells, width x height is " +
                                std::to_string(static_cast<std::size_t>(grid.width) * grid.height));
  if (!std::isfinite(grid.resolution) || grid.resolution <= 0.0 || !std::isfinite(grid.origin_x) ||
      !std::isfinite(grid.origin_y) || !std::isfinite(grid.origin_yaw))
    throw std::invalid_argument("map resolution must be > 0 and its origin finite");
  const std::size_t cells = grid.data.size();
  const int w = grid.width, h = grid.height;
  const double res = grid.resolution, maxd = params_.max_distance;
  // Only distances below t cells survive the clamp: (D - 0.5) * res >= max_distance beyond.
  const int t = static_cast<int>(std::min(std::ceil(maxd / res + 0.5), static_cast<double>(fullRange(w, h))));
  std::vector<uint8_t> occ(cells);
  for (std::size_t i = 0; i < cells; ++i)
    occ[i] = grid.data[i] >= params_.occupied_threshold ? 1 : 0;
  // Free cells: the distance to the nearest occupied cell centre, truncated at t.
  const std::vector<double> d_occ = squaredDistanceTransform(occ, w, h, t);
  // Occupied cells (few, walls a few cells thick): the nearest free cell centre, searched along
  // the row outwards from the cell over the column distances to free cells, until the row offset
  // alone exceeds the best found (exact within t, like the transform).
  const std::vector<uint16_t> g_free = columnDistances(occ, w, h, static_cast<uint16_t>(t + 1), true);
  const auto squared_to_free = [&](int x, int y) {
    const std::size_t row = static_cast<std::size_t>(y) * w;
    double best = kInf;
    for (int k = 0; k <= t && static_cast<double>(k) * k < best; ++k)
      for (const int xx : { x - k, x + k })
      {
        if (xx < 0 || xx >= w || (k == 0 && xx != x))
          continue;
        const int gx = g_free[row + xx];
        if (gx <= t)
          best = std::min(best, static_cast<double>(k) * k + static_cast<double>(gx) * gx);
      }
    return best;
  };
  field_.resize(cells);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
    {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      double d;
      if (occ[i])
      {
        const double d2 = squared_to_free(x, y);
        d = d2 >= kInf ? -maxd : -(std::sqrt(d2) - 0.5) * res;
      }
      else
        d = d_occ[i] >= kInf ? maxd : (std::sqrt(d_occ[i]) - 0.5) * res;
      field_[i] = static_cast<float>(std::clamp(d, -maxd, maxd));
    }
  inv_res_ = 1.0 / res;
  cos_ = std::cos(grid.origin_yaw);
  sin_ = std::sin(grid.origin_yaw);
}

void DistanceField::toGrid(double x, double y, double& u, double& v) const
{
  const double dx = x - grid_.origin_x, dy = y - grid_.origin_y;
  u = (cos_ * dx + sin_ * dy) * inv_res_ - 0.5;
  v = (-sin_ * dx + cos_ * dy) * inv_res_ - 0.5;
}

double DistanceField::signedDistance(double x, double y) const
{
  double gx, gy;
  return signedDistance(x, y, gx, gy);
}

double DistanceField::signedDistance(double x, double y, double& gx, double& gy) const
{
  gx = gy = 0.0;
  if (field_.empty())
    return params_.max_distance;
  double u, v;
  toGrid(x, y, u, v);
  if (!(u >= -0.5 && v >= -0.5 && u < grid_.width - 0.5 && v < grid_.height - 0.5))
    return params_.max_distance;  // outside (or NaN)
  const double fu = std::floor(u), fv = std::floor(v);
  const int i = static_cast<int>(fu), j = static_cast<int>(fv);
  const double a = u - fu, b = v - fv;
  const double f00 = cell(std::max(i, 0), std::max(j, 0));
  const double f10 = cell(std::min(i + 1, grid_.width - 1), std::max(j, 0));
  const double f01 = cell(std::max(i, 0), std::min(j + 1, grid_.height - 1));
  const double f11 = cell(std::min(i + 1, grid_.width - 1), std::min(j + 1, grid_.height - 1));
  const double d = (1 - a) * (1 - b) * f00 + a * (1 - b) * f10 + (1 - a) * b * f01 + a * b * f11;
  const double du = ((1 - b) * (f10 - f00) + b * (f11 - f01)) * inv_res_;
  const double dv = ((1 - a) * (f01 - f00) + a * (f11 - f10)) * inv_res_;
  gx = cos_ * du - sin_ * dv;  // grid axes -> map axes
  gy = sin_ * du + cos_ * dv;
  return d;
}

double DistanceField::nearestDistance(double x, double y) const
{
  if (field_.empty())
    return params_.max_distance;
  double u, v;
  toGrid(x, y, u, v);
  if (!(u >= -0.5 && v >= -0.5 && u < grid_.width - 0.5 && v < grid_.height - 0.5))
    return params_.max_distance;
  return std::fabs(field_[static_cast<std::size_t>(v + 0.5) * grid_.width + static_cast<std::size_t>(u + 0.5)]);
}

}  // namespace localization
}  // namespace trolley
