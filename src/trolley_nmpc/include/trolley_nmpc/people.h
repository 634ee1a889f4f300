#ifndef TROLLEY_NMPC_PEOPLE_H
#define TROLLEY_NMPC_PEOPLE_H

/// @file people.h
/// People as predicted soft constraints of the NMPC (issue 19, part 1). No ROS.
///
/// Prediction (constant velocity, growing uncertainty): person j observed at p_j with velocity v_j,
/// position covariance P0_j and velocity covariance Pv_j is at stage k (time t_k = age_j + t_lead + k dt
/// after its observation) at
///   p_jk = p_j + t_k v_j,      P_jk = P0_j + t_k^2 Pv_j + (q t_k^3 / 3) I
/// (q: white-acceleration process noise, person_process_noise). Its keep-out reach beyond a body disc is
///   rho_jk = r_j + d_s + min(k_sigma sqrt(lambda_max(P_jk)), max_inflation)
/// (d_s: social_distance). An all-zero covariance is "unknown": person_position_sigma^2 I and
/// person_velocity_sigma^2 I are used instead.
///
/// Bodies: discs whose centres are affine in the robots' positions, c_b = pF + t_b (pL - pF): the follower
/// (t = 0), the leader (t = 1) and the stack as a chain of `stack_discs` discs at t = i / (n + 1)
/// (bodyDiscs()); together they cover both chassis and the stack's rectangle.
///
/// Soft constraint of body b and person j at stage k: |c_b(x_k) - p_jk| + sigma >= R_bjk = r_b + rho_jk with
/// the slack sigma >= 0 penalised by w_p sigma^2. For a given x_k the smallest slack is
/// sigma = max(0, R - d), so the slack is eliminated and the stage cost gains
///   w_p max(0, R_bjk - d_bjk)^2,  d_bjk = |c_b(x_k) - p_jk|
/// (C1, piecewise C2 like the bearing limit): no new variable, row or nonzero (every derivative lies in
/// x_k's 6x6 Hessian block), so the KKT structure and MUMPS' symbolic analysis are those of the problem
/// without people, whatever the number of people. Derivatives in c = c_b (n = (c - p) / d, s = R - d > 0):
///   grad_c = -2 w_p s n,     hess_c = 2 w_p (n n^T - (s / d) (I - n n^T)),
/// and dc/dpL = t_b I, dc/dpF = (1 - t_b) I.

#include <trolley_common/assembly.h>

#include <array>
#include <string>
#include <vector>

#include "trolley_nmpc/nmpc_params.h"
#include "trolley_nmpc/nmpc_problem.h"

namespace trolley_nmpc
{

/// One tracked person as the NMPC gets it (frame of the state: map) [m, m/s, m^2, m^2/s^2].
struct PersonPrediction
{
  double x{ 0.0 }, y{ 0.0 };                    ///< position at the observation [m]
  double vx{ 0.0 }, vy{ 0.0 };                  ///< velocity [m/s]
  std::array<double, 4> position_covariance{};  ///< row-major 2x2 [m^2]; all 0: unknown
  std::array<double, 4> velocity_covariance{};  ///< row-major 2x2 [m^2/s^2]; all 0: unknown
  double radius{ 0.25 };                        ///< radius of the person's enclosing circle [m]
  double age{ 0.0 };  ///< time from the observation to the state the controller solves from [s]
};

/// Track classes of trolley_msgs/Obstacle (CLASS_UNKNOWN, CLASS_PERSON, CLASS_STATIC).
enum class TrackClass : int
{
  kUnknown = 0,
  kPerson = 1,
  kStatic = 2
};

/// A tracked obstacle the NMPC treats as a person: CLASS_PERSON, or CLASS_UNKNOWN moving faster than
/// `unknown_moving_speed` [m/s] (static objects are the planner's and the corridor's).
bool isPersonTrack(int classification, double vx, double vy, double unknown_moving_speed);

/// Empty when p is usable; otherwise why not ("position not finite", "negative radius", ...).
std::string personProblem(const PersonPrediction& p);

/// What the prediction needs (a subset of NmpcParams; see there for meanings and units).
struct PeopleSettings
{
  int max_people{ 10 };
  double social_distance{ 0.8 };
  double k_sigma{ 1.0 };
  double position_sigma{ 0.1 };
  double velocity_sigma{ 0.2 };
  double process_noise{ 0.05 };
  double max_inflation{ 0.5 };
  double range{ 8.0 };
  double min_gap{ 0.6 };  ///< floor of the reach beyond the radius when capped to the corridor (capPeopleToCorridor)
};

/// The people settings of `params`.
PeopleSettings peopleSettings(const NmpcParams& params);

/// The assembly's bodies as discs (see file comment): follower, leader, then the stack chain.
std::vector<BodyDisc> bodyDiscs(const trolley::AssemblyParams& assembly, int stack_discs);

/// Inflation of a person's reach at `t` after its observation: min(k_sigma sqrt(lambda_max(P(t))), max) [m].
double uncertaintyInflation(const PersonPrediction& p, const PeopleSettings& s, double t);

/// Fills problem.person_slots (= s.max_people), problem.people and problem.bodies: the max_people people
/// nearest to the assembly's midpoint at x0 (within s.range, usable ones only) predicted over the
/// horizon (problem.horizon, problem.dt must be set), the other slots inactive. `lead`: time from the
/// state people's ages refer to to problem.x0 (latency compensation) [s]. Returns the people used.
int fillPeople(NmpcProblem& problem, const std::vector<PersonPrediction>& people, const std::vector<BodyDisc>& bodies,
               const PeopleSettings& s, double lead);

/// Caps the people's reach to the corridor (issue 19: passing never trades wall clearance for person
/// clearance). Per stage k and active slot j: the corridor's half-planes of stage k bound where each of the
/// three points (leader, follower, stack midpoint) may be along the path normal n; on each side of the
/// person the room is the smallest over the three points of how far beyond the person (along n) the point
/// may go, and the reach becomes min(reach, max(min_reach, max(room_left, room_right) - r_max)), r_max the
/// largest body radius: the people terms then ask for no more lateral deviation than the corridor has (the
/// rest is slowing down, or passing closer, at least min_reach; the behavior selector yields where even
/// that does not fit). No corridor (problem.workspace false): unchanged. Returns the slots-stages capped.
int capPeopleToCorridor(NmpcProblem& problem);

/// Smallest gap between a body disc and a person's circle at state x: min |c_b - p_j| - r_b - r_j over
/// the usable people (current positions, no prediction); +inf without people [m].
double minPersonClearance(const State& x, const std::vector<BodyDisc>& bodies,
                          const std::vector<PersonPrediction>& people);

/// Adds the people terms of stage k (1..T) at x_k, times `scale`, to whichever outputs are non-null:
/// the cost `f`, its gradient `g` over x_k (6 entries) and the lower triangle (h[a][b], b <= a) of its
/// Hessian over x_k.
void addPeopleTerms(const NmpcProblem& problem, int k, const double* xk, double scale, double* f, double* g,
                    double (*h)[6]);

}  // namespace trolley_nmpc

#endif  // TROLLEY_NMPC_PEOPLE_H
