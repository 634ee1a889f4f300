#ifndef TROLLEY_HYBRID_ASTAR_DIJKSTRA_HEURISTIC_H
#define TROLLEY_HYBRID_ASTAR_DIJKSTRA_HEURISTIC_H

/// @file dijkstra_heuristic.h
/// The 2D obstacle heuristic of the Hybrid A* search (no ROS).

#include <cstdint>
#include <functional>
#include <memory>
#include <queue>
#include <utility>
#include <vector>

#include "trolley_hybrid_astar/collision_checker.h"

namespace trolley_hybrid_astar
{

/// Lazy 2D Dijkstra from the goal over the search grid. A cell is blocked only when no reference
/// point in it can be collision-free (its obstacle distance is below the inscribed radius minus
/// the cell's half diagonal), so an infinite cost proves the goal unreachable.
class DijkstraHeuristic
{
public:
  DijkstraHeuristic(std::shared_ptr<const GridCollisionChecker> env, double cell_size);
  /// Sets the goal (map frame); keeps the cached field when the goal cell is unchanged.
  void setGoal(double x, double y);
  /// Shortest 8-connected distance from the point's cell to the goal cell [m]; infinity when
  /// unreachable or outside the grid.
  double cost(double x, double y);
  int settledCells() const { return settled_count_; }

private:
  int cellIndex(double x, double y) const;
  std::shared_ptr<const GridCollisionChecker> env_;
  double cell_;
  int cw_{ 0 }, ch_{ 0 };
  int goal_cell_{ -1 };
  std::vector<uint8_t> blocked_;
  std::vector<float> dist_;
  std::vector<uint8_t> settled_;
  int settled_count_{ 0 };
  using Entry = std::pair<float, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> heap_;
};

}  // namespace trolley_hybrid_astar

#endif  // TROLLEY_HYBRID_ASTAR_DIJKSTRA_HEURISTIC_H
