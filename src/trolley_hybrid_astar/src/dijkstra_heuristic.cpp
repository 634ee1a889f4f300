#include "trolley_hybrid_astar/dijkstra_heuristic.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace trolley_hybrid_astar
{

DijkstraHeuristic::DijkstraHeuristic(std::shared_ptr<const GridCollisionChecker> env, double cell_size)
  : env_(std::move(env))
  , cell_(cell_size)
{
  cw_ = static_cast<int>(std::ceil(env_->width() * env_->resolution() / cell_));
  ch_ = static_cast<int>(std::ceil(env_->height() * env_->resolution() / cell_));
  // A valid reference point p keeps its inscribed disk free: its distance to every obstacle cell
  // centre is >= r_insc, so the map cell holding p has a distance transform >= r_insc - half a
  // cell diagonal. A search cell is blocked when none of the map cells it overlaps reaches that.
  blocked_.assign(static_cast<std::size_t>(cw_) * ch_, 1);
  const double res = env_->resolution();
  const double threshold = env_->footprint().inscribedRadius() - res * std::sqrt(0.5);
  for (int my = 0; my < env_->height(); ++my)
    for (int mx = 0; mx < env_->width(); ++mx)
    {
      if (env_->cellDistance(mx, my) < threshold)
        continue;
      const int cx0 = static_cast<int>(mx * res / cell_),
                cx1 = std::min(cw_ - 1, static_cast<int>((mx + 1) * res / cell_));
      const int cy0 = static_cast<int>(my * res / cell_),
                cy1 = std::min(ch_ - 1, static_cast<int>((my + 1) * res / cell_));
      for (int cy = cy0; cy <= cy1; ++cy)
        for (int cx = cx0; cx <= cx1; ++cx)
          blocked_[static_cast<std::size_t>(cy) * cw_ + cx] = 0;
    }
}

int DijkstraHeuristic::cellIndex(double x, double y) const
{
  double lx, ly, lth;
  env_->toLocal(x, y, 0.0, lx, ly, lth);
  if (!(lx >= 0.0 && ly >= 0.0))
    return -1;
  const int cx = static_cast<int>(lx / cell_), cy = static_cast<int>(ly / cell_);
  if (cx >= cw_ || cy >= ch_)
    return -1;
  return cy * cw_ + cx;
}

void DijkstraHeuristic::setGoal(double x, double y)
{
  const int g = cellIndex(x, y);
  if (g == goal_cell_ && g >= 0)
    return;
  goal_cell_ = g;
  dist_.assign(blocked_.size(), std::numeric_limits<float>::infinity());
  settled_.assign(blocked_.size(), 0);
  settled_count_ = 0;
  heap_ = decltype(heap_)();
  if (g < 0)
    return;
  dist_[g] = 0.0f;
  heap_.push({ 0.0f, g });
}

double DijkstraHeuristic::cost(double x, double y)
{
  const int q = cellIndex(x, y);
  if (q < 0 || goal_cell_ < 0)
    return std::numeric_limits<double>::infinity();
  if (settled_[q])
    return dist_[q];
  static const int dx[8] = { 1, -1, 0, 0, 1, 1, -1, -1 };
  static const int dy[8] = { 0, 0, 1, -1, 1, -1, 1, -1 };
  const float step[2] = { static_cast<float>(cell_), static_cast<float>(cell_ * std::sqrt(2.0)) };
  while (!heap_.empty())
  {
    const Entry e = heap_.top();
    heap_.pop();
    if (settled_[e.second] || e.first > dist_[e.second])
      continue;
    settled_[e.second] = 1;
    ++settled_count_;
    const int cx = e.second % cw_, cy = e.second / cw_;
    for (int k = 0; k < 8; ++k)
    {
      const int nx = cx + dx[k], ny = cy + dy[k];
      if (nx < 0 || ny < 0 || nx >= cw_ || ny >= ch_)
        continue;
      const int n = ny * cw_ + nx;
      if (blocked_[n] || settled_[n])
        continue;
      const float nd = e.first + step[k < 4 ? 0 : 1];
      if (nd < dist_[n])
      {
        dist_[n] = nd;
        heap_.push({ nd, n });
      }
    }
    if (e.second == q)
      return e.first;
  }
  return std::numeric_limits<double>::infinity();
}

}  // namespace trolley_hybrid_astar
