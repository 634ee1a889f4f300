#ifndef TROLLEY_FSA_BEHAVIOR_SELECTOR_H
#define TROLLEY_FSA_BEHAVIOR_SELECTOR_H

/// @file behavior_selector.h
/// The paper's behavior selector (Sec. "Behavior Selector", Fig. "FSA"): a finite-state automaton
/// with four modes that yields to pedestrians instead of swerving around them. Plain C++.
///
/// Region of interest (paper): O = {(rho, delta) : rho in [rho_min, rho_max], delta in [pi/3, 5pi/3]},
/// polar coordinates of an obstacle about the LEADER's rotation centre, delta measured from the
/// direction pointing from the leader back along the stack (toward the follower), so delta = pi is
/// straight ahead of the assembly. Front O1 = delta in [2pi/3, 4pi/3]; sides O2 = O \ O1.
/// Reversing (issue 19's cusp manoeuvres; not in the paper, whose assembly never reverses): the ROI
/// is mirrored onto the FOLLOWER, delta measured from the follower toward the leader, so O1 lies
/// behind the follower's rear, where the assembly goes (reversing(): the NMPC's plan says so, else
/// the velocities; it is sticky while the robots stand, e.g. at the cusp).
///
/// Additions to the paper (all configurable): per-obstacle hysteresis on every ROI border, a
/// minimum dwell time before any transition that raises the speed, a clear time before Waiting
/// resumes, a fail-safe that treats missing/stale obstacle or state data as "blocked in front",
/// and the goal: once the planner reports the goal SUCCEEDED the automaton ends in Waiting.
///
/// Protective fields (not in the paper, ISO 3691-4 style; protective_fields.h): the ROI looks ahead
/// of the leader only, while the follower and the stack sweep sideways in every bend. So on top of the
/// ROI, every obstacle is also measured by its distance to the nearest body of the assembly (both
/// chassis and the stack) over the area they sweep in the next `sweep_horizon` seconds; inside the
/// protective field the automaton stops (Deceleration, then Waiting) as for an obstacle in front,
/// inside the warning field it drives in Limited Navigation with a speed scale that falls with the
/// distance. Both sources are evaluated every step and the more restrictive one wins.
///
/// Passing (issue 19, not in the paper; passing.h): a PERSON in the front O1 who can be passed at the
/// social distance, judged from the map (free room beside the path at the person), the assembly's
/// width, the person's velocity and the time left to move aside, is passed in the mode Passing
/// (speed limited, no hold; the NMPC keeps the social distance) instead of being waited for. Anything
/// else in O1, a protective field, a person head-on with too little time, no map or stale data
/// still decelerate and stop as before; pass_people false is exactly the paper's automaton.
///
/// The front against the route (not in the paper; path_front.h): with the planner's route known, an
/// obstacle in O1 is "in front" only when it, or its prediction over front_time_horizon, comes within
/// front_corridor of the assembly moved along the route ahead; the others in O1 are side obstacles
/// (Limited Navigation). path_front false, no route, or the assembly off its route: O1 as the paper.

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "trolley_common/grid.h"
#include "trolley_common/param_table.h"
#include "trolley_fsa/passing.h"
#include "trolley_fsa/path_front.h"
#include "trolley_fsa/protective_fields.h"

