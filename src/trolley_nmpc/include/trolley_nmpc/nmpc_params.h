#ifndef TROLLEY_NMPC_NMPC_PARAMS_H
#define TROLLEY_NMPC_NMPC_PARAMS_H

/// @file nmpc_params.h
/// Parameters of the collaborative NMPC (one struct, defaults as member initialisers, one validate()).
/// Limits are physical units; they are converted to per-step bounds once, in NmpcProblem.

#include <limits>
#include <string>

namespace trolley_nmpc
{

/// Acceleration limits one robot's base driver applies to its cmd_vel (config/base_driver.yaml
/// `linear/max_acceleration`, `linear/max_deceleration`, `angular/...`; the nodelet reads them from
/// the driver's namespace). A command the NMPC plans within a_max / alpha_max must never be clipped
/// by the driver, or that robot would lag the other; validate() therefore requires a_max <= both
/// linear limits and alpha_max <= both angular limits of that robot's driver. Infinity: not known
/// (no driver, e.g. direct actuation), only the NMPC's own bounds apply.
struct DriveLimits
{
  double max_acceleration{ std::numeric_limits<double>::infinity() };          ///< [m/s^2]
  double max_deceleration{ std::numeric_limits<double>::infinity() };          ///< [m/s^2]
  double max_angular_acceleration{ std::numeric_limits<double>::infinity() };  ///< [rad/s^2]
  double max_angular_deceleration{ std::numeric_limits<double>::infinity() };  ///< [rad/s^2]
};

/// Every tunable of the NMPC. Defaults reproduce the paper's tracking experiment (DESIGN.md).
struct NmpcParams
{
  // Horizon (paper: T = 20, dt = 0.1 s).
  int horizon{ 20 };                    ///< T: number of control steps [-]
  double dt{ 0.1 };                     ///< sampling time of the prediction model [s]
  double control_period{ 1.0 / 30.0 };  ///< time between two solves / applied commands [s]

  // Admissible controls U.
  double v_max_leader{ 0.6 };    ///< |v^L| <= v_max^L [m/s]
  double v_max_follower{ 0.7 };  ///< |v^F| <= v_max^F [m/s]
  /// Lower bound of both robots' v is -max_reverse_speed [m/s]. 0 (default): forward only, as the
  /// planner's paths (reversing off); without it a solve from rest may pick a reversing,
  /// counter-rotating local minimum that swings the bearings toward the joint limits.
  double max_reverse_speed{ 0.0 };
  double w_max_leader{ 1.5 };        ///< |omega^L| <= omega_max^L [rad/s]
  double w_max_follower{ 1.5 };      ///< |omega^F| <= omega_max^F [rad/s]
  double a_max_leader{ 0.8 };        ///< linear acceleration bound of the leader [m/s^2]
  double a_max_follower{ 0.8 };      ///< linear acceleration bound of the follower [m/s^2]
  double alpha_max_leader{ 2.0 };    ///< angular acceleration bound of the leader [rad/s^2]
  double alpha_max_follower{ 2.0 };  ///< angular acceleration bound of the follower [rad/s^2]
  DriveLimits leader_driver;         ///< the leader's base driver (see DriveLimits)
  DriveLimits follower_driver;       ///< the follower's base driver

