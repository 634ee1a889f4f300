#ifndef TROLLEY_HYBRID_ASTAR_REPLAN_H
#define TROLLEY_HYBRID_ASTAR_REPLAN_H

/// @file replan.h
/// Replanning around unmapped static objects (issue 19), no ROS:
///  - ReplanParams: config/planner.yaml `replanning/` (own trolley::ParamTable);
///  - LocalLayer: the obstacle detector's CLASS_STATIC objects as inflated discs stamped over the
///    static map (the planner's collision checker then sees them), cleared when they are no longer
///    reported as static for clear_time;
///  - path helpers: the predicted pose (the current path propagated over a lookahead, so a replan
///    while moving keeps the part of the path the assembly is on), splicing, and the path truncated
///    to stop before a blockage;
///  - BlockagePatience: the wait for a way around (retry period, patience, replans count).

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "trolley_common/grid.h"
#include "trolley_common/param_table.h"
#include "trolley_hybrid_astar/assembly_state_space.h"

namespace trolley_hybrid_astar
{

/// SI units.
struct ReplanParams
{
  bool enabled{ true };          ///< use /trolley/obstacles' static objects at all
  double inflation{ 0.15 };      ///< added to an object's radius in the local layer [m]
  double clear_time{ 1.5 };      ///< an object not reported as static for this long leaves the layer [s]
  double move_tolerance{ 0.2 };  ///< a layer object that moved, grew or shrank more than this is stamped anew [m]
  int max_obstacles{ 50 };       ///< static objects in the layer at most (further new ones are ignored)
  double lookahead_time{ 1.0 };  ///< the replan starts where the assembly is after this at its speed [s]
  double stop_distance{ 0.5 };   ///< a truncated path ends this far (arc length) before the blockage [m]
  double retry_period{ 1.0 };    ///< while blocked, replan this often [s]
  double patience{ 30.0 };       ///< blocked for this long: the transport ends with BLOCKED [s]

  /// Throws std::invalid_argument (trolley::ParamError) naming the first bad parameter.
  void validate() const;
};

/// The table of ReplanParams (config/planner.yaml `replanning/`, without the prefix).
const trolley::ParamTable<ReplanParams>& replanParamTable();

/// One obstacle of an ObstacleArray as the layer needs it.
struct ObservedObstacle
{
  std::uint32_t id{ 0 };
  bool is_static{ false };                   ///< CLASS_STATIC
  double x{ 0.0 }, y{ 0.0 }, radius{ 0.0 };  ///< map frame [m]
};

struct LayerObstacle
{
  std::uint32_t id{ 0 };
  double x{ 0.0 }, y{ 0.0 }, radius{ 0.0 };    ///< as stamped (radius without inflation) [m]
  double first_seen{ 0.0 }, last_seen{ 0.0 };  ///< [s]
};

class LocalLayer
{
public:
  explicit LocalLayer(const ReplanParams& params = ReplanParams()) : params_(params) {}
  void setParams(const ReplanParams& params) { params_ = params; }

  /// One obstacle report at `stamp` [s]: static objects enter or refresh the layer (non-finite or
  /// negative values are ignored). True when the stamped geometry changed (a new object, or one
  /// moved, grew or shrank by more than move_tolerance).
  bool update(const std::vector<ObservedObstacle>& obstacles, double stamp);
  /// Removes objects not reported as static since now - clear_time. True when any was removed.
  bool expire(double now);
  void clear() { obstacles_.clear(); }

  const std::vector<LayerObstacle>& obstacles() const { return obstacles_; }
  bool empty() const { return obstacles_.empty(); }
  /// The object nearest to (x, y) (nullptr when empty); `distance` to its inflated rim [m].
  const LayerObstacle* nearest(double x, double y, double* distance = nullptr) const;
  /// `map` with every object stamped as an occupied disc of radius + inflation (cell centres inside).
  trolley::Grid compose(const trolley::Grid& map) const;

private:
  ReplanParams params_;
  std::vector<LayerObstacle> obstacles_;
};

/// Cumulative arc length of the path's waypoints [m] (0 at the first).
std::vector<double> arcLengths(const std::vector<Pose2>& path);
/// First index k >= from with arc length from `from` >= distance (the last index if none).
std::size_t indexAhead(const std::vector<Pose2>& path, std::size_t from, double distance);
/// path[from..j] with j the last waypoint at least stop_distance (arc length) before
/// path[blocked]; empty when none (the assembly is already within stop_distance: stop where it is).
std::vector<Pose2> truncateBefore(const std::vector<Pose2>& path, std::size_t from, std::size_t blocked,
                                  double stop_distance);
/// path[from..to] followed by `tail` (whose first pose, the same as path[to], is dropped).
std::vector<Pose2> splice(const std::vector<Pose2>& path, std::size_t from, std::size_t to,
                          const std::vector<Pose2>& tail);

/// Where a replan starts: standing (both |v| < stop_speed, the server's) the current pose (`index` = npos); moving,
/// the waypoint lookahead_time x |v| ahead of `progress` on the current path, kept (from progress)
/// in the new path.
struct ReplanStart
{
  static constexpr std::size_t npos = static_cast<std::size_t>(-1);
  Pose2 pose;
  std::size_t index{ npos };
  bool moving() const { return index != npos; }
};
/// Both robots slower than stop_speed.
bool standing(double v_leader, double v_follower, double stop_speed);
ReplanStart replanStart(const std::vector<Pose2>& path, std::size_t progress, const Pose2& current, double v_leader,
                        double v_follower, double stop_speed, const ReplanParams& params);

/// The wait for a way around a blockage.
class BlockagePatience
{
public:
  void reset();  ///< a new goal (replans back to 0)
  /// A replan around a blockage failed at `now` [s]: the wait starts (if not yet waiting).
  void failed(double now);
  /// A replan around a blockage succeeded: the wait ends.
  void succeeded();
  bool waiting() const { return waiting_; }
  /// Waiting and retry_period since the last attempt.
  bool retryDue(double now, const ReplanParams& p) const { return waiting_ && now - last_try_ >= p.retry_period; }
  /// Waiting for at least `patience`.
  bool exhausted(double now, const ReplanParams& p) const { return waiting_ && now - since_ >= p.patience; }
  double waited(double now) const { return waiting_ ? now - since_ : 0.0; }
  std::uint32_t replans() const { return replans_; }

private:
  bool waiting_{ false };
  double since_{ 0.0 }, last_try_{ 0.0 };
  std::uint32_t replans_{ 0 };
};

}  // namespace trolley_hybrid_astar

#endif  // TROLLEY_HYBRID_ASTAR_REPLAN_H
