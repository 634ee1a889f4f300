#ifndef TROLLEY_HYBRID_ASTAR_FOOTPRINT_H
#define TROLLEY_HYBRID_ASTAR_FOOTPRINT_H

/// @file footprint.h
/// Footprint of the whole assembly (follower + stack + leader) in the assembly frame: origin at the
/// reference point (midpoint of the rotation centres), x toward the leader. For planning both
/// robots are taken aligned with the stack; every part is expanded by a safety margin.

#include <array>
#include <string>
#include <vector>

#include "trolley_common/assembly.h"

namespace trolley_hybrid_astar
{

/// A point in the plane [m].
struct Point2
{
  double x{ 0.0 };
  double y{ 0.0 };
};

/// One rectangular part of the footprint in the assembly frame [m].
struct FootprintPart
{
  std::string name;  ///< "stack", "leader", "follower"
  trolley::Box box;  ///< extent, already expanded by the margin
};

/// The assembly footprint: three rectangles, with derived radii for early-outs.
class AssemblyFootprint
{
public:
  /// Builds the parts from the assembly: stackBox(), robotBox() at +-l/2 along x, each expanded by
  /// `margin` [m] on every side.
  AssemblyFootprint(const trolley::AssemblyParams& assembly, double margin);

  const std::vector<FootprintPart>& parts() const { return parts_; }
  /// l = kappa(N), the rotation-centre distance [m].
  double stackLength() const { return l_; }
  /// Radius of the smallest disk about the origin that contains every part [m].
  double circumscribedRadius() const { return circumscribed_; }
  /// Radius of the largest disk about the origin inside the footprint [m].
  double inscribedRadius() const { return inscribed_; }
  /// Margin the parts were expanded by [m].
  double margin() const { return margin_; }

  /// Corners (counter-clockwise) of `box` placed at pose (x, y, theta) [m, m, rad].
  static std::array<Point2, 4> corners(const trolley::Box& box, double x, double y, double theta);

private:
  std::vector<FootprintPart> parts_;
  double l_{ 0.0 };
  double circumscribed_{ 0.0 };
  double inscribed_{ 0.0 };
  double margin_{ 0.0 };
};

}  // namespace trolley_hybrid_astar

#endif  // TROLLEY_HYBRID_ASTAR_FOOTPRINT_H
