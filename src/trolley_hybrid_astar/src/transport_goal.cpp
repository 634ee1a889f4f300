#include "trolley_hybrid_astar/transport_goal.h"

#include <cmath>

#include "trolley_hybrid_astar/angles.h"

namespace trolley_hybrid_astar
{

double yawOfQuaternion(double x, double y, double z, double w)
{
  // Yaw of the z-y-x Euler decomposition (tf2's getEulerYPR away from pitch = +-90 deg); both
  // arguments scale with the squared norm, so the quaternion need not be normalised.
  return normalizeYaw(std::atan2(2.0 * (x * y + w * z), w * w + x * x - y * y - z * z));
}

GoalVerdict validateGoal(const PlannerCore& core, const GoalRequest& request, const ServerParams& server)
{
  GoalVerdict v;
  auto reject = [&v](PlanCode code, const std::string& message) {
    v.code = code;
    v.message = message;
    return v;
  };
  std::string frame = request.frame_id;
  if (!frame.empty() && frame.front() == '/')
    frame.erase(0, 1);  // tf2 frame ids carry no leading slash; accept the old style
  if (!frame.empty() && frame != server.frame_id)
    return reject(PlanCode::INVALID_INPUT,
                  "goal frame '" + request.frame_id + "' is not the planning frame '" + server.frame_id + "'");

  const char* names[6] = { "position.x",    "position.y",    "orientation.x",
                           "orientation.y", "orientation.z", "orientation.w" };
  const double values[6] = { request.x, request.y, request.qx, request.qy, request.qz, request.qw };
  for (int i = 0; i < 6; ++i)
    if (!std::isfinite(values[i]))
      return reject(PlanCode::INVALID_INPUT, std::string("goal pose.") + names[i] + " is " +
                                                 (std::isnan(values[i]) ? "NaN" : "infinite") +
                                                 ", not a finite number");
  const double qn = std::sqrt(request.qx * request.qx + request.qy * request.qy + request.qz * request.qz +
                              request.qw * request.qw);
  if (!(qn > 1e-6))
    return reject(PlanCode::INVALID_INPUT, "goal pose.orientation is a zero quaternion (no heading)");
  if (!std::isfinite(request.position_tolerance) || request.position_tolerance < 0.0)
    return reject(PlanCode::INVALID_INPUT, "goal position_tolerance must be >= 0 m (0 = default), got " +
                                               std::to_string(request.position_tolerance));

  const PoseCheck c = core.checkGoal(
      { request.x, request.y, yawOfQuaternion(request.qx, request.qy, request.qz, request.qw) });
  v.goal = c.pose;
  if (!c.ok())
    return reject(c.code, c.message);
  v.tolerance = request.position_tolerance > 0.0 ? request.position_tolerance : server.position_tolerance;
  v.code = PlanCode::SUCCEEDED;
  return v;
}

}  // namespace trolley_hybrid_astar
