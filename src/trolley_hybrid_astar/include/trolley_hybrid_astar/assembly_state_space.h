#ifndef TROLLEY_HYBRID_ASTAR_ASSEMBLY_STATE_SPACE_H
#define TROLLEY_HYBRID_ASTAR_ASSEMBLY_STATE_SPACE_H

/// @file assembly_state_space.h
/// The assembly as one car-like virtual vehicle with a front (leader) and a rear (follower)
/// steer, and its OMPL state space (SE2 of the reference point). No ROS.
///
/// Model (DESIGN.md, paper eq. of the extended bicycle), reference point q = (x, y, theta),
/// steers phiL, phiF (the robots' bearings to the stack), speed v:
///   beta    = atan((tan phiL + tan phiF) / 2)
///   x'      = x + v dt cos(theta + beta)
///   y'      = y + v dt sin(theta + beta)
///   theta'  = theta + v cos(beta) / l * dt * (tan phiL - tan phiF)
/// With constant steers the reference point moves on a circle of curvature
/// kappa = cos(beta) (tan phiL - tan phiF) / l [1/m] with direction theta + beta; equal steers
/// give a crab motion (kappa = 0, beta = phi).

#include <cmath>
#include <string>
#include <vector>

#include <ompl/base/spaces/SE2StateSpace.h>

namespace trolley_hybrid_astar
{

/// A planar pose [m, m, rad].
struct Pose2
{
  double x{ 0.0 };
  double y{ 0.0 };
  double theta{ 0.0 };
};

/// +1 when the motion a -> b goes along a's heading (forward), -1 against it (reverse). The
/// direction changes of a path (cusps) are where this changes sign.
inline int travelDirection(const Pose2& a, const Pose2& b)
{
  return ((b.x - a.x) * std::cos(a.theta) + (b.y - a.y) * std::sin(a.theta)) >= 0.0 ? 1 : -1;
}

/// Indices k (0 < k < size - 1) of the poses at which `path` changes its travel direction.
std::vector<std::size_t> cuspIndices(const std::vector<Pose2>& path);

/// Kinematics of the virtual vehicle.
class AssemblyKinematics
{
public:
  /// @param l rotation-centre distance kappa(N) [m]
  /// @param max_steer |phiL|, |phiF| limit [rad], in (0, pi/2)
  AssemblyKinematics(double l, double max_steer);

  double stackLength() const { return l_; }
  double maxSteer() const { return max_steer_; }
  /// beta = atan((tan phiL + tan phiF) / 2) [rad].
  static double slipAngle(double phi_leader, double phi_follower);
  /// d theta / d s = cos(beta) (tan phiL - tan phiF) / l [1/m].
  double curvature(double phi_leader, double phi_follower) const;
  /// Smallest turning radius of the reference point without crab, l / (2 tan max_steer) [m].
  double minTurningRadius() const;
  /// One explicit step of DESIGN.md's equations with speed v [m/s] over dt [s].
  Pose2 eulerStep(const Pose2& q, double phi_leader, double phi_follower, double v, double dt) const;
  /// Exact integral of the equations over the signed arc length ds [m] (ds < 0: reverse) with
  /// constant steers: the limit of eulerStep for dt -> 0.
  Pose2 propagate(const Pose2& q, double phi_leader, double phi_follower, double ds) const;

private:
  double l_;
  double max_steer_;
};

/// SE2 state space of the reference point, carrying the assembly kinematics. Distances,
/// interpolation and sampling are SE2's (so OMPL's sanity checks apply unchanged).
class AssemblyStateSpace : public ompl::base::SE2StateSpace
{
public:
  explicit AssemblyStateSpace(const AssemblyKinematics& kinematics);

  const AssemblyKinematics& kinematics() const { return kinematics_; }
  /// Propagates `from` with constant steers over signed arc length ds [m] into `to`.
  void propagate(const ompl::base::State* from, double phi_leader, double phi_follower, double ds,
                 ompl::base::State* to) const;
  static Pose2 toPose(const ompl::base::State* s);
  /// Writes `p` into the SE2 state `s`, its heading normalised to SO2's [-pi, pi) (normalizeYaw).
  static void fromPose(const Pose2& p, ompl::base::State* s);
  /// Empty when `s` satisfies the space's bounds (the subspaces' own satisfiesBounds()); otherwise
  /// which value is outside which bound, e.g. "yaw = 3.14159265358979 rad is outside the SO2 bounds
  /// [-pi, pi)". NaN is outside every bound.
  std::string boundsViolation(const ompl::base::State* s) const;

private:
  AssemblyKinematics kinematics_;
};

}  // namespace trolley_hybrid_astar

#endif  // TROLLEY_HYBRID_ASTAR_ASSEMBLY_STATE_SPACE_H
