#ifndef TROLLEY_HYBRID_ASTAR_PLANNER_PARAMS_H
#define TROLLEY_HYBRID_ASTAR_PLANNER_PARAMS_H

/// @file planner_params.h
/// Parameters of the assembly Hybrid A* (config/planner.yaml), no ROS.

#include <cmath>
#include <string>

namespace trolley_hybrid_astar
{

/// All tunables of the planner with their defaults. Angles in radians internally; the YAML
/// gives degrees where noted and the nodelet converts once at the boundary.
struct PlannerParams
{
  double xy_resolution{ 0.25 };           ///< search cell edge (DESIGN.md: 0.25 m) [m]
  int heading_bins{ 24 };                 ///< heading bins over 2 pi (DESIGN.md: 15 deg) [-]
  double max_steer{ 0.6981 };             ///< |phiL|, |phiF| limit of the virtual vehicle (40 deg) [rad]
  int steer_samples{ 3 };                 ///< steer values per robot, uniform in [-max, max] (odd) [-]
  bool allow_reverse{ false };            ///< reverse primitives + Reeds-Shepp instead of Dubins
  double steer_penalty{ 0.05 };           ///< cost factor per unit normalised steer [-]
  double steer_change_penalty{ 0.10 };    ///< cost factor per unit normalised steer change [-]
  double crab_penalty{ 5.0 };             ///< extra cost factor for crab motion (|beta| normalised) [-]
  double reverse_penalty{ 2.0 };          ///< cost multiplier for reverse motion [-]
  double heuristic_weight{ 1.5 };         ///< weight of the heuristic (1 = plain A*) [-]
  double analytic_max_length{ 12.0 };     ///< length cap of the Dubins/Reeds-Shepp shot [m]
  double collision_step{ 0.05 };          ///< max motion of any footprint point between checks [m]
  double waypoint_spacing{ 0.25 };        ///< output waypoint spacing [m]
  bool smooth{ true };                    ///< shortcut the path with curvature-feasible curves
  double smoothing_radius_factor{ 1.5 };  ///< preferred turning radius of shortcuts / minimum [-]
  double smoothing_max_length{ 15.0 };    ///< longest shortcut tried [m]
  double curvature_blend{ 0.0 };          ///< window of the curvature blending (curvature_blend.h) [m];
                                          ///< narrower ones (3/4, 1/2, 1/4) are tried when it collides; 0: off
  int max_expansions{ 400000 };           ///< hard cap on node expansions [-]
  double time_budget{ 2.0 };              ///< planning time budget [s]
  int occupied_threshold{ 65 };           ///< occupancy value counted as obstacle [0..100]
  bool unknown_is_occupied{ true };       ///< treat -1 cells as obstacles

  /// Throws trolley::ParamError (std::invalid_argument) naming the first bad parameter by its YAML
  /// key: "parameter 'heading_bins': must be in [4, 360], got 2 (an integer)" (the checks are the
  /// table's, param_table.h: plannerParamsTable()).
  void validate() const;
};

/// Parameters of the transport action server (config/planner.yaml, "action server" section).
struct ServerParams
{
  double position_tolerance{ 0.3 };  ///< default goal tolerance of the reference point [m]
  double stop_speed{ 0.02 };         ///< both |v| below this = stopped, needed for SUCCEEDED [m/s]
  double state_timeout{ 0.5 };       ///< /trolley/state older than this is stale [s]
  double link_patience{ 30.0 };   ///< state stale or invalid this long -> abort NO_STATE (state_outage.h); 0: never [s]
  double monitor_rate{ 5.0 };     ///< progress feedback, goal and blocked-path checks [Hz]
  std::string frame_id{ "map" };  ///< planning frame of goals, /map and /trolley/global_path

  /// Throws trolley::ParamError naming the first bad parameter (serverParamsTable()).
  void validate() const;
};

}  // namespace trolley_hybrid_astar

#endif  // TROLLEY_HYBRID_ASTAR_PLANNER_PARAMS_H
