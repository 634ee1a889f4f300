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
}  // namespace

std::vector<double> squaredDistanceTransform(const std::vector<uint8_t>& site, int width, int height)
{
  const std::size_t cells = static_cast<std::size_t>(width) * height;
  std::vector<double> out(cells, kInf);
  if (width <= 0 || height <= 0 || site.size() != cells)
    return out;
  const int n = std::max(width, height);
  std::vector<double> f(n), d(n), z(n + 1);
  std::vector<int> v(n);
  // columns
  for (int x = 0; x < width; ++x)
  {
    for (int y = 0; y < height; ++y)
      f[y] = site[static_cast<std::size_t>(y) * width + x] ? 0.0 : kInf;
    dt1d(f.data(), height, d.data(), v.data(), z.data());
    for (int y = 0; y < height; ++y)
      out[static_cast<std::size_t>(y) * width + x] = d[y];
  }
  // rows
  for (int y = 0; y < height; ++y)
  {
    double* row = out.data() + static_cast<std::size_t>(y) * width;
    std::copy(row, row + width, f.begin());
    dt1d(f.data(), width, d.data(), v.data(), z.data());
    std::copy(d.begin(), d.begin() + width, row);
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
  std::vector<uint8_t> occ(cells), fre(cells);
  for (std::size_t i = 0; i < cells; ++i)
  {
    occ[i] = grid.data[i] >= params_.occupied_threshold ? 1 : 0;
    fre[i] = 1 - occ[i];
  }
  const std::vector<double> d_occ = squaredDistanceTransform(occ, grid.width, grid.height);
  const std::vector<double> d_free = squaredDistanceTransform(fre, grid.width, grid.height);
  const double res = grid.resolution, maxd = params_.max_distance;
  field_.resize(cells);
  for (std::size_t i = 0; i < cells; ++i)
  {
    double d;
    if (occ[i])
      d = d_free[i] >= kInf ? -maxd : -(std::sqrt(d_free[i]) - 0.5) * res;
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
