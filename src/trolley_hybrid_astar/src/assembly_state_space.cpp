#include "trolley_hybrid_astar/assembly_state_space.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "trolley_hybrid_astar/angles.h"

namespace trolley_hybrid_astar
{

std::vector<std::size_t> cuspIndices(const std::vector<Pose2>& path)
{
  std::vector<std::size_t> out;
  for (std::size_t k = 1; k + 1 < path.size(); ++k)
    if (travelDirection(path[k - 1], path[k]) != travelDirection(path[k], path[k + 1]))
      out.push_back(k);
  return out;
}

AssemblyKinematics::AssemblyKinematics(double l, double max_steer) : l_(l), max_steer_(max_steer)
{
  if (!std::isfinite(l) || l <= 0.0)
    throw std::invalid_argument("stack length l must be > 0, got " + std::to_string(l));
  if (!std::isfinite(max_steer) || max_steer <= 0.0 || max_steer >= 0.5 * M_PI)
    throw std::invalid_argument("max_steer must be in (0, pi/2), got " + std::to_string(max_steer));
}

double AssemblyKinematics::slipAngle(double phi_leader, double phi_follower)
{
  return std::atan(0.5 * (std::tan(phi_leader) + std::tan(phi_follower)));
}

double AssemblyKinematics::curvature(double phi_leader, double phi_follower) const
{
  return std::cos(slipAngle(phi_leader, phi_follower)) * (std::tan(phi_leader) - std::tan(phi_follower)) / l_;
}

double AssemblyKinematics::minTurningRadius() const
{
  return l_ / (2.0 * std::tan(max_steer_));
}

Pose2 AssemblyKinematics::eulerStep(const Pose2& q, double phi_leader, double phi_follower, double v, double dt) const
{
  const double beta = slipAngle(phi_leader, phi_follower);
  Pose2 r;
  r.x = q.x + v * dt * std::cos(q.theta + beta);
  r.y = q.y + v * dt * std::sin(q.theta + beta);
  r.theta = q.theta + v * std::cos(beta) / l_ * dt * (std::tan(phi_leader) - std::tan(phi_follower));
  return r;
}

Pose2 AssemblyKinematics::propagate(const Pose2& q, double phi_leader, double phi_follower, double ds) const
{
  const double beta = slipAngle(phi_leader, phi_follower);
  const double kappa = curvature(phi_leader, phi_follower);
  const double a0 = q.theta + beta;
  const double dth = kappa * ds;
  Pose2 r;
  if (std::fabs(dth) < 1e-9)
  {
    r.x = q.x + ds * std::cos(a0 + 0.5 * dth);
    r.y = q.y + ds * std::sin(a0 + 0.5 * dth);
  }
  else
  {
    r.x = q.x + (std::sin(a0 + dth) - std::sin(a0)) / kappa;
    r.y = q.y + (std::cos(a0) - std::cos(a0 + dth)) / kappa;
  }
  r.theta = normalizeYaw(q.theta + dth);
  return r;
}

AssemblyStateSpace::AssemblyStateSpace(const AssemblyKinematics& kinematics) : kinematics_(kinematics)
{
  setName("Assembly" + getName());
}

void AssemblyStateSpace::propagate(const ompl::base::State* from, double phi_leader, double phi_follower, double ds,
                                   ompl::base::State* to) const
{
  fromPose(kinematics_.propagate(toPose(from), phi_leader, phi_follower, ds), to);
}

Pose2 AssemblyStateSpace::toPose(const ompl::base::State* s)
{
  const auto* se2 = s->as<ompl::base::SE2StateSpace::StateType>();
  return { se2->getX(), se2->getY(), se2->getYaw() };
}

void AssemblyStateSpace::fromPose(const Pose2& p, ompl::base::State* s)
{
  auto* se2 = s->as<ompl::base::SE2StateSpace::StateType>();
  se2->setXY(p.x, p.y);
  se2->setYaw(normalizeYaw(p.theta));
}

std::string AssemblyStateSpace::boundsViolation(const ompl::base::State* s) const
{
  // OMPL's RealVector check lets NaN pass (its comparisons are false); test the values directly as
  // well, so that NaN is outside every bound and the verdict is never laxer than OMPL's.
  const auto* compound = s->as<ompl::base::CompoundState>();
  const auto* se2 = s->as<ompl::base::SE2StateSpace::StateType>();
  const ompl::base::RealVectorBounds& b = getBounds();
  const double v[2] = { se2->getX(), se2->getY() };
  const char* name[2] = { "x", "y" };
  char buf[200];
  for (int i = 0; i < 2; ++i)
    if (!(v[i] >= b.low[i] && v[i] <= b.high[i]))
    {
      std::snprintf(buf, sizeof(buf), "%s = %.17g m is outside the bounds [%.3f, %.3f] m of the state space (the map)",
                    name[i], v[i], b.low[i], b.high[i]);
      return buf;
    }
  if (!getSubspace(0)->satisfiesBounds(compound->components[0]))
    return "(x, y) outside the bounds of the state space";
  const double yaw = se2->getYaw();
  if (!getSubspace(1)->satisfiesBounds(compound->components[1]) || !(yaw >= -M_PI && yaw < M_PI))
  {
    std::snprintf(buf, sizeof(buf), "yaw = %.17g rad is outside the SO2 bounds [-pi, pi)", yaw);
    return buf;
  }
  return "";
}

}  // namespace trolley_hybrid_astar
