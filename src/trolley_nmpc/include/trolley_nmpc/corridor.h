#ifndef TROLLEY_NMPC_CORRIDOR_H
#define TROLLEY_NMPC_CORRIDOR_H

/// @file corridor.h
/// Workspace set X (eq. 5e), which the paper leaves undefined. Ours: a corridor around the path,
/// rebuilt each cycle from the occupancy grid. For every stage k and each of three points of the
/// assembly (leader, follower, stack midpoint) the map is searched from the point's reference
/// position along the path normal, to the left and to the right; the free widths give two
/// half-planes n . p <= n . p_ref + d_left - c and -n . p <= -n . p_ref + d_right - c, where c is the
/// point's clearance (footprint half-width plus margin). They are linear in the state (no Hessian
/// term), cheap to build (2 ray casts per point), keep the robots and the stack body laterally clear of
/// static obstacles near the path, and are softened by the per-stage slack s_k >= 0 (cost w_s s_k^2)
/// so the problem stays feasible when the assembly is already too close.

#include <trolley_common/grid.h>

#include "trolley_nmpc/nmpc_problem.h"

namespace trolley_nmpc
{

/// Right-hand side of a half-plane without obstacle: beyond Ipopt's infinity (1e19).
constexpr double kUnbounded = 2.0e19;

/// Free distance from (x, y) along direction angle `dir` to the first blocked cell, capped at
/// `max_range` [m]. Returns 0 when (x, y) itself is blocked or outside the grid.
double freeDistance(const trolley::Grid& grid, double x, double y, double dir, double max_range);

/// Left/right half-planes for one point with reference position (x_ref, y_ref), path heading `theta`
/// and clearance `clearance` [m]. out[0] = left side, out[1] = right side. When the free width is
/// below 2 clearance both planes meet at the middle of the gap (the slack then carries the rest).
/// A side with no blocked cell within max_range gets b = kUnbounded, or with `bound_at_range` (people in
/// the problem, issue 19) a wall at max_range: the map was not searched beyond it, so a swerve must not go
/// there either.
void corridorHalfPlanes(const trolley::Grid& grid, double x_ref, double y_ref, double theta, double clearance,
                        double max_range, HalfPlane out[2], bool bound_at_range = false);

}  // namespace trolley_nmpc

#endif  // TROLLEY_NMPC_CORRIDOR_H