namespace trolley_fsa
{

/// The modes; values equal trolley_msgs/Behavior's constants.
enum class Mode : std::uint8_t
{
  kNavigation = 0,
  kLimitedNavigation = 1,
  kDeceleration = 2,
  kWaiting = 3,
  kPassing = 4  ///< a person ahead is passed at the social distance, speed limited (issue 19)
};

/// Printable mode name ("Navigation", ...).
const char* modeName(Mode m);

/// Where an obstacle is with respect to the ROI (the paper's three obstacle types gamma).
enum class Zone : std::uint8_t
{
  kOutside = 0,  ///< gamma not in O
  kSide = 1,     ///< gamma in O2 = O \ O1
  kFront = 2     ///< gamma in O1
};

/// Parameters. Angles [rad], distances [m], times [s]. Defaults follow the paper where it gives
/// numbers (the angles) and are engineering choices otherwise.
struct SelectorParams
{
  double rho_min{ 0.5 };                         ///< inner ROI radius, measured to the obstacle's edge [m]
  double rho_max{ 4.0 };                         ///< outer ROI radius [m]
  double roi_delta_min{ 1.0471975511965976 };    ///< O spans [roi_delta_min, 2pi - roi_delta_min] (pi/3) [rad]
  double front_delta_min{ 2.0943951023931953 };  ///< O1 spans [front_delta_min, 2pi - front_delta_min] (2pi/3) [rad]
  double hysteresis_rho{ 0.2 };                  ///< an obstacle inside O leaves it only beyond the border + this [m]
  double hysteresis_delta{ 0.0873 };             ///< same on the angular borders (5 deg) [rad]
  double min_dwell{ 1.0 };                       ///< minimum time in a mode before a transition that raises speed [s]
  double clear_time{ 2.0 };                      ///< Waiting resumes only after the area was clear this long [s]
  /// After the data were missing, stale or invalid (a blind LiDAR, a dropped link, an invalid state), Waiting
  /// resumes once fresh data have shown the area clear this long, and clear_time has passed since the
  /// last detection [s]
  double data_clear_time{ 0.5 };
  double obstacle_timeout{ 0.5 };      ///< obstacle data older than this = blocked (Deceleration) [s]
  double state_timeout{ 0.5 };         ///< assembly state older than this = blocked [s]
  double limited_speed_scale{ 0.5 };   ///< speed scale of Limited Navigation in (0, 1] [-]
  double decel_ramp_time{ 1.0 };       ///< Deceleration ramps speed_scale to 0 over this time (0 = at once) [s]
  double stop_speed{ 0.03 };           ///< |v| of both robots below this counts as stopped [m/s]
  double stop_omega{ 0.05 };           ///< |omega| of both robots below this counts as stopped [rad/s]
  bool ignore_static{ true };          ///< ROI and fields ignore CLASS_STATIC obstacles (the planner plans around them)
  double static_stop_distance{ 0.1 };  ///< ...but one closer than this to a swept body still stops the assembly [m]

  // Protective fields around the whole assembly (protective_fields.h).
  double protective_distance{ 0.4 };      ///< protective field: an obstacle's edge closer to a swept body -> stop [m]
  double warning_distance{ 1.0 };         ///< warning field: closer than this -> Limited, speed scaled [m]
  double field_hysteresis{ 0.1 };         ///< an obstacle in a field leaves it only this far beyond its border [m]
  double warning_min_speed_scale{ 0.3 };  ///< speed scale at the protective border, rising to 1 at warning [-]
  double sweep_horizon{ 1.0 };            ///< the fields grow along the motion of the next this many seconds [s]
  double plan_timeout{ 0.3 };             ///< NMPC plans older than this are not used (velocities instead) [s]
  double plan_dt{ 0.1 };                  ///< time between plan poses when they carry no stamps (NMPC dt) [s]
  double sweep_resolution{ 0.05 };        ///< largest gap between sweep samples at a body's edge [m]
  bool ignore_behind_tail{ true };        ///< fields ignore obstacles behind the follower the motion does not approach

  // Passing people where there is room (passing.h).
  bool pass_people{ false };          ///< pass a passable person in front (false: yield as the paper's automaton)
  double social_distance{ 0.8 };      ///< person's edge to the assembly's edge while passing [m]
  double passing_speed_scale{ 0.5 };  ///< speed scale while passing in (0, 1] [-]
  double pass_wall_margin{ 0.15 };    ///< room kept to the map's obstacles beside the passing assembly [m]
  double pass_check_length{ 1.5 };    ///< the room must exist this far before and after the person [m]
  double pass_time_horizon{ 3.0 };    ///< the person's lateral motion is predicted over this time [s]
  double pass_min_time{ 1.5 };        ///< met sooner than this with the path not yet aside: yield [s]
  double pass_lateral_speed{ 0.3 };   ///< assumed speed of moving the assembly aside [m/s]
  double pass_hysteresis{ 0.2 };      ///< starting to pass needs this much more room and shift margin [m]

