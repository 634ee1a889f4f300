#ifndef TROLLEY_NMPC_NMPC_PROBLEM_H
#define TROLLEY_NMPC_NMPC_PROBLEM_H

/// @file nmpc_problem.h
/// Data of one NMPC solve (paper eq. 5) and the layout of its multiple-shooting transcription.
///
/// Decision variables z (n = 12 T, or 13 T with workspace constraints):
///   x_1 .. x_T   (6 each: xL yL thL xF yF thF)  -- x_0 = x_init is substituted (eq. 5c)
///   u_0 .. u_{T-1} (4 each: vL wL vF wF)
///   a_1, b_1 .. a_T, b_T  (elastic split of the distance slack: a_k, b_k >= 0, eps_k = (a_k + b_k) / 2)
///   s_1 .. s_T      (workspace slack, s_k >= 0; only with workspace constraints)
/// Constraints g (m = 11 T - 4, or 17 T - 4):
///   dynamics  x_{k+1} - x_k - dt G(x_k) u_k = 0,               k = 0..T-1   (eq. 5b, 1)
///   distance  r_k + (a_k - b_k) / 2 = l,                         k = 1..T     (eq. 5d)
///             i.e. r_k - l = (b_k - a_k) / 2 with a_k, b_k >= 0, which is exactly |r_k - l| <= eps_k,
///             eps_k >= 0 for eps_k = (a_k + b_k) / 2 (a_k = eps_k - (r_k - l), b_k = eps_k + (r_k - l)):
///             one equality row and two bounds instead of two inequality rows and a bound (Ipopt adds a
///             slack and a multiplier per inequality row: 3 instead of 5 KKT rows per stage)
///   rate      -du <= u_k - u_{k-1} <= du,                          k = 1..T-1   (eq. 5f)
///             (k = 0: |u_0 - u_last| <= du_first with the last applied command u_last is a box on u_0,
///             so it is merged into u_0's variable bounds with the velocity bounds instead of 4 rows)
///   workspace a_j . p_j(x_k) - s_k <= b_j, 6 half-planes per stage (leader, follower, stack
///             midpoint; left and right side of the path corridor), k = 1..T  (eq. 5e)
/// Objective: sum_{k=0}^{T-1} |u_k|^2_R
///   + sum_{k=1}^{T} [ q^L |pL_k - pL_ref,k|^2 + q^F |pF_k - pF_ref,k|^2 + lambda_r (r_k^2 - l^2)^2
///                     + lambda_phi (phi^F_k)^2 + w eps_k^2 + w_s s_k^2 + w_l s_k
///                     + w_b (d(phi^L_k)^2 + d(phi^F_k)^2) + w_h (d_h(phi^L_k)^2 + d_h(phi^F_k)^2)
///                     + w_p sum_{j,b} max(0, R_bjk - |c_b(x_k) - p_jk|)^2 ]   (w eps_k^2 = w (a_k + b_k)^2 / 4)
///   + P^L |pL_T - pL_ref,T|^2 + P^F |pF_T - pF_ref,T|^2                  (eq. 6, 8 + per-stage terms)
/// The stage terms of the paper at k = 0 depend on x_0 only and are constant, so they are dropped.
/// Bearing limit (not in the paper): d(phi) = phi - clamp(phi, -phi_s, phi_s) is the part of a bearing
/// beyond the soft limit phi_s, so w_b d^2 is zero inside +-phi_s and a steep quadratic wall outside
/// (C1, piecewise C2). It keeps both passive joints inside their range without rows that could make a
/// solve infeasible when a bearing is already beyond phi_s. A second, much stiffer wall w_h d_h(phi)^2
/// beyond phi_h (bearing_hard_limit, between phi_s and the joint limit) makes the bearing win against
/// every other soft term (people, tracking): the plan slows or stops rather than pass the joint limit.
/// People (issue 19; people.h): soft distance constraints of every body disc b to every predicted person
/// j, with their slack eliminated (w_p max(0, R - d)^2): terms of x_k's block only, no variable or row.
/// With people in the problem the workspace slack also costs w_l s_k (exact penalty, issue 19): as long as
/// the people terms pull a stage with less than w_l, the corridor acts as a hard constraint and the plan
/// slows or passes closer instead of nearer the wall (with w_s s_k^2 alone every pull bought some slack).

#include <array>
#include <vector>

