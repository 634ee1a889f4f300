/// @file sim_bench.cpp
/// Benchmark of the simulator core (no ROS): LiDAR ms per scan with the default and 128 rings,
/// and the real-time factor of a 60 s run of the populated-hall scenario with the stack, its
/// people, both LiDARs at 10 Hz and localization at 10 Hz (a simple follower controller keeps the
/// assembly together). The ROS adapter's message serialisation is not included.
/// Usage: sim_bench [scenario.yaml [maps_dir]]. The last stdout line is one JSON object.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>

#include "trolley_map_server/map_loader.h"
#include "trolley_sim/simulator.h"

using namespace trolley_sim;
using Clock = std::chrono::steady_clock;

namespace
{
double ms(Clock::time_point a, Clock::time_point b)
{
  return std::chrono::duration<double, std::milli>(b - a).count();
}

/// Wall seconds to simulate `seconds` of the scenario with LiDAR rings `rings`.
double runScenario(const Scenario& sc, const trolley::Grid& grid, int rings, double seconds, std::size_t* points,
                   int* people_contacts)
{
  SimParams p;
  p.lidar.rings = rings;
  trolley::AssemblyParams a;
  a.trolley_count = sc.trolley_count;
  Simulator sim(p, a, sc, World(grid, p.wall_height));
  const int n_sensor = static_cast<int>(std::lround(0.1 / p.dt));
  std::vector<LidarPoint> pts;
  Pose2 pose;
  const auto t0 = Clock::now();
  const int steps = static_cast<int>(std::lround(seconds / p.dt));
  for (int k = 0; k < steps; ++k)
  {
    const StackState& st = sim.stack();
    sim.commandVelocity(RobotId::Leader, 0.3, 0.12);
    sim.commandVelocity(RobotId::Follower, 0.3 + 1.5 * st.e_p, -2.0 * st.phi_follower);
    sim.step();
    for (const Event& e : sim.takeEvents())
      if (e.type == Event::Type::Collision && e.body_a.rfind("person_", 0) == 0)
      {
        ++*people_contacts;  // person vs person or wall: a measure of the crowd model's quality
        std::cerr << "t " << e.time << ": " << e.description << "\n";
      }
    if (k % n_sensor == 0)
    {
      for (RobotId id : { RobotId::Leader, RobotId::Follower })
      {
        sim.localize(id, pose);
        sim.scan(id, pts);
        *points += pts.size();
      }
    }
  }
  return ms(t0, Clock::now()) / 1000.0;
}

double lidarMs(const Scenario& sc, const trolley::Grid& grid, int rings, int scans)
{
  SimParams p;
  p.lidar.rings = rings;
  trolley::AssemblyParams a;
  a.trolley_count = sc.trolley_count;
  Simulator sim(p, a, sc, World(grid, p.wall_height));
  std::vector<LidarPoint> pts;
  sim.scan(RobotId::Follower, pts);  // warm-up
  const auto t0 = Clock::now();
  for (int i = 0; i < scans; ++i)
    sim.scan(i % 2 ? RobotId::Leader : RobotId::Follower, pts);
  return ms(t0, Clock::now()) / scans;
}
}  // namespace

int main(int argc, char** argv)
{
  const std::string scenario_file = argc > 1 ? argv[1]
                                             : TROLLEY_SIM_SOURCE_DIR "/../../config/scenarios/populated_hall.yaml";
  const std::string maps_dir = argc > 2 ? argv[2] : TROLLEY_SIM_SOURCE_DIR "/../../maps";
  try
  {
    const Scenario sc = loadScenario(scenario_file);
    const trolley::Grid grid = trolley::loadMap(maps_dir + "/" + sc.map);
    const int default_rings = SimParams().lidar.rings;
    std::size_t people = 0;
    for (const PersonGroup& g : sc.people)
      people += static_cast<std::size_t>(std::max(0, g.count));
    const double ms_default = lidarMs(sc, grid, default_rings, 40);
    const double ms_128 = lidarMs(sc, grid, 128, 10);
    std::size_t pts_default = 0, pts_128 = 0;
    int contacts = 0, contacts_128 = 0;
    const double sim_s = 60.0;
    const double wall_default = runScenario(sc, grid, default_rings, sim_s, &pts_default, &contacts);
    const double wall_128 = runScenario(sc, grid, 128, sim_s, &pts_128, &contacts_128);
    std::cerr << "scenario " << sc.name << ": " << sc.people.size() << " people groups, 60 s in " << wall_default
              << " s (" << default_rings << " rings), " << wall_128 << " s (128 rings)\n";
    std::printf(
        "{\"benchmark\": \"sim_bench\", \"scenario\": \"%s\", \"core_only\": true, "
        "\"lidar_ms_per_scan\": {\"rings_%d\": %.3f, \"rings_128\": %.3f}, \"columns\": 1024, "
        "\"sim_seconds\": %.0f, \"real_time_factor\": %.1f, \"real_time_factor_128_rings\": %.1f, "
        "\"points_per_scan_default\": %zu, \"points_per_scan_128\": %zu, \"people\": %zu, \"people_contacts\": %d}\n",
        sc.name.c_str(), default_rings, ms_default, ms_128, sim_s, sim_s / wall_default, sim_s / wall_128,
        pts_default / 1200, pts_128 / 1200, people, contacts);
  }
  catch (const std::exception& e)
  {
    std::cerr << "sim_bench: " << e.what() << "\n";
    std::printf("{\"benchmark\": \"sim_bench\", \"error\": \"%s\"}\n", e.what());
    return 1;
  }
  return 0;
}