  // The front against the planned route (path_front.h).
  bool path_front{ true };           ///< an obstacle in O1 off the route's corridor counts as a side obstacle
  double front_corridor{ 0.8 };      ///< "in front": edge within this of the assembly moved along the route [m]
  double front_time_horizon{ 2.0 };  ///< obstacles are predicted at constant velocity over this time [s]
  double route_max_offset{ 1.5 };    ///< the stack's midpoint farther than this from the route: O1 as the paper [m]
  /// Gap acceptance: a person crossing the corridor who will have left it this long before the assembly
  /// gets there (at its speed, at least gap_min_speed) is not in front; 0: off [s]
  double gap_margin{ 1.0 };
  double gap_min_speed{ 0.3 };  ///< the assembly's speed for that arrival time when slower (or standing) [m/s]

  // Inching toward people who hold the assembly (not in the paper; the freezing-robot deadlock).
  /// Held in Waiting this long by people or unknown obstacles in front (nothing else), all at least
  /// inch_distance away, also the nearest where its speed toward the assembly takes it in inch_time_horizon:
  /// Limited Navigation at inch_speed_scale toward them until one is nearer than inch_distance; 0: off (the
  /// default: README) [s]
  double inch_after{ 0.0 };
  double inch_distance{ 1.5 };      ///< nearest front edge (rho) to inch toward; + hysteresis_rho to start [m]
  double inch_speed_scale{ 0.25 };  ///< speed scale while inching, in (0, 1] [-]
  double inch_time_horizon{ 1.0 };  ///< the nearest front obstacle is predicted this far at its approach speed [s]

  /// The field distances as the geometry core takes them.
  FieldLimits fieldLimits() const
  {
    return { protective_distance, warning_distance, field_hysteresis, warning_min_speed_scale };
  }
  /// The passing limits as passing.h takes them.
  PassLimits passLimits() const
  {
    return { social_distance, pass_wall_margin,   pass_check_length, pass_time_horizon,
             pass_min_time,   pass_lateral_speed, pass_hysteresis };
  }

  /// Throws std::invalid_argument naming the first bad parameter: selectorParamTable().check()
  /// plus the cross-field rules.
  void validate() const;
};

/// The table of SelectorParams (config/fsa.yaml, cfg/Fsa.cfg), src/selector_params.cpp.
const trolley::ParamTable<SelectorParams>& selectorParamTable();

/// The nodelet's own settings (config/fsa.yaml).
struct NodeSettings
{
  double rate{ 10.0 };                ///< /trolley/behavior publishing rate, ROS time [Hz]
  std::string marker_frame{ "map" };  ///< frame of /trolley/fsa/roi_markers
};
const trolley::ParamTable<NodeSettings>& nodeSettingsTable();

/// One obstacle in the map frame (from trolley_msgs/Obstacle).
struct ObstacleInput
{
  int id{ -1 };                      ///< track id
  std::uint8_t classification{ 0 };  ///< trolley_msgs/Obstacle CLASS_* (0 unknown, 1 person, 2 static)
  double x{ 0.0 };                   ///< centre [m]
  double y{ 0.0 };                   ///< [m]
  double radius{ 0.0 };              ///< [m]
  double vx{ 0.0 }, vy{ 0.0 };       ///< velocity [m/s]
};

/// Everything the automaton looks at in one step.
struct SelectorInput
{
  double now{ 0.0 };              ///< decision time [s] (ROS time)
  bool have_obstacles{ false };   ///< an obstacle message has been received
  double obstacles_stamp{ 0.0 };  ///< receive/stamp time of the latest obstacle message [s]
  std::vector<ObstacleInput> obstacles;
  bool have_state{ false };                           ///< an assembly state has been received
  bool state_valid{ false };                          ///< its `valid` flag
  std::string state_status;                           ///< its `status` when not valid
  double state_stamp{ 0.0 };                          ///< [s]
  double xl{ 0.0 }, yl{ 0.0 };                        ///< leader rotation centre [m]
  double xf{ 0.0 }, yf{ 0.0 };                        ///< follower rotation centre [m]
  double theta_leader{ 0.0 }, theta_follower{ 0.0 };  ///< chassis headings [rad]
  double v_leader{ 0.0 }, omega_leader{ 0.0 };        ///< [m/s], [rad/s]
  double v_follower{ 0.0 }, omega_follower{ 0.0 };    ///< [m/s], [rad/s]
  bool at_goal{ false };                              ///< the latest transport goal SUCCEEDED

