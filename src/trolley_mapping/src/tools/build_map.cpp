// build_map RUN.bag --robot leader --out maps/NAME [options]: offline 2D SLAM of a recorded drive
// (trolley_mapping's core), writing NAME.yaml + NAME.pgm in map_server format. See the README.
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <unistd.h>

#include <rosbag/bag.h>

#include "bag_input.h"
#include "trolley_map_server/map_loader.h"
#include "trolley_mapping/evaluation.h"
#include "trolley_mapping/map_writer.h"
#include "trolley_mapping/mapper.h"
#include "trolley_mapping/yaml_params.h"

using namespace trolley_mapping;

namespace
{
const char* kUsage =
    "usage: build_map RUN.bag --out maps/NAME [--robot leader] [--config config/mapping.yaml]\n"
    "       [--resolution 0.05] [--initial-pose X,Y,YAW] [--cloud-topic T] [--scan-topic T] [--odom-topic T]\n"
    "       [--truth-map maps/TRUE.yaml] [--truth-topic /leader/ground_truth] [--poses FILE] [--no-progress]\n"
    "  --poses FILE: one line per key scan: time, x, y, yaw (optimized), then the truth's when the bag has it\n";

struct Args
{
  std::string bag, out, config, truth_map, poses;
  BagTopics topics;
  double resolution{ 0.0 };
  bool has_pose{ false };
  Pose2 pose;
  bool progress{ true };
};

bool parse(int argc, char** argv, Args& a, std::string& err)
{
  for (int i = 1; i < argc; ++i)
  {
    const std::string s = argv[i];
    const auto next = [&]() -> std::string {
      if (i + 1 >= argc)
        throw std::runtime_error("option " + s + " needs a value");
      return argv[++i];
    };
    try
    {
      if (s == "--out")
        a.out = next();
      else if (s == "--robot")
        a.topics.robot = next();
      else if (s == "--config")
        a.config = next();
      else if (s == "--resolution")
        a.resolution = std::stod(next());
      else if (s == "--initial-pose")
      {
        const std::string v = next();
        if (std::sscanf(v.c_str(), "%lf,%lf,%lf", &a.pose.x, &a.pose.y, &a.pose.yaw) != 3)
          throw std::runtime_error("--initial-pose needs X,Y,YAW, got '" + v + "'");
        a.has_pose = true;
      }
      else if (s == "--cloud-topic")
        a.topics.cloud = next();
      else if (s == "--scan-topic")
        a.topics.scan = next();
      else if (s == "--odom-topic")
      {
        a.topics.odom = next();
        a.topics.odom_explicit = true;
      }
      else if (s == "--truth-map")
        a.truth_map = next();
      else if (s == "--truth-topic")
        a.topics.truth = next();
      else if (s == "--poses")
        a.poses = next();
      else if (s == "--no-progress")
        a.progress = false;
      else if (s == "-h" || s == "--help")
        return false;
      else if (a.bag.empty() && !s.empty() && s[0] != '-')
        a.bag = s;
      else
        throw std::runtime_error("unknown argument '" + s + "'");
    }
    catch (const std::exception& e)
    {
      err = e.what();
      return false;
    }
  }
  if (a.bag.empty() || a.out.empty())
  {
    err = "a bag and --out are required";
    return false;
  }
  return true;
}

void bar(long done, long total, const MapperStats& s, bool tty)
{
  static int last = -1;
  const int pct = total > 0 ? static_cast<int>(100 * done / total) : 100;
  if (pct == last && done != total)
    return;
  last = pct;
  if (!tty && pct % 10 != 0)
    return;
  const int width = 30, fill = pct * width / 100;
  std::fprintf(stderr, "%s[%.*s%*s] %3d%%  %ld/%ld scans, %ld key scans, %ld loop closures%s", tty ? "\r" : "", fill,
               "##############################", width - fill, "", pct, done, total, s.key_scans, s.loop_closures,
               tty ? "" : "\n");
  if (tty && done == total)
    std::fprintf(stderr, "\n");
}

int fail(const std::string& msg)
{
  std::fprintf(stderr, "build_map: error: %s\n", msg.c_str());
  return 1;
}
}  // namespace

