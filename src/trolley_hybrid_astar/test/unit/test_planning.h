#ifndef TROLLEY_HYBRID_ASTAR_TEST_PLANNING_H
#define TROLLEY_HYBRID_ASTAR_TEST_PLANNING_H

/// Shared set-up of the planner unit tests: assemblies and the validator's options.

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

}  // namespace test_planning

#endif  // TROLLEY_HYBRID_ASTAR_TEST_PLANNING_H
