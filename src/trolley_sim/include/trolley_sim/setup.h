#ifndef TROLLEY_SIM_SETUP_H
#define TROLLEY_SIM_SETUP_H

/// @file setup.h
/// Start-up of the simulator (no ROS): the scenario file and its map, loaded and validated, each
/// failure a SetupError naming the file and the key; and the check that the /map the map server
/// publishes is the map the simulator simulates.

#include <cstddef>
#include <stdexcept>
#include <string>

#include "trolley_common/grid.h"
#include "trolley_sim/scenario.h"

namespace trolley_sim
{

/// The simulator cannot start. what() names the file (scenario, map YAML or image) and the key.
class SetupError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

/// A scenario and the map it names, ready for the Simulator.
struct SimSetup
{
  Scenario scenario;
  std::string map_path;  ///< the map YAML actually loaded
  trolley::Grid grid;    ///< its occupancy grid (row 0 = bottom)
};

/// The map YAML a scenario names: `map` as is when absolute, else relative to `maps_dir` [-].
std::string resolveMapPath(const std::string& map, const std::string& maps_dir);

/// Loads the scenario file and its map (trolley_map_server's loader). Throws SetupError naming the
/// scenario file and its field (bad YAML, a missing or bad field, trolley_count < 1, NaN values), or
/// the map file and its field (missing file, truncated or malformed image, bad resolution, ...).
SimSetup loadSetup(const std::string& scenario_file, const std::string& maps_dir);

/// How a published map differs from the simulated one (the first difference found, in this order).
enum class MapDifference
{
  None,
  Size,        ///< width or height [cells]
  Resolution,  ///< [m/cell]
  Origin,      ///< origin x, y [m] or yaw [rad]
  Cells        ///< same geometry, different cell values
};

/// Result of compareMaps(): the difference and a sentence describing it.
struct MapComparison
{
  MapDifference difference{ MapDifference::None };
  std::size_t differing_cells{ 0 };  ///< for Cells: how many [-]
  std::string message;               ///< empty when they match

  bool matches() const { return difference == MapDifference::None; }
};

/// Compares the map the simulator loaded (`simulated`) with a published one. Resolution and
/// origin match within `tolerance` (OccupancyGrid stores the resolution as float32) [m, rad].
MapComparison compareMaps(const trolley::Grid& simulated, const trolley::Grid& published, double tolerance = 1e-4);

}  // namespace trolley_sim

#endif  // TROLLEY_SIM_SETUP_H
