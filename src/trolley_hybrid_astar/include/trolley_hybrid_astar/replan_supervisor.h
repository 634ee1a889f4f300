#ifndef TROLLEY_HYBRID_ASTAR_REPLAN_SUPERVISOR_H
#define TROLLEY_HYBRID_ASTAR_REPLAN_SUPERVISOR_H

/// @file replan_supervisor.h
/// Replanning around unmapped static objects for the active transport (issue 19), no ROS. Owns the
/// static map and the local layer (replan.h) and keeps the planner's map = static map + layer;
/// when the TransportMonitor finds the rest of the path blocked it replans from the predicted
/// pose (replanStart) to the goal and splices the new path onto the part being driven; if there is
/// no way around it sets the path truncated before the blockage (the assembly stops safely) and
/// retries every retry_period until a way is found (the object left, or a gap opened) or the
/// patience runs out (BLOCKED). The nodelet only converts messages and time and publishes.

#include <cstdint>
#include <string>
#include <vector>

#include "trolley_common/grid.h"
#include "trolley_hybrid_astar/planner_core.h"
#include "trolley_hybrid_astar/replan.h"
#include "trolley_hybrid_astar/transport_monitor.h"

namespace trolley_hybrid_astar
{

class ReplanSupervisor
{
public:
  enum class Outcome
  {
    kNone,       ///< nothing to do (not waiting, or no retry due)
    kReplanned,  ///< a path around the blockage is set on the monitor: publish it
    kWaiting,    ///< no way around (yet): the monitor's path is the truncated one: publish it
    kBlocked,    ///< the patience ran out: end the transport with BLOCKED (status says why)
  };
  struct Result
  {
    Outcome outcome{ Outcome::kNone };
    std::string status;  ///< for feedback and the log
    PlanResult plan;     ///< the planner's last answer (kReplanned, kWaiting, kBlocked)
  };

  ReplanSupervisor(PlannerCore& core, TransportMonitor& monitor, const ReplanParams& params);

  const ReplanParams& params() const { return params_; }

  /// The static map (throws std::invalid_argument on a malformed grid; the old one stays).
  void setStaticMap(const trolley::Grid& map);
  bool hasStaticMap() const { return !static_map_.empty(); }
  /// An obstacle report at `stamp` [s] (ignored when !enabled).
  void observe(const std::vector<ObservedObstacle>& obstacles, double stamp);
  /// Expires layer objects at `now` and, if the layer changed, sets the planner's map to the
  /// static map + layer. Returns true when it did.
  bool sync(double now);
  const LocalLayer& layer() const { return layer_; }

  /// A new goal or the end of one: the wait and the replan count are reset.
  void reset() { patience_.reset(); }
  bool waiting() const { return patience_.waiting(); }
  /// A path to the goal was planned otherwise (after a map change): the wait, if any, ends.
  void resolved()
  {
    if (patience_.waiting())
      patience_.succeeded();
  }
  std::uint32_t replans() const { return patience_.replans(); }
  double waited(double now) const { return patience_.waited(now); }

  /// The monitor found waypoint `check.blocked` blocked (progress `check.progress`) with the robots at
  /// `ref` and speeds v_leader, v_follower: replans (kReplanned) or truncates and waits (kWaiting,
  /// kBlocked with patience 0).
  Result onBlocked(const TransportMonitor::Check& check, const Pose2& ref, double v_leader, double v_follower,
                   double stop_speed, double now);
  /// While waiting, once per monitor cycle: retries when due (kReplanned / kNone), or kBlocked when
  /// the patience ran out.
  Result whileWaiting(const Pose2& ref, double v_leader, double v_follower, double stop_speed, double now);

private:
  /// Plans from replanStart() to the goal; on success splices and sets the monitor's path.
  bool replan(const Pose2& ref, double v_leader, double v_follower, double stop_speed, std::size_t limit,
              PlanResult& out);
  std::string describe(const Pose2& at, double along) const;

  PlannerCore& core_;
  TransportMonitor& monitor_;
  ReplanParams params_;
  LocalLayer layer_;
  BlockagePatience patience_;
  trolley::Grid static_map_;
  bool dirty_{ false };
  std::string blockage_;  ///< what blocked the path ("static obstacle 12 at 4.1 m")
};

const char* toString(ReplanSupervisor::Outcome o);

}  // namespace trolley_hybrid_astar

#endif  // TROLLEY_HYBRID_ASTAR_REPLAN_SUPERVISOR_H
