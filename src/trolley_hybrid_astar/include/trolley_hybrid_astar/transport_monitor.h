#ifndef TROLLEY_HYBRID_ASTAR_TRANSPORT_MONITOR_H
#define TROLLEY_HYBRID_ASTAR_TRANSPORT_MONITOR_H

/// @file transport_monitor.h
/// The planner's monitor of the active transport (no ROS): progress along the path, goal reached,
/// replanning after a map change or when the path ahead is blocked. The nodelet runs check() at
/// monitor_rate and turns each verdict into feedback, a result or a replan.

#include <cstddef>
#include <functional>
#include <vector>

#include "trolley_hybrid_astar/assembly_state_space.h"

namespace trolley_hybrid_astar
{

class TransportMonitor
{
public:
  /// What the monitor decided.
  enum class Verdict
  {
    kIdle,           ///< no path to monitor
    kOnTrack,        ///< progress updated, nothing to do
    kReached,        ///< within the goal tolerance and both robots stopped
    kReplanMapped,   ///< the map changed since the path was planned
    kReplanBlocked,  ///< a waypoint ahead is no longer collision-free
  };
  struct Check
  {
    Verdict verdict{ Verdict::kIdle };
    std::size_t progress{ 0 };         ///< waypoint reached
    double distance_remaining{ 0.0 };  ///< along the path from the reference point [m]
    double to_goal{ 0.0 };             ///< reference point to goal [m]
    int blocked{ -1 };                 ///< first blocked waypoint (kReplanBlocked)
  };
  /// First waypoint at or after `from` that is blocked, -1 if none (PlannerCore::firstBlocked).
  using BlockedFn = std::function<int(const std::vector<Pose2>& path, std::size_t from)>;

  /// Waypoints searched ahead of the last progress (paths may pass a place twice).
  static constexpr std::size_t kWindow = 40;

  /// A new goal (its path comes with setPath()).
  void start(const Pose2& goal, double tolerance);
  /// The path being executed (progress from its start).
  void setPath(const std::vector<Pose2>& path);
  void clearPath();
  /// The map changed: the next check() replans (while a path is active).
  void mapChanged() { map_changed_ = true; }

  /// One monitor cycle at the reference pose `ref` with the robots' speeds v [m/s]; `stop_speed`
  /// [m/s]: both below it count as stopped. A map change is reported once.
  Check check(const Pose2& ref, double v_leader, double v_follower, double stop_speed, const BlockedFn& blocked);

  const std::vector<Pose2>& path() const { return path_; }
  /// Length of the path [m] (0 when none).
  double pathLength() const { return cumulative_.empty() ? 0.0 : cumulative_.back(); }
  std::size_t progress() const { return progress_; }
  const Pose2& goal() const { return goal_; }
  double tolerance() const { return tolerance_; }

private:
  Pose2 goal_;
  double tolerance_{ 0.3 };
  std::vector<Pose2> path_;
  std::vector<double> cumulative_;
  std::size_t progress_{ 0 };
  bool map_changed_{ false };
};

const char* toString(TransportMonitor::Verdict v);

}  // namespace trolley_hybrid_astar

#endif  // TROLLEY_HYBRID_ASTAR_TRANSPORT_MONITOR_H