  // Cost weights.
  double p_leader{ 20.0 };      ///< terminal weight P^L_T (times identity) [1/m^2]
  double p_follower{ 20.0 };    ///< terminal weight P^F_T [1/m^2]
  double q_leader{ 20.0 };      ///< per-stage tracking weight of the leader reference [1/m^2]
  double q_follower{ 20.0 };    ///< per-stage tracking weight of the follower reference [1/m^2]
  double lambda_r{ 20.0 };      ///< lambda^r on (r^2 - l^2)^2 [1/m^4]
  double lambda_phi{ 1.0 };     ///< lambda^phi on (phi^F)^2 [1/rad^2]
  double r_v{ 0.05 };           ///< R entry of both robots' v [s^2/m^2]
  double r_w{ 0.3 };            ///< R entry of both robots' omega [s^2/rad^2]
  double w_eps{ 1.0e4 };        ///< w on the distance slack eps^2 [1/m^2]
  double w_workspace{ 1.0e4 };  ///< weight on the workspace slack squared [1/m^2]
  /// Bearing limit (not in the paper): both bearings' excess beyond bearing_soft_limit, squared, is
  /// weighted by w_bearing, so the plan keeps the passive joints inside their +-45 deg range even when
  /// the tracking terms pull (e.g. a solve from rest that would turn one robot in place) [1/rad^2]
  double w_bearing{ 1000.0 };
  double bearing_soft_limit{ 0.61 };  ///< phi_s: where the bearing penalty starts, < the joint limit [rad]
  /// Hard bearing wall (not in the paper, issue 19): the excess beyond bearing_hard_limit, squared, is
  /// weighted by w_bearing_hard, stiff enough that the people terms (w_person) never push a bearing
  /// to the joint limit: the plan slows or stops instead. 0 (default) disables it [1/rad^2]
  double w_bearing_hard{ 0.0 };
  double bearing_hard_limit{ 0.7 };  ///< phi_h: where the hard wall starts, in (phi_s, joint limit) [rad]
  /// Turning in place (not in the paper): w_turn e^2 per robot and step, e = max(0, |omega| -
  /// turn_rate_static - turn_per_speed v): turning faster than the robot's speed allows is what the
  /// stack cannot absorb. 0 (default) disables it [s^2/rad^2]
  double w_turn{ 0.0 };
  double turn_rate_static{ 0.2 };  ///< omega_0: turn rate allowed at rest [rad/s]
  double turn_per_speed{ 1.5 };    ///< c: additional turn rate per unit speed [rad/m]

  // Reference generation along the path.
  double reference_accel{ 0.6 };  ///< acceleration/deceleration of the reference speed profile [m/s^2]
  double speed_margin{ 0.97 };    ///< reference speed as a fraction of the kinematic speed limit [-]
  /// Reference speed limit from the path's curvature changes (not in the paper): with the stack axis
  /// tangent to the path the bearings are +-atan(kappa l / 2), so following a curvature change
  /// kappa' = d kappa / ds at speed v turns them at v (l/2) |kappa'| / (1 + (kappa l/2)^2); the
  /// reference speed keeps that rate below max_bearing_rate, i.e. it slows down into the S-bends
  /// and curve entries of the planner's paths (curvature steps) instead of swinging the robots.
  /// 0 (default, the paper) disables it; config/nmpc.yaml deploys 0.8 [rad/s]
  double max_bearing_rate{ 0.0 };
  double curvature_window{ 0.3 };  ///< half-window over which kappa and kappa' are taken [m]
  /// Bearing guard (not in the paper): a command (solved or the previous plan's, after a failure)
  /// that would turn a robot's bearing beyond this within one control period, further away from the
  /// axis than it is now, gets that robot's omega reduced to hold the bearing (then the usual
  /// acceleration clamp). A last line behind the bearing limit for failed solves. 0 disables [rad]
  double bearing_guard{ 0.0 };
  /// Not in the paper: actuation latency compensation. Each solve starts from the state predicted
  /// this far ahead under the command being executed (command transport, the chassis' velocity lag
  /// and the state estimate's age), since the command computed now only acts after it. Without it the
  /// plan assumes instant actuation and the passive joints overshoot in tight bends (the soak's
  /// soak_3_002 detached at 45 deg). 0: off, the right value for a perfect plant [s]
  double latency_compensation{ 0.0 };
  double goal_tolerance{ 0.05 };    ///< reference point within this of the goal: stop and report at goal [m]
  double projection_window{ 1.0 };  ///< how far ahead of the last progress the path is searched [m]

  // Workspace constraints X (corridor from the map around the path).
  bool workspace_enabled{ true };   ///< build the corridor when a map is available
  double corridor_search{ 2.0 };    ///< how far each side of the path the map is searched [m]
  double clearance_margin{ 0.05 };  ///< added to the footprint half-widths in the corridor [m]

