#ifndef TROLLEY_NMPC_REFERENCE_PATH_H
#define TROLLEY_NMPC_REFERENCE_PATH_H

/// @file reference_path.h
/// The global path of the assembly reference point (waypoints q^d_n = (x, y, theta)), densified by
/// cubic Hermite interpolation (tangents from the waypoint headings), with arc length, projection
/// and sampling. The same densification defines the tracking error (paper, Sec. V-A footnote:
/// "the reference path ... is densified via cubic interpolation").

#include <cstddef>
#include <vector>

namespace trolley_nmpc
{

/// A planar pose [m, m, rad].
struct Pose2
{
  double x{ 0.0 };
  double y{ 0.0 };
  double theta{ 0.0 };
};

/// A point of the densified path.
struct PathSample
{
  double x{ 0.0 };      ///< [m]
  double y{ 0.0 };      ///< [m]
  double theta{ 0.0 };  ///< heading of the assembly (x toward the leader) [rad]
  double s{ 0.0 };      ///< arc length from the first waypoint [m]
  double kappa{ 0.0 };  ///< signed curvature of the reference point's curve [1/m]
  int direction{ 1 };   ///< +1 forward (travel along theta), -1 reverse [-]
};

/// Densified reference path. Empty when built from no waypoint.
class ReferencePath
{
public:
  ReferencePath() = default;

  /// Builds the path from waypoints; consecutive duplicates are dropped, non-finite ones rejected
  /// (std::invalid_argument). `spacing` is the densification step [m].
  explicit ReferencePath(const std::vector<Pose2>& waypoints, double spacing = 0.01);

  bool empty() const { return samples_.empty(); }
  double length() const { return samples_.empty() ? 0.0 : samples_.back().s; }
  const std::vector<Pose2>& waypoints() const { return waypoints_; }
  const std::vector<PathSample>& samples() const { return samples_; }
  Pose2 goal() const { return waypoints_.empty() ? Pose2{} : waypoints_.back(); }

  /// Pose at arc length s (clamped to [0, length()]), linear between dense samples.
  PathSample sample(double s) const;

  /// Arc length of the point of the path closest to (x, y), searched in [s_min, s_max] [m].
  double project(double x, double y, double s_min, double s_max) const;
  /// Global projection.
  double project(double x, double y) const { return project(x, y, 0.0, length()); }

  /// Euclidean distance from (x, y) to the densified path [m] (the tracking error).
  double distance(double x, double y) const;

  /// Arc length of the first direction change (cusp) after s, or length() if none [m].
  double nextStop(double s) const;
  /// Arc length of the last cusp at or before s, or 0 if none [m]: where the direction segment
  /// containing s starts.
  double previousStop(double s) const;
  /// Arc lengths of the cusps, ascending [m]. Between two of them the travel direction is constant:
  /// a tracker stops both robots at each, then follows the next segment in the other direction.
  const std::vector<double>& cusps() const { return cusps_; }
  /// Travel direction at arc length s (+1 forward, -1 reverse); at a cusp, the segment after it.
  int directionAt(double s) const;

private:
  std::size_t indexAt(double s) const;

  std::vector<Pose2> waypoints_;
  std::vector<PathSample> samples_;
  std::vector<double> cusps_;
};

/// The paper's tracking reference (Sec. V-A, DESIGN.md "tracking"): starting at `start`, an arc of
/// curvature +kappa followed by one of -kappa, each sweeping `sweep` [rad], sampled as `count`
/// waypoints equally spaced in arc length (first = start, last = end). Defaults: start (0, 0,
/// 0.41 deg), kappa 0.44 1/m, sweep 85.24 deg, 30 waypoints: total 6.76 m, ends at (4.500, 4.198).
std::vector<Pose2> trackingPath(Pose2 start = { 0.0, 0.0, 0.41 * 3.14159265358979323846 / 180.0 }, double kappa = 0.44,
                                double sweep = 85.24 * 3.14159265358979323846 / 180.0, int count = 30);

}  // namespace trolley_nmpc

#endif  // TROLLEY_NMPC_REFERENCE_PATH_H
