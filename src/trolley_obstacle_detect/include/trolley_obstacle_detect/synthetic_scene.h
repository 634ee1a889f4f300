#ifndef TROLLEY_OBSTACLE_DETECT_SYNTHETIC_SCENE_H
#define TROLLEY_OBSTACLE_DETECT_SYNTHETIC_SCENE_H

/// @file synthetic_scene.h
/// A synthetic LiDAR scene for the detector's tests and benchmark (plain C++): vertical walls
/// (line segments, also rasterised into the static map), people (upright cylinders), the assembly
/// (robot and stack boxes, the leader's marker) on a flat floor, scanned by an OS1-128-like
/// spinning LiDAR (columns x rings, uniform vertical field of view, Gaussian range noise).

#include <cstdint>
#include <random>
#include <vector>

#include "trolley_common/assembly.h"
#include "trolley_common/grid.h"
#include "trolley_obstacle_detect/background.h"
#include "trolley_obstacle_detect/tracker.h"

namespace trolley_obstacle_detect
{
namespace synthetic
{

struct Wall
{
  double x0, y0, x1, y1;  ///< [m]
};

struct Person
{
  int id{ 0 };
  double x{ 0.0 }, y{ 0.0 };    ///< [m]
  double vx{ 0.0 }, vy{ 0.0 };  ///< [m/s]
  double radius{ 0.25 };        ///< [m]
  double height{ 1.75 };        ///< [m]
};

/// An upright box [m]: centre, heading, half sizes, height above the floor.
struct Box3
{
  double x{ 0.0 }, y{ 0.0 }, theta{ 0.0 };
  double half_length{ 0.0 }, half_width{ 0.0 };
  double z_min{ 0.0 }, z_max{ 0.0 };
};

/// OS1-128-like sensor: 1024 columns x 128 rings over a vertical field of view of 45 deg.
struct LidarModel
{
  int columns{ 1024 };
  int rings{ 128 };
  double fov_down{ -0.3927 };   ///< lowest ring elevation [rad] (-22.5 deg)
  double fov_up{ 0.3927 };      ///< highest ring elevation [rad]
  double max_range{ 60.0 };     ///< [m]
  double range_sigma{ 0.015 };  ///< range noise [m]
};

/// One return in the sensor frame. Rays without a return give NaN coordinates (organised cloud).
struct ScanPoint
{
  float x, y, z, intensity;
  std::uint16_t ring;
  int label;  ///< -1 none, 0 floor, 1 wall, 2 assembly, 100 + person index
};

class Scene
{
public:
  std::vector<Wall> walls;
  double wall_height{ 3.0 };
  std::vector<Person> people;
  std::vector<Box3> boxes;  ///< the assembly (and any other box)
  struct Cylinder
  {
    double x, y, radius, z_min, z_max;
  };
  std::vector<Cylinder> markers;  ///< reflective marker(s), labelled as assembly
  double bounce_x{ 0.0 };         ///< if > 0, people bounce back at |x| = bounce_x [m]
  double bounce_y{ 0.0 };         ///< if > 0, people bounce back at |y| = bounce_y [m]

  /// Places the assembly: robot chassis boxes (height 0.5 m), the stack body (trolley height) and
  /// the leader's marker cylinder, all from `assembly`.
  void setAssembly(const trolley::AssemblyParams& assembly, const Pose2& leader, const Pose2& follower);

  /// Moves every person by dt [s] at its velocity (bouncing at the bounds when set).
  void step(double dt);

  /// Rasterises the walls into an occupancy grid covering [x0, x0 + w] x [y0, y0 + h] [m].
  trolley::Grid rasterize(double x0, double y0, double w, double h, double resolution, double thickness) const;

  /// Scans from a sensor at (x, y, z) [m] with yaw [rad] (sensor x forward, z up).
  std::vector<ScanPoint> scan(double x, double y, double z, double yaw, const LidarModel& model,
                              std::mt19937& rng) const;
};

/// Frame score of reported tracks against the true people.
struct Score
{
  int eligible{ 0 };      ///< people within `radius` of the leader, visible (>= min_points returns) and clear
                          ///< of walls and the assembly
  int detected{ 0 };      ///< of those, with a reported track within `match` [m]
  int false_tracks{ 0 };  ///< reported tracks farther than `match` from every person
};

/// Scores one frame. `hits[i]` = returns on person i in this frame's scans.
Score score(const Scene& scene, const Pose2& leader, const std::vector<Track>& tracks, const std::vector<int>& hits,
            double radius = 6.0, double match = 0.5, int min_points = 20);

/// Adds the returns per person label of `scan` to `hits` (sized to scene.people).
void countHits(const std::vector<ScanPoint>& scan, std::vector<int>& hits);

/// A 10 m x 8 m room with four walls and two pillars, the assembly in it, and `n_people` people
/// walking straight lines (deterministic from `seed`). Used by tests and the benchmark.
Scene makeRoom(const trolley::AssemblyParams& assembly, const Pose2& leader, const Pose2& follower, int n_people,
               unsigned seed);

}  // namespace synthetic
}  // namespace trolley_obstacle_detect

#endif  // TROLLEY_OBSTACLE_DETECT_SYNTHETIC_SCENE_H