  /// The NMPC's predicted plans (/trolley/nmpc/leader_plan, follower_plan): pose k at
  /// plan_stamp + plan_times[k] (plan_times empty: k * plan_dt). Used when have_plan, both have the
  /// same length >= 2, every value is finite and the plan is at most plan_timeout old.
  bool have_plan{ false };
  double plan_stamp{ 0.0 };  ///< [s]
  std::vector<Pose2> leader_plan, follower_plan;
  std::vector<double> plan_times;  ///< [s] after plan_stamp, increasing (optional)

  /// The static map (/map) for the room beside the path when passing; null or empty: never pass.
  std::shared_ptr<const trolley::Grid> map;

  /// The planner's route (/trolley/global_path: the stack's midpoint, in the order it is driven, cusps
  /// included); null or fewer than 2 points: O1 as the paper. A new route is a new pointer.
  std::shared_ptr<const std::vector<PathPoint>> route;
};

/// The automaton's output (maps onto trolley_msgs/Behavior).
/// Why the selector fails safe (Deceleration) on its inputs, typed (Decision::input_problem).
enum class InputProblem : std::uint8_t
{
  kNone,            ///< inputs usable (or at the goal)
  kNoObstacles,     ///< no /trolley/obstacles yet
  kObstaclesStale,  ///< older than obstacle_timeout
  kNoState,         ///< no /trolley/state yet
  kStateInvalid,    ///< the estimator marks it invalid
  kStateStale,      ///< older than state_timeout
  kStateUnusable,   ///< non-finite or coincident positions, non-finite headings or velocities
};
const char* inputProblemName(InputProblem p);

struct Decision
{
  Mode mode{ Mode::kDeceleration };
  double speed_scale{ 0.0 };  ///< [0, 1]
  bool hold{ true };
  int obstacle_id{ -1 };  ///< obstacle that caused the mode, -1 if none
  std::string reason;
  InputProblem input_problem{ InputProblem::kNone };  ///< the fail-safe cause of this decision, if any
  int transition{ 0 };                                ///< number of the table row that fired in this step, 0 if none
  Field field{ Field::kNone };                        ///< the most severe field occupied in this step
  double body_distance{ -1.0 };                       ///< nearest obstacle edge to any swept body [m], -1 if none
  bool swept_plan{ false };  ///< the sweep came from the NMPC's plan (else from the velocities)
  int pass_side{ 0 };        ///< Passing: +1 the assembly goes left of the person, -1 right, else 0
  double pass_room{ 0.0 };   ///< Passing: spare room beside the person on that side [m]
};

/// Polar coordinates (rho, delta) of a point about the leader; delta in [0, 2pi) measured from the
/// direction leader -> follower. rho here is the centre distance [m].
void polar(double xl, double yl, double xf, double yf, double x, double y, double& rho, double& delta);

/// The finite-state automaton. Call update() periodically (10 Hz); it is deterministic in `now`.
class BehaviorSelector
{
public:
  explicit BehaviorSelector(const SelectorParams& params = SelectorParams(),
                            const BodyGeometry& geometry = BodyGeometry());

  /// Replaces the parameters (validated first; throws std::invalid_argument and keeps the old ones).
  void setParams(const SelectorParams& params);
  const SelectorParams& params() const { return params_; }

  /// Replaces the assembly's bodies (validated first; throws std::invalid_argument and keeps the old ones).
  void setGeometry(const BodyGeometry& geometry);
  const BodyGeometry& geometry() const { return geometry_; }

  /// The area the assembly sweeps in the next sweep_horizon seconds for this input: from the plan
  /// when it is usable and fresh (`from_plan` true), else from the velocities in the state.
  std::vector<AssemblySample> sweep(const SelectorInput& in, bool& from_plan) const;

  /// Back to the initial state (Navigation, no memory).
  void reset();

  /// One step of the automaton at time in.now.
  Decision update(const SelectorInput& in);

  Mode mode() const { return mode_; }

  /// Zone of an obstacle given its previous zone (hysteresis). rho is the edge distance [m].
  Zone classify(double rho, double delta, Zone previous) const;

  /// The direction of travel for this input: true when the assembly goes backward (follower first).
  /// From the NMPC's leader plan when usable and it moves (its displacement along the leader's
  /// heading), else from the mean of both robots' speeds beyond stop_speed, else the previous answer
  /// (standing: the way it went or is planned to go). Does not change the automaton's state.
  bool reversing(const SelectorInput& in) const;

