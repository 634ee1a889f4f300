#include "trolley_sim/setup.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "trolley_map_server/map_loader.h"

namespace trolley_sim
{

std::string resolveMapPath(const std::string& map, const std::string& maps_dir)
{
  if (!map.empty() && map[0] == '/')
    return map;
  if (maps_dir.empty())
    return map;
  return maps_dir.back() == '/' ? maps_dir + map : maps_dir + "/" + map;
}

SimSetup loadSetup(const std::string& scenario_file, const std::string& maps_dir)
{
  if (scenario_file.empty())
    throw SetupError("parameter 'scenario_file' is not set (the scenario YAML to simulate)");
  SimSetup out;
  try
  {
    out.scenario = loadScenario(scenario_file);
  }
  catch (const ScenarioError& e)
  {
    throw SetupError(std::string("scenario: ") + e.what());
  }
  out.map_path = resolveMapPath(out.scenario.map, maps_dir);
  try
  {
    out.grid = trolley::loadMap(out.map_path);
  }
  catch (const trolley::MapLoadError& e)
  {
    throw SetupError("map of the scenario " + scenario_file + " (field 'map' = '" + out.scenario.map +
                     "'): " + e.what());
  }
  if (out.grid.empty() || out.grid.data.size() != static_cast<std::size_t>(out.grid.width) * out.grid.height)
    throw SetupError("map " + out.map_path + " of the scenario " + scenario_file + " has no cells");
  return out;
}

MapComparison compareMaps(const trolley::Grid& simulated, const trolley::Grid& published, double tolerance)
{
  MapComparison c;
  std::ostringstream os;
  if (simulated.width != published.width || simulated.height != published.height)
  {
    c.difference = MapDifference::Size;
    os << "size " << published.width << " x " << published.height << " cells differs from the simulated "
       << simulated.width << " x " << simulated.height;
  }
  else if (!(std::fabs(simulated.resolution - published.resolution) <= tolerance))
  {
    c.difference = MapDifference::Resolution;
    os << "resolution " << published.resolution << " m differs from the simulated " << simulated.resolution << " m";
  }
  else if (!(std::fabs(simulated.origin_x - published.origin_x) <= tolerance) ||
           !(std::fabs(simulated.origin_y - published.origin_y) <= tolerance) ||
           !(std::fabs(std::remainder(simulated.origin_yaw - published.origin_yaw, 2.0 * M_PI)) <= tolerance))
  {
    c.difference = MapDifference::Origin;
    os << "origin (" << published.origin_x << ", " << published.origin_y << ", " << published.origin_yaw
       << ") differs from the simulated (" << simulated.origin_x << ", " << simulated.origin_y << ", "
       << simulated.origin_yaw << ")";
  }
  else
  {
    const std::size_t n = std::min(simulated.data.size(), published.data.size());
    std::size_t diff = simulated.data.size() > published.data.size() ? simulated.data.size() - published.data.size()
                                                                     : published.data.size() - simulated.data.size();
    for (std::size_t i = 0; i < n; ++i)
      diff += simulated.data[i] != published.data[i];
    if (diff > 0)
    {
      c.difference = MapDifference::Cells;
      c.differing_cells = diff;
      os << diff << " of " << simulated.data.size() << " cells differ from the simulated map";
    }
  }
  c.message = os.str();
  return c;
}

}  // namespace trolley_sim
