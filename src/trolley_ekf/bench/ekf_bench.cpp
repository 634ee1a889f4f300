/// ekf_bench: throughput of the asynchronous EKF on a simulated tandem drive (one core).
/// Prints human-readable lines, then one JSON object as the last line:
///   updates_per_s          events (odometry, poses, marker) processed per second, in order
///   late_updates_per_s     the same stream with 30% of the events arriving up to 0.1 s late
///                          (each late one replays the events after it)
///   us_per_update          1e6 / updates_per_s
/// Usage: ekf_bench [seconds_of_drive=600]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <utility>
#include <vector>

#include "tandem_sim.h"
#include "trolley_ekf/async_filter.h"

namespace sim = trolley_ekf::test;

namespace
{

double secondsSince(std::chrono::steady_clock::time_point t0)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv)
{
  const double drive = argc > 1 ? std::max(10.0, std::atof(argv[1])) : 600.0;
  sim::SimConfig cfg;
  cfg.duration = drive;
  const auto events = sim::simulate(cfg, 3u);
  std::size_t measurements = 0;
  for (const auto& e : events)
    measurements += e.kind == sim::SimEvent::Odom ? 0 : 1;

  // In order (best of 3 to reduce noise from the shared machine).
  double best = 1e300;
  double checksum = 0.0;
  for (int rep = 0; rep < 3; ++rep)
  {
    trolley_ekf::AsyncFilter f;
    const auto t0 = std::chrono::steady_clock::now();
    for (const auto& e : events)
      sim::feed(f, e);
    best = std::min(best, secondsSince(t0));
    checksum += f.estimate(events.back().stamp).x.sum();
  }

  // Late arrival: 30% of the events delayed by up to 0.1 s.
  std::mt19937 rng(5u);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::vector<std::pair<double, std::size_t>> arrival;
  arrival.reserve(events.size());
  for (std::size_t i = 0; i < events.size(); ++i)
    arrival.emplace_back(events[i].stamp + (uni(rng) < 0.3 ? 0.1 * uni(rng) : 0.0), i);
  std::sort(arrival.begin(), arrival.end());
  trolley_ekf::AsyncFilter late_filter;
  std::size_t replays = 0;
  const auto t1 = std::chrono::steady_clock::now();
  for (const auto& a : arrival)
    replays += sim::feed(late_filter, events[a.second]).replayed ? 1 : 0;
  const double late_time = secondsSince(t1);

  const double ups = events.size() / best;
  const double late_ups = events.size() / late_time;
  std::printf("events %zu (%zu measurements) over %.0f s of drive, checksum %.6f\n", events.size(), measurements, drive,
              checksum);
  std::printf("in order: %.3f s -> %.0f updates/s (%.2f us each)\n", best, ups, 1e6 / ups);
  std::printf("late (%zu replays): %.3f s -> %.0f updates/s\n", replays, late_time, late_ups);
  std::printf("{\"bench\": \"ekf_bench\", \"updates_per_s\": %.0f, \"us_per_update\": %.3f, "
              "\"late_updates_per_s\": %.0f, \"late_replays\": %zu, "
              "\"events\": %zu, \"target_updates_per_s\": 100000, \"meets_target\": %s}\n",
              ups, 1e6 / ups, late_ups, replays, events.size(), ups >= 1e5 ? "true" : "false");
  return 0;
}
