#ifndef TROLLEY_HYBRID_ASTAR_DUBINS_GUARD_H
#define TROLLEY_HYBRID_ASTAR_DUBINS_GUARD_H

/// @file dubins_guard.h
/// Screens state pairs before OMPL 1.5's DubinsStateSpace evaluates them (no ROS).

#include "trolley_hybrid_astar/assembly_state_space.h"

namespace trolley_hybrid_astar
{

/// True when OMPL 1.5's DubinsStateSpace can evaluate the curve a -> b (turning radius rho [m])
/// in both directions without tripping its internal consistency assertions. OMPL snaps
/// angles within 5e-7 rad below a multiple of 2 pi to 0 (mod2pi) and then asserts the segment
/// equations to 2e-6, which fails for long straight segments (about once in 10^7 random
/// pairs, aborting the process with Debian's assert-enabled build). This recomputes the raw
/// segment angles of the six Dubins words and rejects pairs where any lies within 1e-5 rad of a
/// multiple of 2 pi; callers then fall back (Euclidean heuristic, skipped shot).
bool dubinsNumericallySafe(const Pose2& a, const Pose2& b, double rho);

}  // namespace trolley_hybrid_astar

#endif  // TROLLEY_HYBRID_ASTAR_DUBINS_GUARD_H
