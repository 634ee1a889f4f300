/// @file map_loader_bench.cpp
/// map_loader_bench: time of trolley::loadMap() on each workspace map (YAML + PGM parse +
/// thresholding), median and max over repetitions. Last stdout line: one JSON object.
/// Usage: map_loader_bench [maps_dir] [repetitions]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "trolley_map_server/map_loader.h"

int main(int argc, char** argv)
{
  const std::string dir = argc > 1 ? argv[1] : TROLLEY_MAPS_DIR;
  const int reps = argc > 2 ? std::max(1, std::atoi(argv[2])) : 15;
  std::string json = "{\"benchmark\": \"map_loader\", \"repetitions\": " + std::to_string(reps);
  for (const char* name : { "tracking_area", "narrow_space", "populated_hall", "airport_terminal" })
  {
    std::vector<double> ms;
    std::size_t cells = 0;
    try
    {
      for (int i = 0; i < reps; ++i)
      {
        const auto t0 = std::chrono::steady_clock::now();
        const trolley::Grid g = trolley::loadMap(dir + "/" + name + ".yaml");
        const auto t1 = std::chrono::steady_clock::now();
        cells = g.data.size();
        ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
      }
    }
    catch (const trolley::MapLoadError& e)
    {
      std::fprintf(stderr, "map_loader_bench: %s\n", e.what());
      return 1;
    }
    std::sort(ms.begin(), ms.end());
    const double median = ms[ms.size() / 2];
    std::printf("%-18s %9zu cells  median %8.2f ms  max %8.2f ms  (%.1f Mcells/s)\n", name, cells, median, ms.back(),
                cells / median / 1e3);
    char buf[256];
    std::snprintf(buf, sizeof(buf), ", \"%s\": {\"cells\": %zu, \"load_ms_median\": %.3f, \"load_ms_max\": %.3f}", name,
                  cells, median, ms.back());
    json += buf;
  }
  json += "}";
  std::printf("%s\n", json.c_str());
  return 0;
}
