#include "trolley_mapping/log_odds_grid.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace trolley_mapping
{
namespace
{
double logit(double p)
{
  return std::log(p / (1.0 - p));
}
void require(bool ok, const char* name, const std::string& what, double v)
{
  if (!ok)
    throw std::invalid_argument(std::string("mapping parameter '") + name + "' " + what + ", got " + std::to_string(v));
}
}  // namespace

void LogOddsParams::validate() const
{
  require(std::isfinite(hit_probability) && hit_probability > 0.5 && hit_probability < 1.0, "grid/hit_probability",
          "must be in (0.5, 1)", hit_probability);
  require(std::isfinite(miss_probability) && miss_probability > 0.0 && miss_probability < 0.5, "grid/miss_probability",
          "must be in (0, 0.5)", miss_probability);
  require(std::isfinite(min_log_odds) && min_log_odds < 0.0, "grid/min_log_odds", "must be < 0", min_log_odds);
  require(std::isfinite(max_log_odds) && max_log_odds > 0.0, "grid/max_log_odds", "must be > 0", max_log_odds);
  require(std::isfinite(occupied_probability) && occupied_probability > 0.5 && occupied_probability < 1.0,
          "grid/occupied_probability", "must be in (0.5, 1)", occupied_probability);
  require(std::isfinite(free_probability) && free_probability > 0.0 && free_probability < 0.5, "grid/free_probability",
          "must be in (0, 0.5)", free_probability);
  require(std::isfinite(max_range) && max_range > 0.0, "grid/max_range", "must be > 0", max_range);
}

LogOddsGrid::LogOddsGrid(double resolution, double origin_x, double origin_y, int width, int height,
                         const LogOddsParams& params)
  : params_(params)
  , resolution_(resolution)
  , origin_x_(origin_x)
  , origin_y_(origin_y)
  , width_(width)
  , height_(height)
{
  params_.validate();
  require(std::isfinite(resolution) && resolution > 0.0, "resolution", "must be > 0", resolution);
  if (width <= 0 || height <= 0 || static_cast<double>(width) * height > 4.0e8)
    throw std::invalid_argument("log-odds grid of " + std::to_string(width) + " x " + std::to_string(height) +
                                " cells: each side must be > 0 and the grid at most 4e8 cells");
  hit_ = static_cast<float>(logit(params_.hit_probability));
  miss_ = static_cast<float>(logit(params_.miss_probability));
  cells_.assign(static_cast<std::size_t>(width) * height, 0.0f);
  stamp_.assign(cells_.size(), 0u);
}

LogOddsGrid LogOddsGrid::covering(const Eigen::Vector2d& min, const Eigen::Vector2d& max, double margin,
                                  double resolution, const LogOddsParams& params)
{
  const double x0 = std::floor((min.x() - margin) / resolution) * resolution;
  const double y0 = std::floor((min.y() - margin) / resolution) * resolution;
  const int w = static_cast<int>(std::ceil((max.x() + margin - x0) / resolution)) + 1;
  const int h = static_cast<int>(std::ceil((max.y() + margin - y0) / resolution)) + 1;
  return LogOddsGrid(resolution, x0, y0, w, h, params);
}

bool LogOddsGrid::cellOf(double x, double y, int& cx, int& cy) const
{
  const double fx = std::floor((x - origin_x_) / resolution_), fy = std::floor((y - origin_y_) / resolution_);
  if (!(fx >= 0.0 && fy >= 0.0 && fx < width_ && fy < height_))
    return false;
  cx = static_cast<int>(fx);
  cy = static_cast<int>(fy);
  return true;
}

double LogOddsGrid::probability(int cx, int cy) const
{
  return 1.0 - 1.0 / (1.0 + std::exp(static_cast<double>(logOdds(cx, cy))));
}

void LogOddsGrid::update(std::size_t i, float delta)
{
  stamp_[i] = scan_;
  cells_[i] = std::clamp(cells_[i] + delta, static_cast<float>(params_.min_log_odds),
                         static_cast<float>(params_.max_log_odds));
}

void LogOddsGrid::insertScan(const Eigen::Vector2d& sensor, const Points2& points, double clear_length)
{
  ++scan_;
  if (scan_ == 0)  // wrapped after 4e9 scans: restart the stamps
  {
    std::fill(stamp_.begin(), stamp_.end(), 0u);
    scan_ = 1;
  }
  int sx, sy;
  if (!sensor.allFinite() || !cellOf(sensor.x(), sensor.y(), sx, sy))
    return;
  const double max_r = params_.max_range;
  // Hits first: one update per cell and scan.
  for (const Eigen::Vector2d& p : points)
  {
    int cx, cy;
    if (!p.allFinite() || (p - sensor).norm() > max_r || !cellOf(p.x(), p.y(), cx, cy))
      continue;
    const std::size_t i = index(cx, cy);
    if (stamp_[i] != scan_)
      update(i, hit_);
  }
  // Then the beams: Bresenham from the sensor's cell to the return's (exclusive), clipped at max_range.
  for (const Eigen::Vector2d& p : points)
  {
    if (!p.allFinite())
      continue;
    Eigen::Vector2d end = p;
    const double r = (p - sensor).norm();
    if (r > max_r)
      end = sensor + (p - sensor) * (max_r / r);
    const int ex = static_cast<int>(std::floor((end.x() - origin_x_) / resolution_));
    const int ey = static_cast<int>(std::floor((end.y() - origin_y_) / resolution_));
    int x = sx, y = sy;
    if (clear_length > 0.0 && r > clear_length && r <= max_r)
    {
      const Eigen::Vector2d start = p - (p - sensor) * (clear_length / r);
      if (!cellOf(start.x(), start.y(), x, y))
        continue;
    }
    const int dx = std::abs(ex - x), dy = -std::abs(ey - y);
    const int step_x = x < ex ? 1 : -1, step_y = y < ey ? 1 : -1;
    int err = dx + dy;
    while (!(x == ex && y == ey))
    {
      if (x < 0 || y < 0 || x >= width_ || y >= height_)
        break;
      const std::size_t i = index(x, y);
      if (stamp_[i] != scan_)
        update(i, miss_);
      const int e2 = 2 * err;
      if (e2 >= dy)
      {
        err += dy;
        x += step_x;
      }
      if (e2 <= dx)
      {
        err += dx;
        y += step_y;
      }
    }
  }
}

trolley::Grid LogOddsGrid::toGrid() const
{
  trolley::Grid g;
  g.width = width_;
  g.height = height_;
  g.resolution = resolution_;
  g.origin_x = origin_x_;
  g.origin_y = origin_y_;
  g.data.assign(cells_.size(), -1);
  const float occ = static_cast<float>(logit(params_.occupied_probability));
  const float fre = static_cast<float>(logit(params_.free_probability));
  for (std::size_t i = 0; i < cells_.size(); ++i)
  {
    if (stamp_[i] == 0)
      continue;
    if (cells_[i] > occ)
      g.data[i] = 100;
    else if (cells_[i] < fre)
      g.data[i] = 0;
  }
  return g;
}

}  // namespace trolley_mapping
