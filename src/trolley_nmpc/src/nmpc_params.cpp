#include "trolley_nmpc/nmpc_params.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace trolley_nmpc
{
namespace
{
void positive(double v, const char* name)
{
  if (!std::isfinite(v) || v <= 0.0)
    throw std::invalid_argument(std::string("nmpc parameter '") + name + "' must be > 0, got " + std::to_string(v));
}
void nonNegative(double v, const char* name)
{
  if (!std::isfinite(v) || v < 0.0)
    throw std::invalid_argument(std::string("nmpc parameter '") + name + "' must be >= 0, got " + std::to_string(v));
}
/// A driver limit must be > 0 (infinity: unknown) and at least the NMPC's own bound `bound`.
void driverLimit(double limit, double bound, const std::string& robot, const char* key, const char* bound_name)
{
  if (std::isnan(limit) || limit <= 0.0)
    throw std::invalid_argument("nmpc: " + robot + " base driver parameter '" + key + "' must be > 0, got " +
                                std::to_string(limit));
  if (bound > limit)
    throw std::invalid_argument("nmpc parameter '" + std::string(bound_name) + "' (" + std::to_string(bound) +
                                ") exceeds the " + robot + " base driver's '" + key + "' (" + std::to_string(limit) +
                                "): the driver would clip the planned commands and the robots would desynchronise");
}
void driverLimits(const DriveLimits& d, double a_max, double alpha_max, const std::string& robot)
{
  const std::string a = "a_max_" + robot, alpha = "alpha_max_" + robot;
  driverLimit(d.max_acceleration, a_max, robot, "linear/max_acceleration", a.c_str());
  driverLimit(d.max_deceleration, a_max, robot, "linear/max_deceleration", a.c_str());
  driverLimit(d.max_angular_acceleration, alpha_max, robot, "angular/max_acceleration", alpha.c_str());
  driverLimit(d.max_angular_deceleration, alpha_max, robot, "angular/max_deceleration", alpha.c_str());
}
}  // namespace

void NmpcParams::validate() const
{
  if (horizon < 2 || horizon > 200)
    throw std::invalid_argument("nmpc parameter 'horizon' must be in [2, 200], got " + std::to_string(horizon));
  positive(dt, "dt");
  positive(control_period, "control_period (1 / rate)");
  if (control_period > dt + 1e-12)
    throw std::invalid_argument("nmpc parameter 'rate' must be >= 1 / dt (control_period <= dt)");
  positive(v_max_leader, "v_max_leader");
  positive(v_max_follower, "v_max_follower");
  if (!std::isfinite(max_reverse_speed) || max_reverse_speed < 0.0)
    throw std::invalid_argument("nmpc parameter 'max_reverse_speed' must be >= 0");
  positive(w_max_leader, "w_max_leader");
  positive(w_max_follower, "w_max_follower");
  positive(a_max_leader, "a_max_leader");
  positive(a_max_follower, "a_max_follower");
  positive(alpha_max_leader, "alpha_max_leader");
  positive(alpha_max_follower, "alpha_max_follower");
  driverLimits(leader_driver, a_max_leader, alpha_max_leader, "leader");
  driverLimits(follower_driver, a_max_follower, alpha_max_follower, "follower");
  positive(p_leader, "p_leader");
  positive(p_follower, "p_follower");
  nonNegative(q_leader, "q_leader");
  nonNegative(q_follower, "q_follower");
  positive(lambda_r, "lambda_r");
  positive(lambda_phi, "lambda_phi");
  positive(r_v, "r_v");
  positive(r_w, "r_w");
  positive(w_eps, "w_eps");
  positive(w_workspace, "w_workspace");
  nonNegative(w_bearing, "w_bearing");
  nonNegative(w_turn, "w_turn");
  nonNegative(turn_rate_static, "turn_rate_static");
  nonNegative(turn_per_speed, "turn_per_speed");
  if (!(bearing_soft_limit > 0.0 && bearing_soft_limit < M_PI_2))
    throw std::invalid_argument("nmpc parameter 'bearing_soft_limit' must be in (0, pi/2) rad, got " +
                                std::to_string(bearing_soft_limit));
  positive(reference_accel, "reference_accel");
  nonNegative(max_bearing_rate, "max_bearing_rate");
  positive(curvature_window, "curvature_window");
  if (!(bearing_guard >= 0.0 && bearing_guard < M_PI_2))
    throw std::invalid_argument("nmpc parameter 'bearing_guard' must be in [0, pi/2) rad, got " + std::to_string(bearing_guard));
  if (!(latency_compensation >= 0.0 && latency_compensation <= 0.5))
    throw std::invalid_argument("nmpc parameter 'latency_compensation' must be in [0, 0.5] s, got " +
                                std::to_string(latency_compensation));
  if (!(speed_margin > 0.0 && speed_margin <= 1.0))
    throw std::invalid_argument("nmpc parameter 'speed_margin' must be in (0, 1]");
  positive(goal_tolerance, "goal_tolerance");
  positive(projection_window, "projection_window");
  positive(corridor_search, "corridor_search");
  nonNegative(clearance_margin, "clearance_margin");
  if (max_consecutive_failures < 1)
    throw std::invalid_argument("nmpc parameter 'max_consecutive_failures' must be >= 1");
  positive(max_stretch, "max_stretch");
  positive(tol, "tol");
  positive(acceptable_tol, "acceptable_tol");
  if (acceptable_iter < 0)
    throw std::invalid_argument("nmpc parameter 'acceptable_iter' must be >= 0");
  positive(acceptable_constr_viol_tol, "acceptable_constr_viol_tol");
  if (max_iter < 1)
    throw std::invalid_argument("nmpc parameter 'max_iter' must be >= 1");
  if (real_time_iterations < 0)
    throw std::invalid_argument("nmpc parameter 'real_time_iterations' must be >= 0");
  positive(real_time_max_violation, "real_time_max_violation");
  positive(max_cpu_time, "max_cpu_time");
  positive(cold_start_time, "cold_start_time");
  positive(warm_start_mu_init, "warm_start_mu_init");
  if (mu_strategy != "adaptive" && mu_strategy != "monotone")
    throw std::invalid_argument("nmpc parameter 'mu_strategy' must be 'adaptive' or 'monotone', got '" +
                                mu_strategy + "'");
}

}  // namespace trolley_nmpc
