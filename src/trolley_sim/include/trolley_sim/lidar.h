#ifndef TROLLEY_SIM_LIDAR_H
#define TROLLEY_SIM_LIDAR_H

/// @file lidar.h
/// An Ouster OS1-like spinning LiDAR ray-cast in 3D against the extruded map, cylinders
/// (people, the marker) and boxes (robots, the stack) (no ROS).
///
/// Method: per column one 2D DDA walk through the grid along the column's azimuth; each wall
/// cell met is tested against the rings still unresolved with z(d) = z0 + d tan(e) in
/// [0, wall_height]; rings going down end on the floor at d = z0 / tan(-e); rings going up are
/// done once above the walls. Objects are vertical prisms [z_min, z_max] over a circle or a
/// box, pre-binned by the columns their angular extent covers, and hit on their side or their
/// top/bottom face. Ranges get Gaussian noise; intensity is per material.

#include <cstdint>
#include <random>
#include <vector>

#include "trolley_sim/sim_params.h"
#include "trolley_sim/world.h"

namespace trolley_sim
{

/// Material of a return (sets its intensity).
enum class Material : uint8_t
{
  Floor,
  Wall,
  Person,
  Robot,
  Stack,
  Marker,
  Object  ///< a scenario's unmapped object (a cart); the walls' intensity
};

/// A vertical prism seen by the LiDAR: a circle (radius > 0) or an oriented box.
struct LidarObject
{
  bool is_circle{ true };
  Vec2 centre;           ///< circle centre [m] (map frame)
  double radius{ 0.0 };  ///< circle radius [m]
  OrientedBox box;       ///< used when !is_circle
  double z_min{ 0.0 };   ///< [m]
  double z_max{ 1.0 };   ///< [m]
  Material material{ Material::Person };
};

/// One return in the sensor frame (x forward, z up) [m].
struct LidarPoint
{
  float x, y, z;
  float intensity;
  uint16_t ring;      ///< 0 = top beam (highest elevation), as the Ouster driver numbers them
  Material material;  ///< truth, for tests
};

/// Sensor pose in the map frame: position [m] and yaw [rad] (the sensor is level).
struct LidarPose
{
  double x{ 0.0 };
  double y{ 0.0 };
  double z{ 1.3 };
  double yaw{ 0.0 };
};

class LidarCaster
{
public:
  explicit LidarCaster(const LidarParams& p = LidarParams());

  const LidarParams& params() const { return p_; }
  /// Elevation of a ring [rad] (ring 0 = top).
  double elevation(int ring) const { return elevation_[static_cast<std::size_t>(ring)]; }

  /// Casts one full revolution. `out` is cleared and filled with valid returns only.
  void scan(const World& world, const LidarPose& pose, const std::vector<LidarObject>& objects, std::mt19937_64& rng,
            std::vector<LidarPoint>& out);

private:
  float intensity(Material m) const;

  LidarParams p_;
  std::vector<double> elevation_, tan_e_, cos_e_, sin_e_;
  std::vector<double> col_cos_, col_sin_;
  // scratch, reused between scans
  std::vector<std::vector<int>> bins_;
  std::vector<double> best_;
  std::vector<Material> best_mat_;
  std::vector<int> open_;
};

}  // namespace trolley_sim

#endif  // TROLLEY_SIM_LIDAR_H
