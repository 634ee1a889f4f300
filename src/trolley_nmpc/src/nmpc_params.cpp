#include "trolley_nmpc/nmpc_params.h"

#include "trolley_common/validation.h"
#include "trolley_nmpc/nmpc_param_table.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace trolley_nmpc
{
namespace
{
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
  // Every key's own bounds (nmpcParamTable()), then what involves two parameters or the drivers.
  nmpcParamTable().check(*this, "nmpc parameter ");
  trolley::requirePositive(control_period, "nmpc parameter 'control_period' (1 / rate)");
  if (control_period > dt + 1e-12)
    throw std::invalid_argument("nmpc parameter 'rate' must be >= 1 / dt (control_period <= dt)");
  if (w_bearing_hard > 0.0 && w_bearing > 0.0 && bearing_hard_limit < bearing_soft_limit)
    throw std::invalid_argument("nmpc parameter 'bearing_hard_limit' (" + std::to_string(bearing_hard_limit) +
                                ") must be >= 'bearing_soft_limit' (" + std::to_string(bearing_soft_limit) + ")");
  driverLimits(leader_driver, a_max_leader, alpha_max_leader, "leader");
  driverLimits(follower_driver, a_max_follower, alpha_max_follower, "follower");
}

}  // namespace trolley_nmpc