  /// True when the last update() looked at the ROI mirrored onto the follower (reversing).
  bool lastReversing() const { return reversing_; }

  /// The path ahead of the leader for the pass assessment: the NMPC's leader plan when usable,
  /// else the ray ahead (follower -> leader), extended straight beyond rho_max.
  std::vector<PathPoint> pathAhead(const SelectorInput& in) const;

  /// The route ahead of the assembly for the front test: from the projection of the stack's midpoint
  /// on in.route, rho_max (+ hysteresis and the stack's half length) along it; empty when the route
  /// is missing, path_front is off or the midpoint is farther than route_max_offset from the route.
  /// Updates the progress memory (route_progress_).
  std::vector<PathPoint> routeAhead(const SelectorInput& in);

private:
  /// The pass assessment of obstacle `o` in O1 at edge distance rho (passing.h); not passable
  /// with an empty why_not when `o` is no person.
  PassAssessment assessObstacle(const SelectorInput& in, const ObstacleInput& o, double rho,
                                const std::vector<PathPoint>& path) const;

  /// What the ROI found in front in one step (before inching).
  struct FrontSeen
  {
    bool any{ false };         ///< something in O1
    double rho{ 0.0 };         ///< the nearest one's edge distance [m]
    double approach{ 0.0 };    ///< its speed toward the ROI origin [m/s]
    bool has_static{ false };  ///< a static object in O1
  };
  /// Inching (README): times the hold by the front and decides whether the assembly inches toward it in
  /// this step; `why_not` says why it does not (or when it will). Updates front_since_, front_last_, inching_.
  bool inch(const FrontSeen& front, bool blocked, bool protective, double now, std::string& why_not);

  /// Conditions evaluated in one step (the table's events).
  struct Events
  {
    bool at_goal{ false };
    bool front{ false };            ///< something in O1, or data missing/stale (fail-safe)
    bool side{ false };             ///< something in O2 and nothing in O1 nor in a protective field
    bool protective{ false };       ///< something in a protective field (whatever the ROI says)
    bool warning{ false };          ///< something in a warning field, nothing in O1 nor a protective field
    bool pass{ false };             ///< a passable person in O1, nothing else in O1 nor in a protective field
    bool inch{ false };             ///< held long enough by what is in O1 alone, all of it far enough: inch toward it
    bool clear{ false };            ///< nothing in O and nothing in any field
    bool stopped{ false };          ///< both robots' speeds near 0
    double clear_for{ 0.0 };        ///< time O has been clear [s]
    double front_clear_for{ 0.0 };  ///< time O1 and the protective fields have been clear [s]
  };

  SelectorParams params_;
  BodyGeometry geometry_;
  Mode mode_{ Mode::kNavigation };
  double mode_since_{ 0.0 };
  bool started_{ false };
  double last_front_{ 0.0 };     ///< last time something was in O1 or a protective field
  double last_any_{ 0.0 };       ///< last time something was in O
  double last_blocked_{ -1e9 };  ///< last time the data were missing, stale or invalid
  double decel_start_scale_{ 1.0 };
  double limited_scale_{ 1.0 };  ///< last speed scale of Limited Navigation (held while it dwells)
  std::map<int, Zone> zones_;    ///< previous zone per obstacle id (hysteresis memory)
  bool reversing_{ false };      ///< the ROI of the last step was mirrored onto the follower
  std::map<int, Field> fields_;  ///< previous field per obstacle id (hysteresis memory)
  std::map<int, int> passes_;    ///< side each person was passable on in the last step (hysteresis memory)
  double passing_scale_{ 1.0 };  ///< last speed scale of Passing
  double front_since_{ -1.0 };   ///< since when O1 has held the assembly (breaks < clear_time ignored); < 0: not [s]
  double front_last_{ -1e9 };    ///< last time something was in O1 (before inching) [s]
  bool inching_{ false };        ///< the last step inched toward what is in O1
  std::shared_ptr<const std::vector<PathPoint>> route_;  ///< the route of route_stations_ and route_progress_
  std::vector<double> route_stations_;                   ///< arc length at every route point [m]
  RouteProgress route_progress_;                         ///< where the stack's midpoint was on route_
};

}  // namespace trolley_fsa

#endif  // TROLLEY_FSA_BEHAVIOR_SELECTOR_H
