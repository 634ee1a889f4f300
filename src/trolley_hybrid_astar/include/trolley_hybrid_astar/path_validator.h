#ifndef TROLLEY_HYBRID_ASTAR_PATH_VALIDATOR_H
#define TROLLEY_HYBRID_ASTAR_PATH_VALIDATOR_H

/// @file path_validator.h
/// Independent validator of planned paths (shares no collision code with the planner): the
/// exact rectangles of both robots and the stack, built here from AssemblyParams, are tested
/// against every obstacle cell as a square (separating axes + polygon distance) along the path
/// densified by linear interpolation; the steers (phiL, phiF) needed between consecutive
/// waypoints are recovered from the model's equations and checked against the limit.

#include <string>
#include <vector>

#include "trolley_common/assembly.h"
#include "trolley_common/grid.h"
#include "trolley_hybrid_astar/assembly_state_space.h"

namespace trolley_hybrid_astar
{

struct ValidationOptions
{
  double min_clearance{ 0.05 };     ///< required distance of the physical footprint to obstacles [m]
  double max_steer{ 0.6981 };       ///< steer limit [rad]
  double steer_tolerance{ 0.035 };  ///< allowance for recovering steers from chords [rad]
  double sample_step{ 0.02 };       ///< max motion of any footprint point between tested poses [m]
  double clearance_cap{ 1.0 };      ///< clearances above this are reported as this [m]
  int occupied_threshold{ 65 };
  bool unknown_is_occupied{ true };
  bool allow_reverse{ false };
};

struct ValidationReport
{
  bool valid{ false };
  std::string reason;             ///< why not valid (first violation)
  double min_clearance_m{ 0.0 };  ///< smallest footprint-obstacle distance along the path [m]
  double max_steer_rad{ 0.0 };    ///< largest recovered |phi| [rad]
  std::size_t poses_checked{ 0 };
};

/// Validates `path` (map frame) on `grid` for the assembly. An empty path is invalid.
ValidationReport validatePath(const trolley::Grid& grid, const trolley::AssemblyParams& assembly,
                              const std::vector<Pose2>& path, const ValidationOptions& options);

/// Steers (phiL, phiF) [rad] that carry the assembly from a to b on one constant-steer arc.
/// Returns false when the motion needs |beta| >= 90 deg (or reversing with allow_reverse false).
bool recoverSteers(const Pose2& a, const Pose2& b, double l, bool allow_reverse, double& phi_leader,
                   double& phi_follower);

}  // namespace trolley_hybrid_astar

#endif  // TROLLEY_HYBRID_ASTAR_PATH_VALIDATOR_H