namespace trolley_nmpc
{

using State = std::array<double, 6>;  ///< [xL yL thL xF yF thF] [m, m, rad, m, m, rad]
using Input = std::array<double, 4>;  ///< [vL wL vF wF] [m/s, rad/s, m/s, rad/s]

/// Per-stage position references of both robots (eq. 7 applied to the stage's path point) [m].
struct StageReference
{
  double xL{ 0.0 }, yL{ 0.0 }, xF{ 0.0 }, yF{ 0.0 };
};

/// Half-plane ax * x + ay * y <= b on one point (leader, follower or stack midpoint) [-, -, m].
struct HalfPlane
{
  double ax{ 0.0 }, ay{ 0.0 }, b{ 1.0e3 };
};

/// Cost weights (see nmpc_params.h for units).
struct Weights
{
  double p_leader{ 0.0 }, p_follower{ 0.0 }, q_leader{ 0.0 }, q_follower{ 0.0 };
  double lambda_r{ 0.0 }, lambda_phi{ 0.0 }, r_v{ 0.0 }, r_w{ 0.0 }, w_eps{ 0.0 }, w_workspace{ 0.0 };
  double w_bearing{ 0.0 };             ///< w_b on both bearings' excess beyond the soft limit [1/rad^2]
  double bearing_soft_limit{ 1.0e3 };  ///< phi_s [rad]
  /// Turning in place: w_t e^2 per robot and step, e = max(0, |omega| - omega_0 - c v) [s^2/rad^2]
  double w_turn{ 0.0 };
  double turn_rate_static{ 0.2 };      ///< omega_0 [rad/s]
  double turn_per_speed{ 1.5 };        ///< c [rad/m]
  double w_person{ 0.0 };              ///< w_p on the people constraints' slack squared [1/m^2]
  double w_bearing_hard{ 0.0 };        ///< w_h on both bearings' excess beyond the hard limit [1/rad^2]
  double bearing_hard_limit{ 1.0e3 };  ///< phi_h [rad]
  /// w_l s_k on the workspace slack (exact penalty; only while people are in the problem, 0 otherwise) [1/m]
  double w_workspace_linear{ 0.0 };
};

/// A body of the assembly as a disc centred at pF + t (pL - pF) (people.h) [-, m].
struct BodyDisc
{
  double t{ 0.0 }, radius{ 0.0 };
};

/// One person slot at one stage: predicted centre and reach beyond a body disc's radius (person
/// radius + social distance + uncertainty inflation); reach < 0: slot inactive [m].
struct PersonStage
{
  double x{ 0.0 }, y{ 0.0 }, reach{ -1.0 };
  double min_reach{ 0.0 };  ///< floor of reach when it is capped to the corridor (person radius + person_min_gap)
};

/// Everything one solve needs. Sizes: refs, v_max_*, halfplanes have `horizon` entries (stage k at k-1
/// for refs/halfplanes, at k for the input bounds).
struct NmpcProblem
{
  int horizon{ 20 };                                  ///< T [-]
  double dt{ 0.1 };                                   ///< [s]
  double l{ 1.5929 };                                 ///< nominal rotation-centre distance [m]
  State x0{};                                         ///< x_init
  Input u_prev{};                                     ///< last applied command
  std::vector<double> v_max_leader;                   ///< per-stage |vL| bound [m/s]
  std::vector<double> v_max_follower;                 ///< per-stage |vF| bound [m/s]
  double max_reverse_speed{ 1e9 };                    ///< both robots' v >= -max_reverse_speed [m/s]
  double w_max_leader{ 1.0 }, w_max_follower{ 1.0 };  ///< [rad/s]
  Input du_first{};                                   ///< bound on |u_0 - u_prev| [m/s, rad/s, m/s, rad/s]
  Input du{};                                         ///< bound on |u_k - u_{k-1}|, k >= 1
  Weights weights;
  std::vector<StageReference> refs;
  bool workspace{ false };                           ///< include the workspace constraints (structure)
  std::vector<std::array<HalfPlane, 6>> halfplanes;  ///< [k-1][point * 2 + side]
  int person_slots{ 0 };            ///< person slots per stage (cost terms only: no effect on the structure)
  std::vector<PersonStage> people;  ///< [(k-1) * person_slots + j], k = 1..T
  std::vector<BodyDisc> bodies;     ///< discs the people terms apply to

  // Layout (see file comment). k is the stage index of the paper.
  int numVariables() const { return (workspace ? 13 : 12) * horizon; }
  int numConstraints() const { return (workspace ? 17 : 11) * horizon - 4; }
  int ix(int k, int j) const { return (k - 1) * 6 + j; }                       ///< x_k[j], k = 1..T
  int iu(int k, int j) const { return 6 * horizon + 4 * k + j; }               ///< u_k[j], k = 0..T-1
  int ie(int k, int side) const { return 10 * horizon + 2 * (k - 1) + side; }  ///< a_k (side 0), b_k (side 1), k = 1..T
  int is(int k) const { return 12 * horizon + k - 1; }                         ///< s_k, k = 1..T
  int cDyn(int k, int j) const { return 6 * k + j; }
  int cDist(int k) const { return 6 * horizon + k - 1; }
  int cRate(int k, int j) const { return 7 * horizon + 4 * (k - 1) + j; }  ///< k = 1..T-1
  int cWork(int k, int p) const { return 11 * horizon - 4 + 6 * (k - 1) + p; }
  /// Distance slack eps_k = (a_k + b_k) / 2 of the variable vector z [m].
  double eps(const double* z, int k) const { return 0.5 * (z[ie(k, 0)] + z[ie(k, 1)]); }

  const PersonStage& person(int k, int j) const { return people[static_cast<std::size_t>((k - 1) * person_slots + j)]; }

  /// True when sizes are consistent (refs, bounds, halfplanes, people) and every number is finite.
  bool consistent() const;
};

/// Bearing of the follower to the stack axis phi^F = thF - atan2(yL - yF, xL - xF) (eq. 4), computed
/// as atan2 of the rotated axis so that it is smooth for |phi^F| < pi [rad].
double followerBearing(const double* x6);
/// Bearing of the leader to the stack axis phi^L = thL - atan2(yL - yF, xL - xF), same construction [rad].
double leaderBearing(const double* x6);

}  // namespace trolley_nmpc

#endif  // TROLLEY_NMPC_NMPC_PROBLEM_H
