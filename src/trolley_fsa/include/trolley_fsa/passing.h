#ifndef TROLLEY_FSA_PASSING_H
#define TROLLEY_FSA_PASSING_H

/// @file passing.h
/// Can a person ahead be passed instead of waited for (issue 19)? Plain C++ (trolley_common's grid.h).
///
/// The path ahead is a polyline (the NMPC's leader plan extended straight, or the ray ahead of the
/// leader). The person (centre, radius, velocity) is projected onto it: station s along it, signed
/// lateral offset d (left of the direction of travel positive), velocity components along (v_t) and
/// across (v_n). For each side (the assembly going LEFT of the person, sigma = +1, or RIGHT, -1):
///   extent  e     = r + max(0, sigma v_n T)   the person's reach toward that side over T = time_horizon
///   wall    W     = the free distance from the person's centre along sigma n to the first occupied,
///                   unknown or off-map cell, smallest over stations s +- check_length, every
///                   max(resolution, 0.15 m) (the map)
///   room          = W - e - social_distance - wall_margin - width        (>= 0: the assembly fits)
///   shift         = how far the path must move aside so the assembly keeps social_distance from e
/// A side is usable when room >= 0 (>= hysteresis to start passing) and, while the path still has to
/// move aside (shift > 0), the time to meet t = gap / (v_assembly - v_t) is at least min_time and the
/// shift can be made in it: shift (+ hysteresis to start) <= lateral_speed t. The usable side with
/// the smaller shift is taken; the side already being passed is kept while usable. No map (empty
/// grid): never passable, the selector yields as the paper's automaton does.
/// social_distance is measured from the person's edge to the assembly's edge.

#include <limits>
#include <string>
#include <vector>

#include "trolley_common/grid.h"

namespace trolley_fsa
{

/// A point of the path [m].
struct PathPoint
{
  double x{ 0.0 };
  double y{ 0.0 };
};

/// The passing limits (a part of SelectorParams, validated there).
struct PassLimits
{
  double social_distance{ 0.8 };  ///< kept between the person's edge and the assembly's edge [m]
  double wall_margin{ 0.15 };     ///< kept between the assembly and the map's obstacles while passing [m]
  double check_length{ 1.5 };     ///< the room must exist this far before and after the person along the path [m]
  double time_horizon{ 3.0 };     ///< the person's lateral motion is predicted over this time [s]
  double min_time{ 1.5 };         ///< a person met sooner than this while the path is not yet aside: yield [s]
  double lateral_speed{ 0.3 };    ///< assumed speed at which the NMPC moves the assembly aside [m/s]
  double hysteresis{ 0.2 };       ///< starting to pass needs this much more room and shift margin [m]
};

/// The person as the assessment sees it (map frame).
struct PassPerson
{
  double x{ 0.0 }, y{ 0.0 };    ///< centre [m]
  double radius{ 0.0 };         ///< [m]
  double vx{ 0.0 }, vy{ 0.0 };  ///< velocity [m/s]
};

/// The result for one person.
struct PassAssessment
{
  bool passable{ false };
  int side{ 0 };          ///< +1: the assembly passes LEFT of the person (person on its right), -1: right, 0: none
  double room{ 0.0 };     ///< spare room on that side (or the best side when not passable), at most
                          ///< hysteresis + 0.5 m (the look-up stops there) [m]
  double shift{ 0.0 };    ///< how far the path must still move aside on that side [m]
  double station{ 0.0 };  ///< along the path [m]
  double lateral{ 0.0 };  ///< signed offset of the person from the path, left positive [m]
  double time_to_meet{ std::numeric_limits<double>::infinity() };  ///< [s], inf when not closing
  std::string why_not;  ///< why it is not passable ("no room beside (0.31 m short)", ...)
};

/// Free distance [m] from (x, y) along the unit direction (ux, uy) to the first blocked cell (occupied,
/// unknown or off the grid), marched in steps of one cell (at most 5 cm); `limit` when none is met
/// before it.
double freeDistance(const trolley::Grid& grid, double x, double y, double ux, double uy, double limit);

/// Assesses passing one person. `path` has >= 2 points (fewer: not passable), `width` is the
/// assembly's width [m], `gap` the distance from the assembly's front to the person's edge [m],
/// `speed` the assembly's forward speed [m/s]; `previous_side` the side passed in the last step (0:
/// the person was not being passed; the stricter entry margins apply).
PassAssessment assessPass(const trolley::Grid& grid, const std::vector<PathPoint>& path, const PassPerson& person,
                          double width, double gap, double speed, int previous_side, const PassLimits& limits);

}  // namespace trolley_fsa

#endif  // TROLLEY_FSA_PASSING_H
