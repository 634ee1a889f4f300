#ifndef TROLLEY_HYBRID_ASTAR_TEST_PLANNING_H
#define TROLLEY_HYBRID_ASTAR_TEST_PLANNING_H

/// Shared set-up of the planner unit tests: assemblies and the validator's options.

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "trolley_common/assembly.h"
#include "trolley_hybrid_astar/path_validator.h"
#include "trolley_hybrid_astar/planner_params.h"

namespace test_planning
{

/// The assembly with n nested trolleys, other dimensions at their defaults.
inline trolley::AssemblyParams assembly(int n)
{
  trolley::AssemblyParams a;
  a.trolley_count = n;
  return a;
}

/// Validator options matching the planner: its steer limit, half the safety margin as clearance.
inline trolley_hybrid_astar::ValidationOptions validation(const trolley_hybrid_astar::PlannerParams& p,
                                                          const trolley::AssemblyParams& a)
{
  trolley_hybrid_astar::ValidationOptions o;
  o.max_steer = p.max_steer;
  o.min_clearance = 0.5 * a.safety_margin;
  return o;
}

/// The headings a west-facing goal can arrive with (tf2::getYaw gives +pi), their floating-point
/// neighbours, wrapped multiples, and a sweep every 15 deg over [-180, 180] deg [rad].
inline std::vector<double> headings()
{
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> h{ M_PI,
                         -M_PI,
                         std::nextafter(M_PI, 0.0),
                         std::nextafter(M_PI, inf),
                         std::nextafter(-M_PI, 0.0),
                         std::nextafter(-M_PI, -inf),
                         3.0 * M_PI,
                         -3.0 * M_PI,
                         2.0 * M_PI,
                         1e-300,
                         -0.0 };
  for (int k = -12; k <= 12; ++k)
    h.push_back(k * M_PI / 12.0);
  return h;
}

inline bool contains(const std::string& s, const std::string& part)
{
  return s.find(part) != std::string::npos;
}

}  // namespace test_planning

#endif  // TROLLEY_HYBRID_ASTAR_TEST_PLANNING_H
