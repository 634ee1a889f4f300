#ifndef TROLLEY_HYBRID_ASTAR_CURVATURE_BLEND_H
#define TROLLEY_HYBRID_ASTAR_CURVATURE_BLEND_H

/// @file curvature_blend.h
/// Curvature blending of a planned path. The search and the shortcuts join arcs and lines of
/// constant steer, so the curvature of the reference point's path jumps where they meet (an
/// S-bend flips from full left to full right in one waypoint). For the robots a curvature step
/// of the midpoint's path is a step of their bearings: following it exactly needs both robots to
/// turn in place under the stack. Averaging the poses over a moving window of arc length turns
/// every step into a ramp over the window: the curvature becomes the window's mean, continuous
/// along the path and never beyond the original's range. No ROS.

#include <vector>

#include "trolley_hybrid_astar/assembly_state_space.h"

namespace trolley_hybrid_astar
{

/// Returns `path` sampled every `step` [m] of arc, every pose (x, y, unwrapped heading) replaced
/// by the mean pose over the window of arc length `window` [m] centred on it. Beyond the ends and
/// the direction changes (cusps) the path is continued by its mirror image; within two windows
/// of them the result fades back into the original, so the first and last pose and every cusp
/// are kept exactly. Paths of fewer than three poses, or window <= step, come back unchanged.
/// Throws std::invalid_argument when step is not > 0.
std::vector<Pose2> blendCurvature(const std::vector<Pose2>& path, double window, double step = 0.05);

/// Largest |d kappa / d s| along a path [1/m^2], kappa taken from the heading change between
/// consecutive poses. A measure of how abruptly the curvature changes (a step between two
/// waypoints 0.25 m apart gives |delta kappa| / 0.25).
double maxCurvatureRate(const std::vector<Pose2>& path);

}  // namespace trolley_hybrid_astar

#endif  // TROLLEY_HYBRID_ASTAR_CURVATURE_BLEND_H
