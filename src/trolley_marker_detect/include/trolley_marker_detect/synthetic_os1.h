#ifndef TROLLEY_MARKER_DETECT_SYNTHETIC_OS1_H
#define TROLLEY_MARKER_DETECT_SYNTHETIC_OS1_H

/// @file synthetic_os1.h
/// Deterministic synthetic Ouster OS1-128 frames for tests and the benchmark (plain C++, no ROS,
/// no PCL). A column-wise ray caster over vertical primitives (cylinders, vertical plates, the
/// floor): 1024 columns x 128 rings over a 45 deg vertical field of view, Gaussian range noise
/// along each ray (2.5 cm by default, the OS1's range accuracy). Scenes are built in the
/// follower's base_link frame (z = 0 on the floor); points are emitted in the LiDAR frame, which
/// sits at the mount (lidar_x, lidar_y, lidar_z) without rotation, as in config/assembly.yaml.

#include <cstdint>
#include <random>
#include <vector>

#include "trolley_marker_detect/cloud_view.h"

namespace trolley_marker_detect
{

/// Sensor model. Defaults: Ouster OS1-128 at 10 Hz, mounted like lidar/follower in assembly.yaml.
struct Os1Config
{
  int columns{ 1024 };              ///< azimuth samples per revolution
  int rings{ 128 };                 ///< beams (rows of an organised frame)
  double vertical_fov{ 0.785398 };  ///< total, symmetric about the horizon [rad] (45 deg)
  double range_noise{ 0.025 };      ///< standard deviation along the ray [m]
  double intensity_noise{ 0.05 };   ///< relative standard deviation of the intensity [-]
  double min_range{ 0.3 };          ///< returns closer than this are dropped [m]
  double max_range{ 100.0 };        ///< [m]
  bool organised{ true };           ///< true: height = rings, misses are NaN; false: height 1, misses dropped
  double lidar_x{ 0.20 };           ///< mount in base_link [m]
  double lidar_y{ 0.0 };            ///< [m]
  double lidar_z{ 1.30 };           ///< [m]
};

/// Vertical cylinder (marker, person, pillar, reflector) in base_link [m].
struct Cylinder
{
  double x{ 0.0 };
  double y{ 0.0 };
  double radius{ 0.05 };
  double z_min{ 0.0 };
  double z_max{ 1.0 };
  float intensity{ 20.0f };
};

/// Vertical rectangle from (x0, y0) to (x1, y1) spanning [z_min, z_max] (wall, sign, box side) [m].
struct Plate
{
  double x0{ 0.0 };
  double y0{ 0.0 };
  double x1{ 1.0 };
  double y1{ 0.0 };
  double z_min{ 0.0 };
  double z_max{ 1.0 };
  float intensity{ 20.0f };
};

/// Everything the ray caster sees. Intensities follow the Ouster reflectivity convention:
/// 0..100 diffuse surfaces, above 100 retroreflectors.
struct Scene
{
  std::vector<Cylinder> cylinders;
  std::vector<Plate> plates;
  bool floor{ true };
  float floor_intensity{ 8.0f };
};

/// A rendered frame in PointCloud2 layout: x y z (FLOAT32 at 0, 4, 8), intensity (FLOAT32 at 16),
/// ring (UINT16 at 20), point_step 32.
struct SyntheticFrame
{
  std::vector<uint8_t> data;
  uint32_t width{ 0 };
  uint32_t height{ 0 };
  uint32_t point_step{ 32 };
  uint32_t row_step{ 0 };
  std::vector<trolley::CloudField> fields;

  CloudView view() const;
};

/// Renders `scene` with noise drawn from `rng`.
SyntheticFrame renderOs1(const Scene& scene, const Os1Config& config, std::mt19937& rng);

/// What to put around the follower in a generated test scene.
struct ScenarioOptions
{
  bool marker{ true };           ///< place the leader's marker
  double marker_range{ 2.0 };    ///< distance of the leader's rotation centre from base_link [m]
  double marker_bearing{ 0.0 };  ///< its bearing in base_link [rad]
  double marker_radius{ 0.05 };  ///< [m]
  double marker_z_min{ 1.10 };   ///< [m]
  double marker_z_max{ 1.50 };   ///< [m]
  float marker_intensity{ 230.0f };
  int people{ 4 };                  ///< pedestrians (half of them with a retroreflective vest)
  int decoys{ 6 };                  ///< retroreflective decoys of other sizes or places, some inside the crop
  double occluded_fraction{ 0.0 };  ///< 0: none; (0, 1]: a person hides this fraction of the marker's width
  double stack_width{ 0.56 };       ///< trolley stack between the robots (box up to 1 m) [m]
};

/// A generated scene with its ground truth.
struct Scenario
{
  Scene scene;
  bool has_marker{ false };
  double marker_x{ 0.0 };  ///< true leader rotation centre in base_link [m]
  double marker_y{ 0.0 };  ///< [m]
};

/// Builds a room with walls, the trolley stack and the leader's chassis, people, and decoys,
/// deterministically from `seed`. Decoys: thin (r <= 2.5 cm) and thick (r >= 10 cm) reflective
/// cylinders, flat signs, vests, and marker-sized reflectors below the marker band or beyond
/// the stack's reach.
Scenario makeScenario(const ScenarioOptions& options, uint32_t seed);

}  // namespace trolley_marker_detect

#endif  // TROLLEY_MARKER_DETECT_SYNTHETIC_OS1_H
