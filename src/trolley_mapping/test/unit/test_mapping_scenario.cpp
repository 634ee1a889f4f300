// The mapping scenario end to end without ROS: the short populated-hall drive (trolley_sim's world,
// people and OS1, drifting odometry) fed to the mapper; the map and the trajectory against the truth.
// (scripts/map-from-sim runs the same drive through a bag and build_map.)
#include <gtest/gtest.h>

#include "trolley_localization/scan2d.h"
#include "trolley_map_server/map_loader.h"
#include "trolley_mapping/evaluation.h"
#include "trolley_mapping/mapper.h"
#include "trolley_mapping/mapping_drive.h"
#include "trolley_mapping/mapping_params.h"

using namespace trolley_mapping;
namespace loc = trolley::localization;

TEST(MappingScenario, ShortPopulatedHallDriveMatchesTheTrueMap)
{
  const std::string scenario = std::string(TROLLEY_MAPPING_SCENARIO_DIR) + "/mapping_populated_hall_short.yaml";
  const DriveParams drive = loadDriveParams(scenario);
  MapperParams params;
  params.initial_pose = { 3.0, 3.5, 0.0 };  // the scenario's start
  Mapper mapper(params);
  const ScanInputParams input;
  const loc::ScanFilterParams filter = input.filter(drive.lidar_x, 0.0, 0.0, drive.lidar_z);
  Pose2 odom, truth;
  std::vector<Pose2> truth_at_key;
  DriveSink sink;
  sink.odometry = [&](double, const Pose2& o, double, double) { odom = o; };
  sink.truth = [&](double, const Pose2& g) { truth = g; };
  sink.cloud = [&](double t, const std::vector<trolley_sim::LidarPoint>& pts) {
    if (pts.empty())
      return;
    loc::CloudView view;
    view.size = pts.size();
    view.x = &pts[0].x;
    view.y = &pts[0].y;
    view.z = &pts[0].z;
    view.stride = sizeof(trolley_sim::LidarPoint);
    view.ring = &pts[0].ring;
    view.ring_stride = sizeof(trolley_sim::LidarPoint);
    Points2 p;
    if (!mergedScanFromCloud(view, filter, input.merge(), p).ok())
      return;
    const ScanOutcome o = mapper.addScan(t, odom, p, Eigen::Vector2d(drive.lidar_x, 0.0));
    if (o == ScanOutcome::kFirstKeyScan || o == ScanOutcome::kKeyScanMatched || o == ScanOutcome::kKeyScanOdometry)
      truth_at_key.push_back(truth);
  };
  const DriveSummary s = runDrive(scenario, TROLLEY_MAPPING_MAPS_DIR, drive, sink);
  ASSERT_TRUE(s.completed);
  mapper.optimize();
  const MapperStats& st = mapper.stats();
  EXPECT_GE(st.loop_closures, 1);
  ASSERT_EQ(truth_at_key.size(), mapper.keyScans().size());
  const TrajectoryError e = trajectoryError(mapper.graph().nodes(), truth_at_key);
  const TrajectoryError eo = trajectoryError(mapper.odometryTrajectory(), truth_at_key);
  EXPECT_LT(e.rms, 0.05) << "trajectory RMS [m]";
  EXPECT_GT(eo.rms, 4.0 * e.rms) << "the odometry alone drifts (" << eo.rms << " m RMS)";
  const trolley::Grid truth_map = trolley::loadMap(std::string(TROLLEY_MAPPING_MAPS_DIR) + "/populated_hall.yaml");
  const MapComparison c = compareMaps(mapper.render(), truth_map, truth_map.resolution);
  EXPECT_GT(c.precision, 0.90);
  EXPECT_GT(c.recall, 0.90);
  EXPECT_GT(c.iou, 0.90);  // the target (0.90 before the column merge)
  // Wall error of the returns at the optimized poses (the target: 3 cm; 4.5 cm before the merge).
  Points2 wall;
  for (std::size_t i = 0; i < mapper.keyScans().size(); ++i)
  {
    const Points2 w = transformPoints(mapper.graph().node(static_cast<int>(i)), mapper.keyScans()[i].points);
    wall.insert(wall.end(), w.begin(), w.end());
  }
  const WallError we = wallError(wall, truth_map, 0.3);
  EXPECT_LT(we.rms, 0.03) << "wall error RMS [m]";
  std::printf("{\"test\": \"mapping_populated_hall_short\", \"iou\": %.3f, \"precision\": %.3f, \"recall\": %.3f, "
              "\"traj_rms_cm\": %.2f, \"odom_rms_cm\": %.1f, \"loop_closures\": %ld, \"key_scans\": %ld, "
              "\"wall_rms_cm\": %.2f}\n",
              c.iou, c.precision, c.recall, 100 * e.rms, 100 * eo.rms, st.loop_closures, st.key_scans, 100 * we.rms);
}