  // People (issue 19; people.h): the tracker's people as predicted soft distance constraints on every
  // body (both robots and the stack as a chain of discs).
  bool people_avoidance{ false };       ///< false: people given to the controller are ignored
  double social_distance{ 0.8 };        ///< d_s: required gap between a body disc and a person's circle [m]
  int max_people{ 10 };                 ///< person slots per stage: the nearest ones are used [-]
  double w_person{ 1.0e3 };             ///< w_p on the people constraints' slack squared [1/m^2]
  double person_k_sigma{ 1.0 };         ///< the reach grows by k_sigma sqrt(lambda_max(P_k)) [-]
  double person_max_inflation{ 0.5 };   ///< cap of that growth [m]
  double person_position_sigma{ 0.1 };  ///< position sigma of a track with all-zero position covariance [m]
  double person_velocity_sigma{ 0.2 };  ///< velocity sigma of a track with all-zero velocity covariance [m/s]
  double person_process_noise{ 0.05 };  ///< q: white-acceleration noise of the prediction, P += q t^3 / 3 I [m^2/s^3]
  double person_range{ 8.0 };           ///< people farther than this from the assembly's midpoint are ignored [m]
  int stack_discs{ 3 };                 ///< discs of the stack chain between the robots' discs [-]
  /// With people in the problem and a corridor: a person's reach is capped to the lateral room the corridor
  /// leaves beside it, but never below radius + person_min_gap (people.h, capPeopleToCorridor) [m]
  double person_min_gap{ 0.6 };
  /// With people in the problem: exact (L1) penalty w_l s_k on the workspace slack besides w_workspace s_k^2,
  /// so that no people term (whose pull per stage stays below it) trades wall clearance for person clearance;
  /// the sides without an obstacle within corridor_search then bound the assembly at that range [1/m]
  double w_workspace_linear{ 1.0e5 };

  // Safety / failure handling.
  int max_consecutive_failures{ 5 };  ///< after this many failed solves in a row: coordinated stop [-]
  double max_stretch{ 0.5 };          ///< |r - l| beyond this: state inconsistent, coordinated stop [m]

  // Ipopt.
  double tol{ 1.0e-4 };  ///< Ipopt tol [-]
  /// Ipopt acceptable_tol: a solve also ends successfully ("Solved_To_Acceptable_Level") after
  /// `acceptable_iter` consecutive iterates whose scaled NLP error is below this [-]
  double acceptable_tol{ 1.0e-2 };
  /// Ipopt acceptable_iter: 1 = the first acceptable iterate ends the solve (a warm-started solve then
  /// typically needs one interior-point iteration); 0 disables the acceptable test [-]
  int acceptable_iter{ 1 };
  /// Ipopt acceptable_constr_viol_tol: an acceptable iterate satisfies every constraint (dynamics,
  /// distance, rate, workspace) to this absolute tolerance [m, rad, m/s, rad/s]
  double acceptable_constr_viol_tol{ 1.0e-4 };
  int max_iter{ 50 };  ///< Ipopt max_iter [-]
  /// 0: solve every cycle to tol. k > 0: real-time iterations (as in RTI schemes): a warm-started
  /// solve stops after k interior-point iterations and its iterate is applied when it violates no
  /// bound or constraint by more than real_time_max_violation; the next cycle continues from it.
  /// Cold starts always run to tol [-]
  int real_time_iterations{ 0 };
  double real_time_max_violation{ 1.0e-3 };  ///< [m, rad, m/s, rad/s]
  /// Real-time iterations only: when the truncated iterate violates a constraint by more than
  /// real_time_max_violation, the same cycle goes on iterating from it (states rolled out from x_0,
  /// up to max_iter, within what is left of max_cpu_time) instead of applying the previous plan [-]
  bool real_time_recovery{ false };
  double max_cpu_time{ 0.025 };   ///< wall-clock budget of a warm-started solve [s]
  double cold_start_time{ 0.1 };  ///< budget of a cold-started solve (first one, after a stop) [s]
  /// Ipopt mu_strategy of every solve, "monotone" or "adaptive" (Ipopt 3.11 fixes it at the first solve
  /// of the IpoptApplication: ReOptimizeTNLP keeps the barrier update it was built with)
  std::string mu_strategy{ "monotone" };
  bool warm_start{ true };  ///< warm start from the shifted previous solution (primal + multipliers)
  /// Ipopt mu_init of warm-started solves (cold starts: 0.1); 3e-4 lets nearly every warm-started
  /// solve end after one iteration (see README, Benchmark) [-]
  double warm_start_mu_init{ 3.0e-4 };

  /// Throws std::invalid_argument naming the first bad parameter.
  void validate() const;
};

}  // namespace trolley_nmpc

#endif  // TROLLEY_NMPC_NMPC_PARAMS_H
