#ifndef TROLLEY_HYBRID_ASTAR_PLANNER_CORE_H
#define TROLLEY_HYBRID_ASTAR_PLANNER_CORE_H

/// @file planner_core.h
/// One-call facade over the OMPL setup (state space, validity checker, HybridAStar): a grid in,
/// a start and a goal of the reference point in, a typed result with the waypoints out. No ROS.

#include <memory>
#include <string>
#include <vector>

#include <ompl/base/SpaceInformation.h>

#include "trolley_common/assembly.h"
#include "trolley_common/grid.h"
#include "trolley_hybrid_astar/assembly_state_space.h"
#include "trolley_hybrid_astar/collision_checker.h"
#include "trolley_hybrid_astar/hybrid_astar.h"
#include "trolley_hybrid_astar/planner_params.h"

namespace trolley_hybrid_astar
{

/// Outcome of a planning request; values mirror trolley_msgs/TransportResult codes.
enum class PlanCode
{
  SUCCEEDED = 0,
  GOAL_IN_COLLISION = 1,
  GOAL_OUTSIDE_MAP = 2,
  START_IN_COLLISION = 3,
  NO_PATH = 4,
  TIMEOUT = 5,
  NO_MAP = 6,
  INVALID_INPUT = 8
};

const char* toString(PlanCode code);

/// The input of a request a failure code refers to.
enum class PlanInput
{
  NONE,
  START,
  GOAL
};

/// Verdict on one pose of a request (start or goal) before any search: SUCCEEDED when it can be
/// planned from / to, otherwise the code and a message naming the value and the bound or cell.
struct PoseCheck
{
  PlanCode code{ PlanCode::NO_MAP };
  std::string message;  ///< why not (empty when ok)
  Pose2 pose;           ///< the pose with its heading normalised to [-pi, pi) (normalizeYaw)
  bool ok() const { return code == PlanCode::SUCCEEDED; }
};

struct PlanResult
{
  PlanCode code{ PlanCode::NO_MAP };
  PlanInput input{ PlanInput::NONE };  ///< which input a failure refers to (INVALID_INPUT: start or goal)
  std::string message;                 ///< human-readable explanation (always set)
  std::vector<Pose2> path;             ///< waypoints every ~waypoint_spacing, last = goal (map frame)
  double length_m{ 0.0 };              ///< path length of the reference point [m]
  int expansions{ 0 };
  double plan_ms{ 0.0 };  ///< wall time of the whole request [ms]
};

/// Length of a polyline of poses [m].
double pathLength(const std::vector<Pose2>& path);

class PlannerCore
{
public:
  /// Throws std::invalid_argument on bad parameters.
  PlannerCore(const trolley::AssemblyParams& assembly, const PlannerParams& params);

  /// Replaces the map (throws std::invalid_argument on a malformed grid; the old map stays).
  void setMap(const trolley::Grid& grid);
  bool hasMap() const { return static_cast<bool>(checker_); }

  /// Plans from `start` to `goal` (reference point, map frame) within params.time_budget. Any
  /// finite heading is accepted (normalised to OMPL's [-pi, pi)); checkGoal() then checkStart()
  /// run first, so a non-finite or out-of-bounds value is INVALID_INPUT, never a collision.
  PlanResult plan(const Pose2& start, const Pose2& goal);

  /// Can `goal` be planned to on the current map? NO_MAP; INVALID_INPUT (a non-finite value, or a
  /// state outside the space's bounds: the message names the value and the bound);
  /// GOAL_OUTSIDE_MAP (the reference point is outside the grid); GOAL_IN_COLLISION (the footprint
  /// part and cell); else SUCCEEDED. Cheap (no search): for validating a goal before accepting it.
  PoseCheck checkGoal(const Pose2& goal) const;
  /// The same for a start: NO_MAP, INVALID_INPUT, START_IN_COLLISION (footprint or outside the grid).
  PoseCheck checkStart(const Pose2& start) const;

  /// Index of the first waypoint at or after `from` whose footprint (or the motion to the next
  /// waypoint) collides on the current map; -1 when the rest of the path is free.
  int firstBlocked(const std::vector<Pose2>& path, std::size_t from) const;

  const PlannerParams& params() const { return params_; }
  const trolley::AssemblyParams& assembly() const { return assembly_; }
  const AssemblyKinematics& kinematics() const { return kinematics_; }
  /// Valid after setMap().
  const std::shared_ptr<GridCollisionChecker>& checker() const { return checker_; }
  const ompl::base::SpaceInformationPtr& spaceInformation() const { return si_; }
  const std::shared_ptr<HybridAStar>& planner() const { return planner_; }

private:
  std::string describeCollision(const char* what, const Pose2& p) const;
  /// Shared part of checkGoal/checkStart: map, finite values, normalised heading, space bounds.
  PoseCheck checkPose(const char* what, const Pose2& p) const;
  /// AssemblyStateSpace::boundsViolation of the state built from `p` (empty: within the bounds).
  std::string boundsViolation(const Pose2& p) const;

  trolley::AssemblyParams assembly_;
  PlannerParams params_;
  AssemblyKinematics kinematics_;
  AssemblyFootprint footprint_;
  std::shared_ptr<GridCollisionChecker> checker_;
  ompl::base::SpaceInformationPtr si_;
  std::shared_ptr<HybridAStar> planner_;
};

}  // namespace trolley_hybrid_astar

#endif  // TROLLEY_HYBRID_ASTAR_PLANNER_CORE_H
