/// @file marker_bench.cpp
/// Benchmark of the marker detector on synthetic OS1-128 frames (131,072 points, organised, 2.5 cm
/// range noise, walls, people with vests, decoy reflectors). Fixed seeds. Prints one JSON line:
///  ms_median, ms_p99      detect() time per full frame on this core [ms]
///  pos_err_cm_rms         RMS position error of the detections on unoccluded marker frames [cm]
///  detection_rate         detections within 5 cm of the truth / unoccluded marker frames
///  false_rate             (detections in frames without the marker + detections > 5 cm from the
///                         truth) / all frames; every frame has decoys
/// Usage: marker_bench [frames_with_marker] [frames_without_marker]

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "trolley_marker_detect/marker_detector.h"
#include "trolley_marker_detect/synthetic_os1.h"

using trolley_marker_detect::MarkerDetector;
using trolley_marker_detect::MarkerDetectorParams;

int main(int argc, char** argv)
{
  const int n_marker = argc > 1 ? std::max(1, std::atoi(argv[1])) : 300;
  const int n_empty = argc > 2 ? std::max(1, std::atoi(argv[2])) : 100;
  // l = kappa(N) for N = 3 .. 10 (config/assembly.yaml): 1.59 .. 2.95 m, the marker at 1.5 .. 3 m.
  const std::vector<double> table = { 1.5929, 1.7862, 1.9795, 2.1728, 2.3661, 2.5594, 2.7527, 2.9460 };

  Eigen::Isometry3d mount = Eigen::Isometry3d::Identity();
  trolley_marker_detect::Os1Config os1;
  mount.translation() = Eigen::Vector3d(os1.lidar_x, os1.lidar_y, os1.lidar_z);
  MarkerDetectorParams params;
  MarkerDetector detector(params, mount);

  std::mt19937 rng(20231001u);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::normal_distribution<double> stretch(0.0, 0.02);
  std::vector<double> ms;
  double se = 0.0;
  int n_err = 0, detected = 0, false_det = 0;
  const int total = n_marker + n_empty;
  for (int i = 0; i < total; ++i)
  {
    const bool has_marker = i < n_marker;
    trolley_marker_detect::ScenarioOptions opt;
    const double l = table[static_cast<std::size_t>(i) % table.size()];
    opt.marker = has_marker;
    opt.marker_range = l + stretch(rng);
    opt.marker_bearing = (2.0 * uni(rng) - 1.0) * 0.78;
    opt.people = 6;
    opt.decoys = 10;
    const auto sc = trolley_marker_detect::makeScenario(opt, 1000u + static_cast<uint32_t>(i));
    std::mt19937 noise_rng(5000u + static_cast<uint32_t>(i));
    const auto frame = trolley_marker_detect::renderOs1(sc.scene, os1, noise_rng);
    params.expected_range = l;
    detector.setParams(params);

    const auto t0 = std::chrono::steady_clock::now();
    const auto res = detector.detect(frame.view());
    const auto t1 = std::chrono::steady_clock::now();
    ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());

    if (!res.detected())
      continue;
    if (!has_marker)
    {
      ++false_det;
      continue;
    }
    const double err = std::hypot(res.position.x() - sc.marker_x, res.position.y() - sc.marker_y);
    if (err > 0.05)
    {
      ++false_det;
      continue;
    }
    ++detected;
    se += err * err;
    ++n_err;
  }
  std::sort(ms.begin(), ms.end());
  const double median = ms[ms.size() / 2];
  const double p99 = ms[std::min(ms.size() - 1, static_cast<std::size_t>(0.99 * static_cast<double>(ms.size())))];
  std::printf("{\"frames\": %d, \"points_per_frame\": %d, \"ms_median\": %.3f, \"ms_p99\": %.3f, "
              "\"pos_err_cm_rms\": %.3f, \"detection_rate\": %.4f, \"false_rate\": %.4f}\n",
              total, os1.columns * os1.rings, median, p99, n_err > 0 ? 100.0 * std::sqrt(se / n_err) : -1.0,
              static_cast<double>(detected) / n_marker, static_cast<double>(false_det) / total);
  return 0;
}
