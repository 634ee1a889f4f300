/// @file obstacle_bench.cpp
/// Benchmark of the obstacle detector on a synthetic OS1-128 scene (10 m x 8 m room, 6 people
/// walking, the 3-trolley assembly, both robots' LiDARs: 2 x 1024 x 128 points per frame).
/// Times the detector only (scan synthesis excluded). The last stdout line is one JSON object:
/// ms_median / ms_p99 per frame (both clouds, wall time), the medians of its parts, the same frame
/// in thread CPU time (cpu_ms_*: what the code costs on a machine shared with other jobs), recall
/// (people within 6 m, visible, clear of walls and the stack), false_per_frame (reported tracks on
/// no person).

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "trolley_obstacle_detect/detector.h"
#include "trolley_obstacle_detect/synthetic_cloud.h"

namespace tod = trolley_obstacle_detect;
namespace syn = trolley_obstacle_detect::synthetic;

namespace
{
/// CPU time of this thread [ms]: unaffected by other processes on a shared machine.
double threadCpuMs()
{
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}
}  // namespace

int main(int argc, char** argv)
{
  const int frames = argc > 1 ? std::max(10, std::atoi(argv[1])) : 150;
  const int n_people = 6;
  trolley::AssemblyParams assembly;
  const tod::Pose2 leader{ 0.8, 0.0, 0.0 };
  const tod::Pose2 follower{ 0.8 - assembly.stackLength(), 0.0, 0.0 };
  syn::Scene scene = syn::makeRoom(assembly, leader, follower, n_people, 2024);
  const syn::LidarModel model;
  std::mt19937 rng(11);

  tod::Detector detector;
  detector.setAssembly(assembly);
  detector.setMap(scene.rasterize(-6.0, -5.0, 12.0, 10.0, 0.05, 0.1));
  detector.setAssemblyPose(leader, follower);
  const Eigen::Isometry3d T_l = syn::lidarPose(leader, assembly.leader_lidar_x, assembly.leader_lidar_z);
  const Eigen::Isometry3d T_f = syn::lidarPose(follower, assembly.follower_lidar_x, assembly.follower_lidar_z);

  std::vector<double> ms, ms_cloud, ms_cluster, ms_second, cpu_ms;
  long foreground = 0;
  long eligible = 0, detected = 0, false_tracks = 0, scored = 0;
  for (int k = 0; k < frames; ++k)
  {
    const auto sl = scene.scan(T_l.translation().x(), T_l.translation().y(), T_l.translation().z(), leader.theta, model,
                               rng);
    const auto sf = scene.scan(T_f.translation().x(), T_f.translation().y(), T_f.translation().z(), follower.theta,
                               model, rng);
    std::vector<int> hits(scene.people.size(), 0);
    syn::countHits(sl, hits);
    syn::countHits(sf, hits);
    const auto cl = syn::toCloud(sl, model), cf = syn::toCloud(sf, model);

    const double c0 = threadCpuMs();
    const auto t0 = std::chrono::steady_clock::now();
    detector.beginFrame();
    detector.addCloud(cl, T_l);
    const auto t1 = std::chrono::steady_clock::now();
    detector.addCloud(cf, T_f);
    const auto t2a = std::chrono::steady_clock::now();
    const auto tracks = detector.endFrame(0.1 * k);
    const auto t2 = std::chrono::steady_clock::now();
    cpu_ms.push_back(threadCpuMs() - c0);
    ms_cluster.push_back(std::chrono::duration<double, std::milli>(t2 - t2a).count());
    ms_second.push_back(std::chrono::duration<double, std::milli>(t2a - t1).count());
    foreground += detector.stats().foreground;
    ms.push_back(std::chrono::duration<double, std::milli>(t2 - t0).count());
    ms_cloud.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());

    if (k >= 2)
    {
      const syn::Score s = syn::score(scene, leader, tracks, hits);
      eligible += s.eligible;
      detected += s.detected;
      false_tracks += s.false_tracks;
      ++scored;
    }
    scene.step(0.1);
  }
  auto quantile = [](std::vector<double> v, double q) {
    std::sort(v.begin(), v.end());
    const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5));
    return v[i];
  };
  std::printf("frames %d, people %d, points per frame %d, eligible person-frames %ld, foreground points per "
              "frame %.0f\n",
              frames, n_people, 2 * model.columns * model.rings, eligible, static_cast<double>(foreground) / frames);
  std::printf("{\"ms_median\": %.3f, \"ms_p99\": %.3f, \"ms_median_leader_cloud\": %.3f, "
              "\"ms_median_follower_cloud\": %.3f, \"ms_median_cluster_track\": %.3f, \"cpu_ms_median\": %.3f, "
              "\"cpu_ms_p99\": %.3f, \"recall\": %.4f, "
              "\"false_per_frame\": %.4f, \"frames\": %d, \"clouds_per_frame\": 2, \"points_per_cloud\": %d}\n",
              quantile(ms, 0.5), quantile(ms, 0.99), quantile(ms_cloud, 0.5), quantile(ms_second, 0.5),
              quantile(ms_cluster, 0.5), quantile(cpu_ms, 0.5), quantile(cpu_ms, 0.99),
              eligible > 0 ? static_cast<double>(detected) / eligible : 0.0,
              scored > 0 ? static_cast<double>(false_tracks) / scored : 0.0, frames, model.columns * model.rings);
  return 0;
}
