/// @file selector_params.cpp
/// The parameter tables of the behavior selector (config/fsa.yaml; the live-tunable keys are
/// cfg/Fsa.cfg, all of SelectorParams) and SelectorParams::validate(). No ROS.

#include <cmath>
#include <string>

#include "trolley_common/validation.h"
#include "trolley_fsa/behavior_selector.h"

namespace trolley_fsa
{

using trolley::Bounds;

const trolley::ParamTable<SelectorParams>& selectorParamTable()
{
  using P = SelectorParams;
  const Bounds pos = Bounds::positive(), nonneg = Bounds::nonNegative();
  const Bounds below_pi{ 0.0, M_PI, false, true }, fraction{ 0.0, 1.0, true, false };
  static const auto t =
      trolley::ParamTable<P>()
          .add("rho_min", &P::rho_min, "m", "inner ROI radius, to the obstacle's edge", nonneg)
          .add("rho_max", &P::rho_max, "m", "outer ROI radius (> rho_min)", pos)
          .add("roi_delta_min", &P::roi_delta_min, "rad", "ROI spans [roi_delta_min, 2pi - roi_delta_min] (paper pi/3)",
               below_pi)
          .add("front_delta_min", &P::front_delta_min, "rad",
               "front O1 spans [front_delta_min, 2pi - front_delta_min] (paper 2pi/3; >= roi_delta_min)", below_pi)
          .add("hysteresis_rho", &P::hysteresis_rho, "m", "radial hysteresis of the ROI borders", nonneg)
          .add("hysteresis_delta", &P::hysteresis_delta, "rad", "angular hysteresis of the borders",
               Bounds::between(0.0, 0.5))
          .add("min_dwell", &P::min_dwell, "s", "minimum time in a mode before a transition that raises speed", nonneg)
          .add("clear_time", &P::clear_time, "s", "Waiting resumes after the region was clear this long", nonneg)
          .add("data_clear_time", &P::data_clear_time, "s",
               "after missing/stale/invalid data: fresh data showing the region clear this long (and clear_time since "
               "the last detection)",
               nonneg)
          .add("obstacle_timeout", &P::obstacle_timeout, "s", "older obstacle data = blocked", pos)
          .add("state_timeout", &P::state_timeout, "s", "older assembly state = blocked", pos)
          .add("limited_speed_scale", &P::limited_speed_scale, "-", "speed scale in Limited Navigation", fraction)
          .add("decel_ramp_time", &P::decel_ramp_time, "s", "Deceleration ramps the speed scale to 0 over this time",
               nonneg)
          .add("stop_speed", &P::stop_speed, "m/s", "|v| below this counts as stopped", pos)
          .add("stop_omega", &P::stop_omega, "rad/s", "|omega| below this counts as stopped", pos)
          .add("ignore_static", &P::ignore_static, "ignore CLASS_STATIC obstacles")
          .add("static_stop_distance", &P::static_stop_distance, "m",
               "an ignored CLASS_STATIC obstacle closer than this to a swept body still stops the assembly",
               Bounds::between(0.0, 2.0))
          .add("protective_distance", &P::protective_distance, "m",
               "protective field: obstacle edge closer than this to a swept body -> stop", nonneg)
          .add("warning_distance", &P::warning_distance, "m",
               "warning field: closer than this -> Limited Navigation (> protective_distance + field_hysteresis)", pos)
          .add("field_hysteresis", &P::field_hysteresis, "m", "an obstacle in a field leaves it only this far beyond",
               nonneg)
          .add("warning_min_speed_scale", &P::warning_min_speed_scale, "-",
               "speed scale at the protective border, rising to 1 at the warning border", fraction)
          .add("sweep_horizon", &P::sweep_horizon, "s",
               "the fields grow along the motion of the next this many seconds", Bounds::between(0.0, 10.0))
          .add("plan_timeout", &P::plan_timeout, "s", "NMPC plans older than this are not used", pos)
          .add("plan_dt", &P::plan_dt, "s", "time between NMPC plan poses without per-pose stamps", pos)
          .add("sweep_resolution", &P::sweep_resolution, "m", "largest gap between sweep samples at a body's edge",
               Bounds::between(0.005, 0.5))
          .add("ignore_behind_tail", &P::ignore_behind_tail,
               "fields ignore obstacles behind the follower's rear that the motion does not approach")
          .add("pass_people", &P::pass_people,
               "pass a passable person in front instead of waiting (false: the paper's yield)")
          .add("social_distance", &P::social_distance, "m",
               "person's edge to the assembly's edge while passing (> protective_distance + field_hysteresis)", pos)
          .add("passing_speed_scale", &P::passing_speed_scale, "-", "speed scale while passing", fraction)
          .add("pass_wall_margin", &P::pass_wall_margin, "m",
               "room kept to the map's obstacles beside the passing assembly", nonneg)
          .add("pass_check_length", &P::pass_check_length, "m",
               "the room must exist this far before and after the person along the path", Bounds::between(0.0, 10.0))
          .add("pass_time_horizon", &P::pass_time_horizon, "s",
               "the person's lateral motion is predicted over this time", Bounds::between(0.0, 20.0))
          .add("pass_min_time", &P::pass_min_time, "s",
               "a person met sooner than this while the path is not yet aside is not passed", nonneg)
          .add("pass_lateral_speed", &P::pass_lateral_speed, "m/s", "assumed speed of moving the assembly aside", pos)
          .add("pass_hysteresis", &P::pass_hysteresis, "m",
               "starting to pass needs this much more room and shift margin", nonneg)
          .add("path_front", &P::path_front,
               "an obstacle in O1 off the route's corridor counts as a side obstacle (false: O1 as the paper)")
          .add("front_corridor", &P::front_corridor, "m",
               "in front: edge within this of the assembly moved along the route", Bounds::between(0.0, 10.0))
          .add("front_time_horizon", &P::front_time_horizon, "s",
               "obstacles are predicted at constant velocity over this time", Bounds::between(0.0, 20.0))
          .add("route_max_offset", &P::route_max_offset, "m",
               "the stack's midpoint farther than this from the route: O1 as the paper", pos)
          .add("gap_margin", &P::gap_margin, "s",
               "a person crossing the corridor who has left it this long before the assembly gets there is not in "
               "front (0: off)",
               Bounds::between(0.0, 10.0))
          .add("gap_min_speed", &P::gap_min_speed, "m/s",
               "the assembly's speed for that arrival time when slower or standing", Bounds::between(0.05, 2.0))
          .add("inch_after", &P::inch_after, "s",
               "held in Waiting this long by people or unknown obstacles in front alone, all far enough: inch toward "
               "them (0: off)",
               Bounds::between(0.0, 600.0))
          .add("inch_distance", &P::inch_distance, "m",
               "inch only while the nearest front edge is at least this far (plus hysteresis_rho to start)",
               Bounds::between(0.5, 10.0))
          .add("inch_speed_scale", &P::inch_speed_scale, "-", "speed scale while inching", Bounds::between(0.01, 1.0))
          .add("inch_time_horizon", &P::inch_time_horizon, "s",
               "the nearest front obstacle must stay beyond inch_distance at its speed toward the assembly over this "
               "time",
               Bounds::between(0.0, 10.0));
  return t;
}

const trolley::ParamTable<NodeSettings>& nodeSettingsTable()
{
  using S = NodeSettings;
  static const auto t = trolley::ParamTable<S>()
                            .add("rate", &S::rate, "Hz", "/trolley/behavior publishing rate, ROS time",
                                 Bounds::positive())
                            .add("marker_frame", &S::marker_frame, "frame of /trolley/fsa/roi_markers");
  return t;
}

void SelectorParams::validate() const
{
  selectorParamTable().check(*this, "fsa parameter ");
  if (!(rho_max > rho_min))
    throw trolley::ParamError("fsa parameter 'rho_max'", "must exceed rho_min, got " + trolley::formatNumber(rho_max));
  if (!(front_delta_min >= roi_delta_min))
    throw trolley::ParamError("fsa parameter 'front_delta_min'",
                              "must be in [roi_delta_min, pi), got " + trolley::formatNumber(front_delta_min));
  if (!(warning_distance > protective_distance))
    throw trolley::ParamError("fsa parameter 'warning_distance'",
                              "must exceed protective_distance (" + trolley::formatNumber(protective_distance) +
                                  "), got " + trolley::formatNumber(warning_distance));
  if (!(protective_distance + field_hysteresis < warning_distance))
    throw trolley::ParamError("fsa parameter 'field_hysteresis'",
                              "must keep protective_distance + field_hysteresis below warning_distance, got " +
                                  trolley::formatNumber(field_hysteresis));
  if (!(social_distance > protective_distance + field_hysteresis))
    throw trolley::ParamError("fsa parameter 'social_distance'",
                              "must exceed protective_distance + field_hysteresis (a passed person would stop the "
                              "assembly), got " +
                                  trolley::formatNumber(social_distance));
}

}  // namespace trolley_fsa
