/// @file nmpc_param_table.cpp
/// The parameter tables of the NMPC (config/nmpc.yaml; the live-tunable subset is cfg/Nmpc.cfg).
/// No ROS. The struct member initialisers are the defaults; the drift gtest (test_param_drift)
/// fails when cfg/Nmpc.cfg's defaults or config/nmpc.yaml's keys disagree with these tables.

#include <cmath>

#include "trolley_nmpc/nmpc_param_table.h"

namespace trolley_nmpc
{

using trolley::Bounds;

const trolley::ParamTable<NmpcParams>& nmpcParamTable()
{
  using P = NmpcParams;
  const Bounds pos = Bounds::positive(), nonneg = Bounds::nonNegative();
  static const auto t =
      trolley::ParamTable<P>()
          .add("horizon", &P::horizon, "-", "T, number of prediction steps", Bounds::between(2, 200))
          .add("dt", &P::dt, "s", "prediction step; must be >= 1 / rate", pos)
          // admissible controls U
          .add("v_max_leader", &P::v_max_leader, "m/s", "|v^L| bound", pos)
          .add("v_max_follower", &P::v_max_follower, "m/s", "|v^F| bound", pos)
          .add("max_reverse_speed", &P::max_reverse_speed, "m/s", "both robots' v >= -max_reverse_speed", nonneg)
          .add("w_max_leader", &P::w_max_leader, "rad/s", "|omega^L| bound", pos)
          .add("w_max_follower", &P::w_max_follower, "rad/s", "|omega^F| bound", pos)
          .add("a_max_leader", &P::a_max_leader, "m/s^2", "leader acceleration bound", pos)
          .add("a_max_follower", &P::a_max_follower, "m/s^2", "follower acceleration bound", pos)
          .add("alpha_max_leader", &P::alpha_max_leader, "rad/s^2", "leader angular acceleration bound", pos)
          .add("alpha_max_follower", &P::alpha_max_follower, "rad/s^2", "follower angular acceleration bound", pos)
          // cost weights
          .add("p_leader", &P::p_leader, "1/m^2", "terminal weight P^L", pos)
          .add("p_follower", &P::p_follower, "1/m^2", "terminal weight P^F", pos)
          .add("q_leader", &P::q_leader, "1/m^2", "per-stage tracking weight, leader", nonneg)
          .add("q_follower", &P::q_follower, "1/m^2", "per-stage tracking weight, follower", nonneg)
          .add("lambda_r", &P::lambda_r, "1/m^4", "weight on (r^2 - l^2)^2", pos)
          .add("lambda_phi", &P::lambda_phi, "1/rad^2", "weight on (phi^F)^2", pos)
          .add("r_v", &P::r_v, "s^2/m^2", "R entry of both robots' v", pos)
          .add("r_w", &P::r_w, "s^2/rad^2", "R entry of both robots' omega", pos)
          .add("w_eps", &P::w_eps, "1/m^2", "weight on the distance slack", pos)
          .add("w_workspace", &P::w_workspace, "1/m^2", "weight on the workspace slack", pos)
          .add("w_bearing", &P::w_bearing, "1/rad^2",
               "weight on both bearings' excess beyond bearing_soft_limit, squared (0: off)", nonneg)
          .add("bearing_soft_limit", &P::bearing_soft_limit, "rad", "bearing where the bearing penalty starts",
               Bounds{ 0.0, M_PI_2, true, true })
          .add("w_bearing_hard", &P::w_bearing_hard, "1/rad^2",
               "weight on both bearings' excess beyond bearing_hard_limit, squared (0: off)", nonneg)
          .add("bearing_hard_limit", &P::bearing_hard_limit, "rad", "bearing where the stiff bearing wall starts",
               Bounds{ 0.0, M_PI_2, true, true })
          .add("w_turn", &P::w_turn, "s^2/rad^2",
               "weight on turning faster than turn_rate_static + turn_per_speed v, squared (0: off)", nonneg)
          .add("turn_rate_static", &P::turn_rate_static, "rad/s", "turn rate free of the turning cost at rest", nonneg)
          .add("turn_per_speed", &P::turn_per_speed, "rad/m", "additional free turn rate per unit speed", nonneg)
          // reference generation
          .add("reference_accel", &P::reference_accel, "m/s^2", "reference speed profile acceleration", pos)
          .add("speed_margin", &P::speed_margin, "-", "reference speed / kinematic limit",
               Bounds{ 0.0, 1.0, true, false })
          .add("max_bearing_rate", &P::max_bearing_rate, "rad/s",
               "bearing rate the reference speed keeps through curvature changes (0: off)", nonneg)
          .add("curvature_window", &P::curvature_window, "m",
               "half-window of kappa and dkappa/ds for the reference speed", pos)
          .add("bearing_guard", &P::bearing_guard, "rad", "bearing beyond which a command's omega is reduced (0: off)",
               Bounds{ 0.0, M_PI_2, false, true })
          .add("latency_compensation", &P::latency_compensation, "s",
               "each solve starts from the state predicted this far ahead under the executing command (0: off)",
               Bounds{ 0.0, 0.5, false, false })
          .add("goal_tolerance", &P::goal_tolerance, "m", "at-goal radius of the reference point", pos)
          .add("projection_window", &P::projection_window, "m", "the path is searched this far ahead of the progress",
               pos)
          // workspace constraints
          .add("workspace_enabled", &P::workspace_enabled, "corridor constraints from /map")
          .add("corridor_search", &P::corridor_search, "m", "how far the map is searched each side of the path", pos)
          .add("clearance_margin", &P::clearance_margin, "m", "extra corridor clearance", nonneg)
          // people (issue 19)
          .add("people_avoidance", &P::people_avoidance, "people from /trolley/obstacles as soft distance constraints")
          .add("social_distance", &P::social_distance, "m", "gap kept between every body and every person", nonneg)
          .add("max_people", &P::max_people, "-", "person slots per stage (the nearest people)", Bounds::between(0, 50))
          .add("w_person", &P::w_person, "1/m^2", "weight on the people constraints' slack squared", pos)
          .add("person_k_sigma", &P::person_k_sigma, "-", "reach growth in standard deviations of the prediction",
               nonneg)
          .add("person_max_inflation", &P::person_max_inflation, "m", "cap of the reach growth", nonneg)
          .add("person_position_sigma", &P::person_position_sigma, "m", "position sigma of a track without covariance",
               nonneg)
          .add("person_velocity_sigma", &P::person_velocity_sigma, "m/s",
               "velocity sigma of a track without covariance", nonneg)
          .add("person_process_noise", &P::person_process_noise, "m^2/s^3",
               "white-acceleration noise of the constant-velocity prediction", nonneg)
          .add("person_range", &P::person_range, "m", "people farther than this from the assembly are ignored", pos)
          .add("stack_discs", &P::stack_discs, "-", "discs of the stack chain between the robot discs",
               Bounds::between(0, 20))
          .add("person_min_gap", &P::person_min_gap, "m",
               "floor of a person's reach beyond its radius when capped to the corridor's room", nonneg)
          .add("w_workspace_linear", &P::w_workspace_linear, "1/m",
               "exact penalty on the workspace slack while people are in the problem", nonneg)
          // failure handling
          .add("max_consecutive_failures", &P::max_consecutive_failures, "-", "failed solves before a coordinated stop",
               Bounds::atLeast(1))
          .add("max_stretch", &P::max_stretch, "m", "|r - l| beyond this: state inconsistent, coordinated stop", pos)
          // Ipopt
          .add("tol", &P::tol, "-", "Ipopt tol", pos)
          .add("acceptable_tol", &P::acceptable_tol, "-", "Ipopt acceptable_tol", pos)
          .add("acceptable_iter", &P::acceptable_iter, "-", "Ipopt acceptable_iter (0: off)", Bounds::atLeast(0))
          .add("acceptable_constr_viol_tol", &P::acceptable_constr_viol_tol, "m, rad, m/s, rad/s",
               "constraint violation of an acceptable iterate", pos)
          .add("max_iter", &P::max_iter, "-", "Ipopt max_iter", Bounds::atLeast(1))
          .add("real_time_iterations", &P::real_time_iterations, "-",
               "0: solve to tol; k > 0: warm-started solves stop after k iterations", Bounds::atLeast(0))
          .add("real_time_max_violation", &P::real_time_max_violation, "m, rad, m/s, rad/s",
               "largest violation of an applied real-time iterate", pos)
          .add("real_time_recovery", &P::real_time_recovery,
               "iterate on an infeasible real-time iterate in the same cycle")
          .add("max_cpu_time", &P::max_cpu_time, "s", "wall-clock budget of a warm-started solve", pos)
          .add("cold_start_time", &P::cold_start_time, "s", "budget of a cold-started solve", pos)
          .add("mu_strategy", &P::mu_strategy, "Ipopt mu_strategy", trolley::oneOf({ "monotone", "adaptive" }))
          .add("warm_start", &P::warm_start, "warm start from the shifted previous solution")
          .add("warm_start_mu_init", &P::warm_start_mu_init, "-", "Ipopt mu_init of warm-started solves", pos);
  return t;
}

const trolley::ParamTable<DriveLimits>& driveLimitsTable()
{
  using D = DriveLimits;
  // Read from a base driver's namespace (config/base_driver.yaml); inf (unset) = not known.
  static const auto t = trolley::ParamTable<D>()
                            .add("linear/max_acceleration", &D::max_acceleration, "m/s^2",
                                 "the driver's linear acceleration limit", Bounds::positive())
                            .add("linear/max_deceleration", &D::max_deceleration, "m/s^2",
                                 "the driver's linear deceleration limit", Bounds::positive())
                            .add("angular/max_acceleration", &D::max_angular_acceleration, "rad/s^2",
                                 "the driver's angular acceleration limit", Bounds::positive())
                            .add("angular/max_deceleration", &D::max_angular_deceleration, "rad/s^2",
                                 "the driver's angular deceleration limit", Bounds::positive());
  return t;
}

const trolley::ParamTable<NodeSettings>& nodeSettingsTable()
{
  using S = NodeSettings;
  static const auto t =
      trolley::ParamTable<S>()
          .add("rate", &S::rate, "Hz", "control rate: one solve and one command per period", Bounds::positive())
          .add("frame_id", &S::frame_id, "frame of /trolley/state, /trolley/global_path and the plans",
               trolley::nonEmpty())
          .add("leader_driver", &S::leader_driver, "namespace of the leader base driver's parameters ('': none)")
          .add("follower_driver", &S::follower_driver, "namespace of the follower base driver's parameters ('': none)")
          .add("people_timeout", &S::people_timeout, "s", "/trolley/obstacles older than this is ignored",
               Bounds::positive())
          .add("unknown_moving_speed", &S::unknown_moving_speed, "m/s",
               "CLASS_UNKNOWN tracks faster than this are people", Bounds::nonNegative())
          .add("cmd_repeat_rate", &S::cmd_repeat_rate, "Hz",
               "the last cycle's cmd_vel re-published at this rate between cycles (0: off)", Bounds::nonNegative())
          .include("", &S::supervision, supervisorSettingsTable());
  return t;
}

const trolley::ParamTable<SupervisorSettings>& supervisorSettingsTable()
{
  using S = SupervisorSettings;
  static const auto t = trolley::ParamTable<S>()
                            .add("state_timeout", &S::state_timeout, "s",
                                 "/trolley/state older than this -> coordinated stop", Bounds::positive())
                            .add("behavior_timeout", &S::behavior_timeout, "s",
                                 "/trolley/behavior older than this -> coordinated stop", Bounds::positive())
                            .add("require_behavior", &S::require_behavior,
                                 "hold until the first /trolley/behavior arrives")
                            .add("stale_on_both_clocks", &S::stale_on_both_clocks,
                                 "stale only when also older than the timeout on the wall clock");
  return t;
}

const trolley::ParamTable<TrackingPathSettings>& trackingPathTable()
{
  using S = TrackingPathSettings;
  static const auto t = trolley::ParamTable<S>()
                            .add("frame_id", &S::frame_id, "frame of the published path", trolley::nonEmpty())
                            .add("start_x", &S::start_x, "m", "start of the path, x")
                            .add("start_y", &S::start_y, "m", "start of the path, y")
                            .add("start_heading_deg", &S::start_heading_deg, "deg", "start heading")
                            .add("curvature", &S::curvature, "1/m", "curvature of the first arc (the second: opposite)")
                            .add("sweep_deg", &S::sweep_deg, "deg", "sweep of each arc")
                            .add("waypoints", &S::waypoints, "-", "number of waypoints");
  return t;
}

void NodeSettings::validate() const
{
  nodeSettingsTable().check(*this, "nmpc parameter ");
  if (cmd_repeat_rate > 0.0 && cmd_repeat_rate <= rate)
    throw trolley::ParamError("nmpc parameter 'cmd_repeat_rate'", "must be 0 (off) or above 'rate' (" +
                                                                      trolley::formatNumber(rate) + " Hz), got " +
                                                                      trolley::formatNumber(cmd_repeat_rate));
}

}  // namespace trolley_nmpc