int main(int argc, char** argv)
{
  Args args;
  std::string err;
  if (!parse(argc, argv, args, err))
  {
    if (!err.empty())
      std::fprintf(stderr, "build_map: %s\n", err.c_str());
    std::fprintf(stderr, "%s", kUsage);
    return err.empty() ? 0 : 2;
  }
  const auto wall0 = std::chrono::steady_clock::now();
  MapperParams params;
  ScanInputParams input;
  try
  {
    if (!args.config.empty())
      loadMappingYaml(args.config, params, input);
    if (args.resolution > 0.0)
      params.resolution = args.resolution;
    if (args.has_pose)
      params.initial_pose = args.pose;
    params.validate();
    input.filter(input.lidar_x, input.lidar_y, input.lidar_yaw, input.lidar_z).validate();
    input.merge().validate();
  }
  catch (const std::exception& e)
  {
    return fail(std::string("bad configuration: ") + e.what());
  }
  args.topics.fillDefaults();
  rosbag::Bag bag;
  try
  {
    bag.open(args.bag, rosbag::bagmode::Read);
  }
  catch (const std::exception& e)
  {
    return fail("cannot read the bag " + args.bag + ": " + e.what());
  }
  try
  {
    std::string odom_source, mount_source, lidar_topic;
    const OdometryBuffer odom = readOdometry(bag, args.topics, odom_source);
    if (odom.travelled() < 0.5 && odom.turned() < 0.5)
      throw InputError("the robot never moves (" + odom_source + ": " + std::to_string(odom.travelled()) +
                       " m driven, " + std::to_string(odom.turned()) + " rad turned); no map written");
    double mount[4];
    lidarMount(bag, args.topics, input, mount, mount_source);
    Mapper mapper(params);
    const bool tty = args.progress && isatty(2);
    const ScanCounts counts = readScans(
        bag, args.topics, input, mount, odom,
        [&](double t, const Pose2& o, const Points2& pts) {
          mapper.addScan(t, o, pts, Eigen::Vector2d(mount[0], mount[1]));
        },
        [&](long done, long total) {
          if (args.progress)
            bar(done, total, mapper.stats(), tty);
        },
        lidar_topic, [&](double, const Pose2& o) { return mapper.wouldBeKey(o); });
    if (counts.used == 0)
      throw InputError("no usable scan on " + lidar_topic + " (" + std::to_string(counts.messages) +
                       " messages: " + std::to_string(counts.malformed) + " malformed" +
                       (counts.first_error.empty() ? "" : " (" + counts.first_error + ")") + ", " +
                       std::to_string(counts.too_few) + " empty, " + std::to_string(counts.no_odometry) +
                       " without odometry); no map written");
    if (mapper.keyScans().size() < 2)
      throw InputError("only " + std::to_string(mapper.keyScans().size()) +
                       " key scan: the robot did not move while the LiDAR recorded; no map written");
    const OptimizationSummary opt = mapper.optimize();
    const trolley::Grid grid = mapper.render();
    writeMap(grid, args.out,
             "built by trolley_mapping build_map from " + args.bag + "\n" + std::to_string(mapper.keyScans().size()) +
                 " key scans, " + std::to_string(mapper.stats().loop_closures) + " loop closures");
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    const double cpu = static_cast<double>(std::clock()) / CLOCKS_PER_SEC;  // this process, all threads
    const double duration = odom.end() - odom.begin();
    const MapperStats& s = mapper.stats();
    std::printf("build_map: %s -> %s.yaml + %s.pgm (%d x %d cells, %.3f m)\n", args.bag.c_str(), args.out.c_str(),
                args.out.c_str(), grid.width, grid.height, grid.resolution);
    std::printf("  input      %s: %ld scans (%ld used, %ld not key scans, %ld malformed, %ld empty, %ld without "
                "odometry); odometry %s "
                "(%zu samples, %d jumps ignored); LiDAR mount from %s\n",
                lidar_topic.c_str(), counts.messages, counts.used, counts.not_key, counts.malformed, counts.too_few,
                counts.no_odometry, odom_source.c_str(), odom.size(), odom.jumps(), mount_source.c_str());
    if (!counts.first_error.empty())
      std::printf("  first malformed scan: %s\n", counts.first_error.c_str());
    std::printf("  key scans  %ld (%ld by odometry alone, %ld needed the window search)\n", s.key_scans,
                s.match_failures, s.front_fallbacks);
    std::printf("  loops      %ld closures of %ld attempts (rejected: %ld low score, %ld ambiguous, %ld uncertain); "
                "intermediate %ld of %ld (%ld skipped: too little overlap)\n",
                s.loop_closures, s.loop_attempts, s.loop_low_score, s.loop_ambiguous, s.loop_uncertain,
                s.loop_near_closures, s.loop_near_attempts, s.loop_low_overlap);
    std::printf("  residuals  match %.4f m / %.5f rad RMS, loop %.4f m / %.5f rad RMS, odometry %.4f m (%d edges); "
                "cost %.3g -> %.3g\n",
                opt.match.translation_rms, opt.match.yaw_rms, opt.loop.translation_rms, opt.loop.yaw_rms,
                opt.odometry.translation_rms, opt.odometry.count, opt.initial_cost, opt.final_cost);
    std::printf("  time       %.1f s for %.1f s of recording (%.1fx faster than real time; CPU %.1f s: %.1fx)\n", wall,
                duration, duration / std::max(1e-6, wall), cpu, duration / std::max(1e-6, cpu));
    std::string eval;
    trolley::Grid truth_grid;
    if (!args.truth_map.empty())
    {
      truth_grid = trolley::loadMap(args.truth_map);
      const trolley::Grid& truth = truth_grid;
      const double tol = std::max(truth.resolution, grid.resolution);
      const MapComparison mc = compareMaps(grid, truth, tol);
      Points2 wall_pts;
      for (std::size_t i = 0; i < mapper.keyScans().size(); ++i)
      {
        const Points2 w = transformPoints(mapper.graph().node(static_cast<int>(i)), mapper.keyScans()[i].points);
        wall_pts.insert(wall_pts.end(), w.begin(), w.end());
      }
      const WallError we = wallError(wall_pts, truth, 0.3);
      char buf[512];
      std::snprintf(buf, sizeof buf,
                    ", \"precision\": %.4f, \"recall\": %.4f, \"iou\": %.4f, \"tolerance_m\": %.3f, "
                    "\"wall_rms_cm\": %.2f, \"wall_mean_cm\": %.2f, \"wall_outlier_share\": %.4f",
                    mc.precision, mc.recall, mc.iou, tol, 100.0 * we.rms, 100.0 * we.mean,
                    we.points > 0 ? static_cast<double>(we.outliers) / we.points : 0.0);
      eval += buf;
      std::printf("  vs truth   occupied cells within %.2f m: precision %.3f, recall %.3f, IoU %.3f; wall error RMS "
                  "%.1f cm\n",
                  tol, mc.precision, mc.recall, mc.iou, 100.0 * we.rms);
    }
    std::vector<double> tt;
    std::vector<Pose2> tp, truth_at_key;
    std::vector<char> has_truth;
    readTruth(bag, args.topics, tt, tp);
    if (!tt.empty())
    {
      OdometryBuffer truth(1e9, 1e9);
      for (std::size_t i = 0; i < tt.size(); ++i)
        truth.add(tt[i], tp[i]);
      std::vector<Pose2> est, odo, tru;
      truth_at_key.resize(mapper.keyScans().size());
      has_truth.assign(mapper.keyScans().size(), 0);
      const std::vector<Pose2> odom_traj = mapper.odometryTrajectory();
      for (std::size_t i = 0; i < mapper.keyScans().size(); ++i)
      {
        Pose2 g;
        if (!truth.at(mapper.keyScans()[i].time, g))
          continue;
        tru.push_back(g);
        est.push_back(mapper.graph().node(static_cast<int>(i)));
        truth_at_key[i] = g;
        has_truth[i] = 1;
        odo.push_back(odom_traj[i]);
      }
      const TrajectoryError e = trajectoryError(est, tru), eo = trajectoryError(odo, tru);
      // The same returns at the true poses: the sensor's share of the wall error (range noise).
      WallError wt;
      if (!truth_grid.empty())
      {
        Points2 pts;
        for (std::size_t i = 0; i < mapper.keyScans().size(); ++i)
        {
          Pose2 g;
          if (!truth.at(mapper.keyScans()[i].time, g))
            continue;
          const Points2 w = transformPoints(g, mapper.keyScans()[i].points);
          pts.insert(pts.end(), w.begin(), w.end());
        }
        wt = wallError(pts, truth_grid, 0.3);
      }
      // Loop closures at the revisits: error of the relative pose of each closure's two nodes.
      // (intermediate closures, between nodes up to loop/near_radius apart, reported apart as well)
      double loop_max = 0.0, loop_odom_max = 0.0, revisit_max = 0.0, near_max = 0.0;
      for (const LoopAttempt& l : mapper.loopAttempts())
      {
        if (!l.accepted)
          continue;
        Pose2 ga, gb;
        if (!truth.at(mapper.keyScans()[static_cast<std::size_t>(l.from)].time, ga) ||
            !truth.at(mapper.keyScans()[static_cast<std::size_t>(l.to)].time, gb))
          continue;
        const Pose2 rel_true = between(ga, gb);
        const Pose2 rel = between(mapper.graph().node(l.from), mapper.graph().node(l.to));
        const Pose2 rel_odom = between(odom_traj[static_cast<std::size_t>(l.from)],
                                       odom_traj[static_cast<std::size_t>(l.to)]);
        loop_max = std::max(loop_max, distance(rel, rel_true));
        double& kind_max = l.intermediate ? near_max : revisit_max;
        kind_max = std::max(kind_max, distance(rel, rel_true));
        loop_odom_max = std::max(loop_odom_max, distance(rel_odom, rel_true));
      }
      char buf[512];
      std::snprintf(
          buf, sizeof buf,
          ", \"traj_rms_cm\": %.2f, \"traj_max_cm\": %.2f, \"yaw_rms_deg\": %.3f, \"odom_traj_rms_cm\": %.1f, "
          "\"odom_traj_max_cm\": %.1f, \"loop_error_max_cm\": %.2f, \"loop_error_odom_max_cm\": %.1f, "
          "\"loop_error_revisit_max_cm\": %.2f, \"loop_error_intermediate_max_cm\": %.2f, "
          "\"wall_rms_true_poses_cm\": %.2f",
          100.0 * e.rms, 100.0 * e.max, e.yaw_rms * 180.0 / M_PI, 100.0 * eo.rms, 100.0 * eo.max, 100.0 * loop_max,
          100.0 * loop_odom_max, 100.0 * revisit_max, 100.0 * near_max, 100.0 * wt.rms);
      eval += buf;
      std::printf("  trajectory %.1f cm RMS, %.1f cm max (odometry alone %.1f cm RMS, %.1f cm max); at the loop "
                  "closures %.1f cm max (odometry alone %.1f cm; revisits %.1f, intermediate %.1f)\n",
                  100.0 * e.rms, 100.0 * e.max, 100.0 * eo.rms, 100.0 * eo.max, 100.0 * loop_max, 100.0 * loop_odom_max,
                  100.0 * revisit_max, 100.0 * near_max);
      if (wt.points > 0)
        std::printf("  wall error at the true poses %.1f cm RMS (the scans' own noise)\n", 100.0 * wt.rms);
    }
    if (!args.poses.empty())
    {
      FILE* f = std::fopen(args.poses.c_str(), "w");
      if (!f)
        throw std::runtime_error("cannot write " + args.poses);
      for (std::size_t i = 0; i < mapper.keyScans().size(); ++i)
      {
        const Pose2& p = mapper.graph().node(static_cast<int>(i));
        std::fprintf(f, "%.3f %.4f %.4f %.5f", mapper.keyScans()[i].time, p.x, p.y, p.yaw);
        if (i < has_truth.size() && has_truth[i])
          std::fprintf(f, " %.4f %.4f %.5f", truth_at_key[i].x, truth_at_key[i].y, truth_at_key[i].yaw);
        std::fprintf(f, "\n");
      }
      std::fclose(f);
    }
    std::printf("{\"map\": \"%s\", \"scans\": %ld, \"key_scans\": %ld, \"loop_closures\": %ld, \"loop_attempts\": %ld, "
                "\"intermediate_closures\": %ld, \"intermediate_attempts\": %ld, \"match_failures\": %ld, "
                "\"malformed\": %ld, \"odometry_jumps\": %d, \"recording_s\": %.1f, "
                "\"wall_s\": %.2f, \"speed_factor\": %.1f, \"cpu_s\": %.2f, \"cpu_speed_factor\": %.1f%s}\n",
                args.out.c_str(), counts.messages, s.key_scans, s.loop_closures, s.loop_attempts, s.loop_near_closures,
                s.loop_near_attempts, s.match_failures, counts.malformed, odom.jumps(), duration, wall,
                duration / std::max(1e-6, wall), cpu, duration / std::max(1e-6, cpu), eval.c_str());
    return 0;
  }
  catch (const InputError& e)
  {
    return fail(e.what());
  }
  catch (const std::exception& e)
  {
    return fail(e.what());
  }
}
