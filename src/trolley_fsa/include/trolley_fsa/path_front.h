#ifndef TROLLEY_FSA_PATH_FRONT_H
#define TROLLEY_FSA_PATH_FRONT_H

/// @file path_front.h
/// Is an obstacle in the sector ahead really in the assembly's way? (not in the paper) Plain C++.
///
/// The paper's front O1 is a 120 deg sector up to rho_max = 4 m: it holds people walking 2-3 m beside
/// the path, and in a busy hall (the soak's populated runs, 9-18 people on their routes) the sector is
/// never clear for clear_time, so the assembly waits until its time runs out. With the planned route
/// known (the planner's global path, of the stack's midpoint), an obstacle in O1 stays "in front" only
/// when it, or its constant-velocity prediction over a time horizon, comes within `corridor` (edge to
/// edge) of the assembly moved along the route ahead, i.e. within half_width + corridor of the route;
/// the others count as side obstacles (Limited Navigation). The protective fields still stop for
/// anything near a swept body, whatever this says.
///
/// The route section ahead starts at the projection of the stack's midpoint on the route. The
/// projection follows the progress (RouteProgress): it is searched near the last one, so a route that
/// passes the same place twice (a cusp manoeuvre, a loop) is not mistaken for its other visit.

#include <cstddef>
#include <vector>

#include "trolley_fsa/passing.h"

namespace trolley_fsa
{

/// Where the assembly is along its route.
struct RouteProgress
{
  bool valid{ false };
  std::size_t segment{ 0 };  ///< segment [segment, segment + 1] of the route
  double station{ 0.0 };     ///< arc length of the projection from the route's start [m]
  double offset{ 0.0 };      ///< distance of the point from its projection [m]
  PathPoint point;           ///< the projection [m]
};

/// Arc length at every route point (first 0); empty for an empty route.
std::vector<double> cumulativeLength(const std::vector<PathPoint>& route);

/// Projection of (x, y) on the route (>= 2 points, `stations` from cumulativeLength). With a valid
/// `previous`, only segments that overlap stations [previous.station - window, previous.station +
/// window] are searched, and a projection behind previous.station costs 0.5 m per metre extra (the route
/// is driven in its order); otherwise all. Invalid for routes of fewer than 2 points.
RouteProgress projectOnRoute(const std::vector<PathPoint>& route, const std::vector<double>& stations, double x,
                             double y, const RouteProgress& previous, double window);

/// The route from `from` (its projection point) on, `length` metres along it (less at the route's end).
std::vector<PathPoint> routeAhead(const std::vector<PathPoint>& route, const std::vector<double>& stations,
                                  const RouteProgress& from, double length);

/// Distance [m] from (x, y) to the polyline (one point: to that point; none: infinity).
double distanceToPolyline(const std::vector<PathPoint>& line, double x, double y);

/// The smallest distance [m] from the polyline to a disc of `radius` at (x, y) moving at (vx, vy)
/// over [0, horizon] s (exact: the centre's segment against the polyline's); negative when it overlaps.
/// Non-finite velocities count as standing still; speeds are capped at 3 m/s (a tracker's spike).
double predictedClearance(const std::vector<PathPoint>& line, double x, double y, double radius, double vx, double vy,
                          double horizon);

/// The component of (vx, vy) along the polyline's direction at its segment nearest to (x, y) [m/s]
/// (positive: the way the polyline runs); 0 for fewer than 2 points.
double velocityAlong(const std::vector<PathPoint>& line, double x, double y, double vx, double vy);

/// The time the disc (moving at constant velocity, as in predictedClearance) leaves the band of
/// `reach` about the polyline for good: the first sample time t in (0, horizon] with the disc beyond
/// reach and every later sample up to t + `step` too, after it was within reach at some earlier
/// sample; 0 when it is never within reach, infinity when it is still within reach at the horizon.
/// Sampled every `step` s (0.1 s: 0.3 m at the 3 m/s cap, less than any band this is used with).
double corridorExit(const std::vector<PathPoint>& line, double x, double y, double radius, double vx, double vy,
                    double reach, double horizon, double step = 0.1);

}  // namespace trolley_fsa

#endif  // TROLLEY_FSA_PATH_FRONT_H
